"""The FastAPI application: ``create_app(settings)``.

Start-up (lifespan): upgrade the schema, start the solver pool (warming
each worker in the background; /health says when it is ready), start the
batch dispatcher. Shutdown: the dispatcher returns its running items to the
queue, then the pool and the database close.
"""

from __future__ import annotations

import asyncio
import gc
import logging
import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import Depends, FastAPI
from starlette.concurrency import run_in_threadpool

from app.api.access import AccessGate, authorize, document_access
from app.api.router import API_ROOT, API_ROUTERS
from app.api.routes import health
from app.core import auth, migrate, openapi
from app.core.arrival import StampArrival
from app.core.body_limit import BodySizeLimit
from app.core.caller_limit import CallerInFlightLimit
from app.core.config import Settings
from app.core.db import BackgroundCheckpoints, LoopReader, create_db_engine, session_factory
from app.core.errors import install_problem_handlers
from app.core.flat_routes import add_flat
from app.core.head import HeadAsGet
from app.services.cords import base_catalog
from app.services.dispatcher import BatchDispatcher
from app.services.drawn_plots import DrawnPlots
from app.services.solver_pool import SolverPool
from app.web import docs
from app.web.routes import compile_templates
from app.web.routes import router as web_router
from app.web.trade_studies import router as trade_study_pages
from solver.domain import G

log = logging.getLogger("app")
#: The GIL switch interval while the server runs [s] (see the lifespan).
GIL_SWITCH_INTERVAL_S = 0.001

API_VERSION = "1.0.0"


def description(settings: Settings) -> str:
    return f"""Sizing of UAV bungee-cord catapults (Novaković & Medar 2013, with its errata corrected).

* **Units**: SI, with the unit in every field name; angles in **degrees**; accelerations in **g, with
  g = {G} m/s²** (the value the reference paper's figures use).
* **Errors**: `application/problem+json` (RFC 9457): `type`, `title`, `status`, `detail`, `instance`; validation
  errors list each bad field in `errors` (`location`, `field`, `reason`, `limit`); a configuration that cannot
  launch is a 422 with the solver's `reason` and `details`. JSON must be strict: `NaN` and `Infinity` are refused.
* **Limits of this server**: request bodies up to **{settings.max_body_bytes} bytes** (larger: 413); batches of
  up to **{settings.max_batch_cases} cases** (more: 422); the sizing search stops after
  **{settings.solver_time_limit_s:g} s** of work (IPOPT iterations and integration steps counted at the CPU
  cost each takes on a reference machine, so the same case gives the same status under any load) with the best
  design found, and a request is answered 504 {settings.solver_deadline_s:g} s after its arrival (queue time
  included); a full queue is a 503 with `Retry-After`; more than **{settings.requests_in_flight_per_caller}**
  requests of one caller (API key, or address) in flight at once: 429 with `Retry-After`.
* **Infeasible is an answer**: a design request no design can meet is stored and answered 201 with
  `status: infeasible` and a diagnosis.
"""


#: The application's routers with the prefix each is added at, in the order their routes are matched.
ROUTERS = (("", health.router), *((API_ROOT, router) for router in API_ROUTERS), ("", web_router),
           ("", trade_study_pages))


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()
    engine = create_db_engine(settings.database_url, checkpoints_in_background=True)
    checkpoints = BackgroundCheckpoints.for_url(settings.database_url)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if settings.run_migrations:
            await run_in_threadpool(migrate.upgrade, settings.database_url, "head", engine)
        access: AccessGate = app.state.access
        auth.refuse_open_network(settings.host, await run_in_threadpool(access.keys_exist))
        if access.is_open():
            log.warning("running OPEN on %s: no API key exists, so every request is served as the one local user; "
                        "%s", settings.host, auth.FIRST_KEY_HINT)
        else:
            log.info("API keys required: every request needs Authorization: Bearer <key>")
        if checkpoints is not None:
            checkpoints.start()
        pool = SolverPool.from_settings(settings)
        await pool.start()
        dispatcher = BatchDispatcher(app.state.sessions, pool, app.state.base_catalog, settings,
                                     app.state.loop_reader)
        await dispatcher.start()
        app.state.pool, app.state.dispatcher = pool, dispatcher
        # The OpenAPI document, built now (0.5–1 s, while the solver processes warm up) rather than by the first
        # request that reads it: /openapi.json, the report page, a 405's Allow, which would wait that long and
        # hold the interpreter lock against every other request meanwhile. The pages' templates likewise.
        await run_in_threadpool(app.openapi)
        await run_in_threadpool(compile_templates)
        # What start-up built (routes, schemas, the catalogue) lives as long as the process: out of the collector's
        # sight, so that its full collections, which pause the event loop, walk only what requests leave behind.
        gc.freeze()
        # A thread that wants the GIL waits up to the switch interval (5 ms by default) for the one holding it; a
        # request's path hops between the event loop, the route's threads and the workers' reader threads, and a
        # busy server (batches parsed, groups written) would make a small design wait that long at each hop.
        switch_interval_s = sys.getswitchinterval()
        sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
        log.info("serving with %s solver (%d workers), database %s, event loop %s", pool.mode,
                 settings.worker_processes, engine.url.render_as_string(hide_password=True),
                 type(asyncio.get_running_loop()).__module__)
        try:
            yield
        finally:
            sys.setswitchinterval(switch_interval_s)
            await dispatcher.stop()
            await pool.close()
            if checkpoints is not None:
                await run_in_threadpool(checkpoints.stop)
            engine.dispose()

    app = FastAPI(title="Bungee catapult sizing service", version=API_VERSION, description=description(settings),
                  lifespan=lifespan, dependencies=[Depends(authorize)],
                  generate_unique_id_function=openapi.operation_id, docs_url=None, redoc_url=None)
    app.add_middleware(BodySizeLimit, max_body_bytes=settings.max_body_bytes)
    app.add_middleware(HeadAsGet)
    app.add_middleware(CallerInFlightLimit, limit=settings.requests_in_flight_per_caller)   # before any body is read
    app.add_middleware(StampArrival)           # outermost: the deadline counts from here
    app.state.settings = settings
    app.state.engine = engine
    app.state.sessions = session_factory(engine)
    app.state.access = AccessGate(app.state.sessions, settings.host, settings.database_url)
    app.state.base_catalog = base_catalog(settings.user_cords)
    # The stored cords and answers, read on the loop (an SQLite file; None otherwise).
    app.state.loop_reader = LoopReader.for_url(settings.database_url)
    app.state.drawn_plots = DrawnPlots(settings.drawn_plot_cache_bytes)
    install_problem_handlers(app)
    document_access(app)
    openapi.install(app)
    # Flat, not included: an included router costs every request a resolution of its own (app.core.flat_routes).
    for prefix, router in ROUTERS:
        add_flat(app, router, prefix)
    docs.install(app)
    return app
