from __future__ import annotations

from fastapi import APIRouter

from app.api.routes import batches, calibrations, cord_tests, cords, designs, field, health, keys, simulations, trade_studies

api_router = APIRouter(prefix="/api/v1")
for module in (cords, simulations, designs, field, batches, cord_tests, calibrations, trade_studies, keys):
    api_router.include_router(module.router)

__all__ = ["api_router", "health"]
