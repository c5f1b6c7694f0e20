from __future__ import annotations

from fastapi import APIRouter

from app.api.routes import (batches, calibrations, cord_tests, cords, design_plots, designs, field, health, keys,
                            simulations, sweeps, trade_studies)

api_router = APIRouter(prefix="/api/v1")
for module in (cords, simulations, designs, design_plots, field, batches, sweeps, cord_tests, calibrations,
               trade_studies, keys):
    api_router.include_router(module.router)

__all__ = ["api_router", "health"]
