from __future__ import annotations

from app.api.routes import (batches, calibrations, cord_tests, cords, design_plots, designs, field, health, keys,
                            simulations, sweeps, trade_studies)

#: Where the API's routes are.
API_ROOT = "/api/v1"

#: The API's routers, in the order their routes are matched (and listed in the OpenAPI document).
API_ROUTERS = tuple(module.router for module in (cords, simulations, designs, design_plots, field, batches, sweeps,
                                                 cord_tests, calibrations, trade_studies, keys))

__all__ = ["API_ROOT", "API_ROUTERS", "health"]
