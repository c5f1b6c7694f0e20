from __future__ import annotations

from fastapi import APIRouter

from app.api.routes import batches, cords, design_plots, designs, field, health, simulations, sweeps

api_router = APIRouter(prefix="/api/v1")
for module in (cords, simulations, designs, design_plots, field, batches, sweeps):
    api_router.include_router(module.router)

__all__ = ["api_router", "health"]
