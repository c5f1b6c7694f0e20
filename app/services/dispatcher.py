"""The batch dispatcher: a background task that claims queued items and solves them in the pool.

Claiming is atomic (``UPDATE ... WHERE status = 'queued'`` with a row-count
check, and ``FOR UPDATE SKIP LOCKED`` where the database has it), so several
servers can share one database. A claimed item carries a lease that its
server renews while it runs; an item whose lease ran out, or whose server
process on this host is gone, is re-queued (up to ``batch_max_attempts``
runs, then failed with a problem saying so). Nothing acknowledged is lost:
on shutdown the items in flight go back to the queue. A solved item and its
design case are written in one transaction.
"""

from __future__ import annotations

import asyncio
import logging
import os
import socket
import uuid
from dataclasses import dataclass
from datetime import timedelta
from typing import Any

from catalog.loader import Catalog
from pydantic import ValidationError
from sqlalchemy import or_, select, update
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from app.core import auth
from app.core.config import Settings
from app.core.db import write_transaction
from app.core.errors import Problem, launch_problem, validation_problem
from app.models import BatchItem, utc_now
from app.schemas.designs import DesignRequest
from app.services import designs
from app.services.cords import catalog_for
from app.services.solver_pool import SolverPool
from solver.domain import LaunchError

log = logging.getLogger(__name__)

#: Problems worth another run of the item: the worker died or was unavailable.
RETRYABLE_SLUGS = {"solver-crashed", "solver-unavailable"}


@dataclass(frozen=True)
class ClaimedItem:
    id: str
    request: dict[str, Any]
    attempts: int
    #: Who queued the batch: the item runs on their behalf (their cords, their name on the design).
    created_by: str = auth.ANONYMOUS


def server_identity() -> str:
    return f"{socket.gethostname()}/{os.getpid()}/{uuid.uuid4().hex[:8]}"


def _process_gone(claimed_by: str | None) -> bool:
    """True when ``claimed_by`` names a server process on this host that no longer exists."""
    try:
        host, pid, _ = (claimed_by or "").split("/")
        if host != socket.gethostname() or int(pid) == os.getpid():
            return False
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return True
    except (ValueError, PermissionError, OSError):
        return False
    return False


