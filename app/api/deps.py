"""What routes get injected: a database session (``yield`` dependency), the settings, the solver pool, the base
catalogue, the catalogue as the caller sees it, and the plots kept for their next read.

Each is an ``async def``: none of them blocks (a session connects on its first statement, which the route runs in a
thread), and FastAPI would run a plain ``def`` dependency in a worker thread, a hand-over per dependency that a
busy server pays for in waits for a thread and for the GIL.
"""

from __future__ import annotations

from collections.abc import AsyncIterator
from typing import Annotated

from catalog.loader import Catalog
from fastapi import Depends, Request
from sqlalchemy.orm import Session

from app.api.access import PrincipalDep
from app.core.config import Settings
from app.core.db import LoopReader
from app.services.cords import catalog_now
from app.services.dispatcher import BatchDispatcher
from app.services.drawn_plots import DrawnPlots
from app.services.solver_pool import SolverPool


async def get_session(request: Request) -> AsyncIterator[Session]:
    with request.app.state.sessions() as session:
        yield session


async def get_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_pool(request: Request) -> SolverPool:
    return request.app.state.pool


async def get_base_catalog(request: Request) -> Catalog:
    return request.app.state.base_catalog


async def get_catalog(request: Request, session: Annotated[Session, Depends(get_session)],
                      base: Annotated[Catalog, Depends(get_base_catalog)], _: PrincipalDep) -> Catalog:
    """The catalogue as the caller sees it (whose own cords: hence after :func:`app.api.access.authorize`)."""
    return await catalog_now(session, base, request.app.state.loop_reader)


async def get_loop_reader(request: Request) -> LoopReader | None:
    """The database's reader on the event loop (:class:`app.core.db.LoopReader`); None unless an SQLite file."""
    return request.app.state.loop_reader


async def get_dispatcher(request: Request) -> BatchDispatcher:
    return request.app.state.dispatcher


async def get_drawn_plots(request: Request) -> DrawnPlots:
    """The plots drawn from stored documents, kept for their next read (:mod:`app.services.drawn_plots`)."""
    return request.app.state.drawn_plots


SessionDep = Annotated[Session, Depends(get_session)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
PoolDep = Annotated[SolverPool, Depends(get_pool)]
BaseCatalogDep = Annotated[Catalog, Depends(get_base_catalog)]
CatalogDep = Annotated[Catalog, Depends(get_catalog)]
DispatcherDep = Annotated[BatchDispatcher, Depends(get_dispatcher)]
DrawnPlotsDep = Annotated[DrawnPlots, Depends(get_drawn_plots)]
LoopReaderDep = Annotated[LoopReader | None, Depends(get_loop_reader)]
