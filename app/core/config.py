"""The service's settings: one class, read from the environment.

``DATABASE_URL``, ``HOST`` and ``PORT`` are read unprefixed (what hosting
platforms set); every other setting also reads ``CATAPULT_<NAME>``, e.g.
``CATAPULT_WORKER_PROCESSES=4``.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import AliasChoices, Field
from pydantic_settings import BaseSettings, SettingsConfigDict


def checkout_root() -> Path:
    """The source checkout holding this package, or the working directory when installed elsewhere."""
    candidate = Path(__file__).resolve().parents[2]
    return candidate if (candidate / "pyproject.toml").is_file() else Path.cwd()


def default_database_url() -> str:
    return f"sqlite:///{checkout_root() / 'var' / 'catapult.sqlite3'}"


def _unprefixed(name: str) -> AliasChoices:
    """Read ``NAME`` or ``CATAPULT_NAME`` from the environment."""
    return AliasChoices(name, f"CATAPULT_{name}")


class Settings(BaseSettings):
    """Everything the service can be told at start-up."""

    model_config = SettingsConfigDict(env_prefix="CATAPULT_", populate_by_name=True, extra="ignore")

    database_url: str = Field(
        default_factory=default_database_url, validation_alias=_unprefixed("DATABASE_URL"),
        description="SQLAlchemy URL; default an SQLite file var/catapult.sqlite3 in the checkout. "
                    "PostgreSQL: postgresql+psycopg://user:password@host/db")
    host: str = Field("127.0.0.1", validation_alias=_unprefixed("HOST"))
    port: int = Field(8000, ge=0, le=65535, validation_alias=_unprefixed("PORT"))
    worker_processes: int = Field(
        2, ge=0, le=64,
        description="Solver processes; 0 solves in-process on one thread (tests, debugging)")
    warm_up_solver: bool = Field(True, description="Build the solver's CasADi functions in each worker at start")
    solver_time_limit_s: float = Field(
        30.0, gt=0, le=3600,
        description="Work the sizing search may do per design [s], in seconds of a reference machine's CPU time "
                    "(IPOPT iterations, integration steps and bounds at fixed costs), so a case gives the same "
                    "status under any load; the wall-clock wait is bounded by this plus solver_grace_s")
    solver_grace_s: float = Field(
        30.0, ge=0, le=3600,
        description="Extra time past the limit before a request is answered 504 [s]")
    solver_kill_grace_s: float = Field(
        5.0, ge=0, le=3600,
        description="A worker still on a job this long after the job's 504 is killed and replaced [s]")
    solver_queue_limit: int = Field(
        64, ge=1, le=100_000, description="Most interactive requests waiting for a solver worker; more are 503")
    solver_queue_limit_per_caller: int = Field(
        16, ge=1, le=100_000, description="Most requests of one caller (API key, or address) waiting; more are 503")
    solver_reserve_workers: int = Field(
        1, ge=0, le=16, description="Extra solver processes that take only interactive requests of callers whose "
                                    "recent requests were short, so a small design starts at once under load")
    solver_reserve_max_job_s: float = Field(
        0.5, gt=0, le=3600,
        description="A caller whose recent requests took on average more CPU time than this in the solver does not "
                    "use the reserve [s]")
    requests_in_flight_per_caller: int = Field(
        16, ge=1, le=100_000,
        description="Most requests of one caller (API key, or address without one) the server holds at once, counted "
                    "from arrival, before the body is read; more are 429 with Retry-After (/health and static assets "
                    "are not counted)")
    worker_nice: int = Field(
        10, ge=0, le=19, description="Nice value of the general solver processes (the reserve and the server run at "
                                     "0): the reserve's small requests and the server win the CPU from the heavy "
                                     "callers' work, which also yields to everything else on the host (0: an even "
                                     "share)")
    worker_max_rss_mb: float = Field(
        600.0, gt=0, description="A solver process holding more resident memory than this after a job is "
                                 "replaced by a fresh one [MB]")
    batch_group_size: int = Field(
        16, ge=1, le=1000, description="Most batch or sweep items one worker solves in one go (one catalogue read, "
                                       "one hand-over, one database transaction)")
    max_body_bytes: int = Field(1_048_576, ge=1024, description="Largest request body accepted [bytes]; more is 413")
    drawn_plot_cache_bytes: int = Field(
        32 * 1024 * 1024, ge=0, le=4 * 1024**3,
        description="Memory for plots drawn from stored documents (calibrations, cord tests, trade studies, sweep "
                    "maps, a case's cord curve), kept to answer their next read without drawing again [bytes]; 0 "
                    "keeps none")
    max_batch_cases: int = Field(200, ge=1, le=100_000, description="Most design cases one batch may hold")
    max_sweep_points: int = Field(10_000, ge=1, le=100_000, description="Most grid points one sweep may hold")
    batch_poll_interval_s: float = Field(
        1.0, gt=0, le=60, description="How often the batch dispatcher looks for queued items [s]")
    batch_lease_s: float = Field(
        60.0, gt=0, le=86_400,
        description="A running batch item whose server stopped renewing it for this long is re-queued [s]")
    batch_max_attempts: int = Field(3, ge=1, le=100, description="Runs of one batch item before it is failed")
    run_migrations: bool = Field(True, description="Upgrade the database schema to head on start")
    user_cords: str | None = Field(
        None,
        description="Path of a user cord file (CATAPULT_USER_CORDS), passed through to the catalogue")
    log_level: str = Field("info", description="Log level of the service and uvicorn")
    secret_key: str | None = Field(
        None, min_length=32, description="Signs the HTML forms' CSRF tokens (CATAPULT_SECRET_KEY); the same on every "
                                         "server sharing a database. Omitted: random per process")

    @property
    def solver_deadline_s(self) -> float:
        """How long a request waits for the solver before it is answered 504 [s]."""
        return self.solver_time_limit_s + self.solver_grace_s

    @property
    def solver_wall_stop_s(self) -> float:
        """When (from arrival; a batch item: from its start) the solver stops in wall time with its best answer [s].

        Half the grace past the limit: the limit counts work, about 0.8 of a search's CPU time, so a search that
        uses its whole allowance needs more than the limit in wall time; the other half is left to answer.
        """
        return self.solver_time_limit_s + self.solver_grace_s / 2