class BatchDispatcher:
    """Runs queued batch items in the solver pool, as many at a time as the pool has workers."""

    def __init__(self, sessions: sessionmaker[Session], pool: SolverPool, base: Catalog, settings: Settings):
        self.sessions = sessions
        self.pool = pool
        self.base = base
        self.settings = settings
        self.server_id = server_identity()
        self.lease = timedelta(seconds=settings.batch_lease_s)
        self._wake = asyncio.Event()
        self._tasks: set[asyncio.Task] = set()
        self._loops: list[asyncio.Task] = []
        self._loop: asyncio.AbstractEventLoop | None = None

    # -- life cycle -----------------------------------------------------------
    async def start(self) -> None:
        self._loop = asyncio.get_running_loop()
        await run_in_threadpool(self.recover)
        self._loops = [asyncio.create_task(self._dispatch(), name="batch-dispatch"),
                       asyncio.create_task(self._renew(), name="batch-leases")]

    def wake(self) -> None:
        """Look for queued items now (callable from any thread)."""
        if self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._wake.set)

    async def stop(self) -> None:
        for task in [*self._loops, *self._tasks]:
            task.cancel()
        await asyncio.gather(*self._loops, *self._tasks, return_exceptions=True)
        await run_in_threadpool(self.release_own)

    # -- the loops ---------------------------------------------------------------
    async def _dispatch(self) -> None:
        while True:
            self._wake.clear()                    # before claiming: a wake-up during the claims is not lost
            try:
                while len(self._tasks) < self.pool.slots:
                    item = await run_in_threadpool(self.claim_next)
                    if item is None:
                        break
                    task = asyncio.create_task(self._run(item), name=f"batch-item-{item.id}")
                    self._tasks.add(task)
                    task.add_done_callback(self._finished)
            except asyncio.CancelledError:
                raise
            except Exception:
                log.exception("batch dispatcher: claiming failed; retrying")
            try:
                await asyncio.wait_for(self._wake.wait(), self.settings.batch_poll_interval_s)
            except TimeoutError:
                pass

    def _finished(self, task: asyncio.Task) -> None:
        self._tasks.discard(task)
        self._wake.set()

    async def _renew(self) -> None:
        interval = self.settings.batch_lease_s / 3
        while True:
            await asyncio.sleep(interval)
            try:
                await run_in_threadpool(self.renew_leases)
                await run_in_threadpool(self.recover)
            except Exception:
                log.exception("batch dispatcher: lease renewal failed")

    async def _run(self, item: ClaimedItem) -> None:
        settings = self.settings
        auth.set_principal(auth.owner(item.created_by))          # this task's own context
        try:
            request = DesignRequest.model_validate(item.request)
            with self.sessions() as session:
                catalog = await run_in_threadpool(catalog_for, session, self.base)
            prepared = designs.prepare(request, catalog, settings.solver_time_limit_s)
            solved = await designs.solve(self.pool, prepared, settings.solver_deadline_s)
            await run_in_threadpool(self.succeed, item, designs.new_case(prepared.request, solved, catalog))
        except asyncio.CancelledError:
            raise
        except Problem as problem:
            retry = problem.slug in RETRYABLE_SLUGS and item.attempts < settings.batch_max_attempts
            await run_in_threadpool(self.fail, item, problem, retry)
        except LaunchError as exc:
            await run_in_threadpool(self.fail, item, launch_problem(exc.reason, exc.message, exc.details), False)
        except ValidationError as exc:          # a stored request that no longer validates
            await run_in_threadpool(self.fail, item, validation_problem(exc.errors()), False)
        except Exception:
            log.exception("batch item %s failed", item.id)
            await run_in_threadpool(self.fail, item, Problem(500, "the service failed on this case; it has been "
                                                                  "logged", slug="internal-error"), False)

    # -- database steps (run in a thread) ----------------------------------------
    def claim_next(self) -> ClaimedItem | None:
        """Claim the oldest queued item, or None when there is none."""
        with self.sessions() as session:
            for _ in range(10):
                with write_transaction(session):
                    item = session.scalars(
                        select(BatchItem).where(BatchItem.status == "queued")
                        .order_by(BatchItem.created_at, BatchItem.position).limit(1)
                        .with_for_update(skip_locked=True)).first()
                    if item is None:
                        return None
                    now = utc_now()
                    claimed = session.execute(
                        update(BatchItem).where(BatchItem.id == item.id, BatchItem.status == "queued")
                        .values(status="running", claimed_by=self.server_id, attempts=BatchItem.attempts + 1,
                                started_at=now, lease_expires_at=now + self.lease)
                        .execution_options(synchronize_session=False)).rowcount
                    if claimed == 1:
                        return ClaimedItem(item.id, item.request, item.attempts + 1, item.batch.created_by)
            return None                           # lost every race: try again on the next tick

    def _owned(self, session: Session, item_id: str) -> BatchItem | None:
        item = session.get(BatchItem, item_id)
        if item is None or item.status != "running" or item.claimed_by != self.server_id:
            log.warning("batch item %s is no longer ours (re-queued after a lapsed lease?); result dropped", item_id)
            return None
        return item

    def succeed(self, claimed: ClaimedItem, case) -> None:
        with self.sessions() as session, write_transaction(session):
            item = self._owned(session, claimed.id)
            if item is None:
                return
            session.add(case)
            session.flush()                       # the design row before the item that refers to it
            item.status, item.design_id, item.error = "succeeded", case.id, None
            item.finished_at, item.claimed_by, item.lease_expires_at = utc_now(), None, None

    def fail(self, claimed: ClaimedItem, problem: Problem, retry: bool) -> None:
        """Record why the item failed; re-queue it when ``retry``."""
        with self.sessions() as session, write_transaction(session):
            item = self._owned(session, claimed.id)
            if item is None:
                return
            item.claimed_by, item.lease_expires_at, item.error = None, None, problem.document()
            if retry:
                item.status = "queued"
            else:
                item.status, item.finished_at = "failed", utc_now()

    def renew_leases(self) -> None:
        with self.sessions() as session, write_transaction(session):
            session.execute(update(BatchItem)
                            .where(BatchItem.status == "running", BatchItem.claimed_by == self.server_id)
                            .values(lease_expires_at=utc_now() + self.lease))

    def release_own(self) -> None:
        """On shutdown: put the items this server was running back in the queue (their run did not count)."""
        with self.sessions() as session, write_transaction(session):
            released = session.execute(
                update(BatchItem).where(BatchItem.status == "running", BatchItem.claimed_by == self.server_id)
                .values(status="queued", claimed_by=None, lease_expires_at=None,
                        attempts=BatchItem.attempts - 1)).rowcount
        if released:
            log.info("batch dispatcher: %d running item(s) returned to the queue", released)

    def recover(self) -> None:
        """Re-queue (or, past the attempt limit, fail) items whose server died."""
        now = utc_now()
        with self.sessions() as session, write_transaction(session):
            running = session.scalars(select(BatchItem).where(
                BatchItem.status == "running",
                or_(BatchItem.claimed_by.is_(None), BatchItem.claimed_by != self.server_id))).all()
            for item in running:
                if not (item.lease_expires_at is None or item.lease_expires_at < now or _process_gone(item.claimed_by)):
                    continue
                log.warning("batch item %s was left running by %s; %s", item.id, item.claimed_by,
                            "re-queued" if item.attempts < self.settings.batch_max_attempts else "failed")
                item.claimed_by, item.lease_expires_at = None, None
                if item.attempts < self.settings.batch_max_attempts:
                    item.status = "queued"
                else:
                    item.status, item.finished_at = "failed", now
                    item.error = Problem(
                        500, f"the server running this case stopped {item.attempts} times before it finished; "
                             "it is not retried again", slug="abandoned", title="Case abandoned").document()
