from __future__ import annotations

from fastapi import APIRouter

from app.api.routes import batches, calibrations, cords, designs, field, health, simulations

api_router = APIRouter(prefix="/api/v1")
for module in (cords, simulations, designs, field, batches, calibrations):
    api_router.include_router(module.router)

__all__ = ["api_router", "health"]
