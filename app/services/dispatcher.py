"""The batch dispatcher: a background task that claims queued items and solves them in the pool.

Claiming is atomic (``UPDATE ... WHERE status = 'queued'`` with a row-count
check, and ``FOR UPDATE SKIP LOCKED`` where the database has it), so several
servers can share one database. A claimed item carries a lease that its
server renews while it runs; an item whose lease ran out, or whose server
process on this host is gone, is re-queued (up to ``batch_max_attempts``
runs, then failed with a problem saying so). A run counts from the moment a
worker takes the item, not from its claim, and an item that has run before
is claimed alone: a crash is charged to the items that were being solved,
not to those waiting behind them or to a whole group. Nothing acknowledged is lost:
on shutdown the items in flight go back to the queue. A solved item and its
design case are written in one transaction.
"""

from __future__ import annotations

import asyncio
import itertools
import logging
import math
import os
import socket
import uuid
from dataclasses import dataclass
from datetime import timedelta
from typing import Any

from catalog.loader import Catalog
from pydantic import ValidationError
from sqlalchemy import func, or_, select, update
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from app.core import auth
from app.core.config import Settings
from app.core.db import LoopReader, json_documents, read_transaction, write_transaction
from app.core.errors import Problem, launch_problem, validation_problem
from app.models import Batch, BatchItem, utc_now
from app.schemas.designs import DesignRequest
from app.services import batch_jobs, designs
from app.services.cords import catalog_now
from app.services.solver_pool import BATCH, SolverPool
from solver.domain import LaunchError

log = logging.getLogger(__name__)

#: Problems worth another run of the item: the worker died or was unavailable.
RETRYABLE_SLUGS = {"solver-crashed", "solver-unavailable"}
#: Groups per worker a queue is cut into (at most ``batch_group_size`` items each).
GROUP_ROUNDS = 8
#: Groups each worker has claimed at once: one solving, one prepared and waiting in the pool's queue.
GROUPS_IN_FLIGHT_PER_WORKER = 2


def problem_of(exc: BaseException, item_id: str) -> Problem:
    """The problem document an item's failure is recorded as."""
    if isinstance(exc, Problem):
        return exc
    if isinstance(exc, LaunchError):
        return launch_problem(exc.reason, exc.message, exc.details)
    if isinstance(exc, ValidationError):          # a stored request that no longer validates
        return validation_problem(exc.errors())
    log.error("batch item %s failed", item_id, exc_info=exc)
    return Problem(500, "the service failed on this case; it has been logged", slug="internal-error")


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


def alone_if_run_before(rows: list) -> list:
    """The rows a group claims, oldest first: an item that has run before (its run died: server, worker or lease)
    runs alone, so a later failure is charged to it and not to a whole group; fresh items run together.

    Without this, one kill charges an attempt to every item of every group in flight, and the same groups,
    oldest first, are in flight again at the next kill.
    """
    if rows[0].attempts > 0:
        return rows[:1]
    return [row for row in rows if row.attempts == 0]


class BatchDispatcher:
    """Runs queued batch items in the solver pool, as many at a time as the pool has workers."""

    def __init__(self, sessions: sessionmaker[Session], pool: SolverPool, base: Catalog, settings: Settings,
                 reader: LoopReader | None = None):
        self.sessions = sessions
        self.pool = pool
        self.base = base
        self.reader = reader          # the stored cords read on the event loop (an SQLite file)
        self.settings = settings
        self.server_id = server_identity()
        self.lease = timedelta(seconds=settings.batch_lease_s)
        self._wake = asyncio.Event()
        self._stopping = False
        self._tasks: set[asyncio.Task] = set()
        self._loops: list[asyncio.Task] = []
        self._loop: asyncio.AbstractEventLoop | None = None
        self._owner_turns: dict[str, int] = {}
        self._turns = itertools.count()
        #: Items whose run this server has charged (a worker took them): what a shutdown refunds.
        self._charged: set[str] = set()
        self._charges: set[asyncio.Future] = set()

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
        # The flag as well as the cancel: Python 3.11's wait_for drops a cancel that comes as the event it waits
        # for is set (the result wins), and the groups cancelled here set the dispatch loop's wake-up event.
        self._stopping = True
        for task in [*self._loops, *self._tasks]:
            task.cancel()
        await asyncio.gather(*self._loops, *self._tasks, return_exceptions=True)
        await asyncio.gather(*self._charges, return_exceptions=True)
        await run_in_threadpool(self.release_own)

    # -- the loops ---------------------------------------------------------------
    async def _dispatch(self) -> None:
        while not self._stopping:
            self._wake.clear()                    # before claiming: a wake-up during the claims is not lost
            try:
                # One group more per worker than it runs: the next is prepared and queued while one solves.
                while len(self._tasks) < self.pool.slots * GROUPS_IN_FLIGHT_PER_WORKER:
                    group = await run_in_threadpool(self.claim_group)
                    if not group:
                        break
                    task = asyncio.create_task(self._run(group), name=f"batch-items-{group[0].id}")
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

    def _charge_run(self, ids: list[str]) -> asyncio.Future:
        """A worker took these items: count the run on each of them, in a thread (awaited before the outcome)."""
        charge = asyncio.ensure_future(run_in_threadpool(self.mark_started, ids))
        self._charges.add(charge)
        charge.add_done_callback(self._charges.discard)
        return charge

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

    async def _run(self, group: list[ClaimedItem]) -> None:
        """Solve a group of one owner's items as one pool job: one catalogue read, one hand-over, one commit."""
        settings = self.settings
        owner = group[0].created_by
        auth.set_principal(auth.owner(owner))          # this task's own context
        done: list[tuple[ClaimedItem, Any]] = []       # (item, design case) or (item, (problem, retry))
        try:
            with self.sessions() as session:
                catalog = await catalog_now(session, self.base, self.reader)
            ready, refused = await run_in_threadpool(self.prepare_group, group, catalog)   # off the event loop
            done.extend(refused)
            if ready:
                entries = [designs.job_for(prepared) for _, prepared in ready]
                ids, started = [item.id for item, _ in ready], []
                try:
                    answers = await self.pool.run(
                        batch_jobs.run_group, entries, settings.solver_wall_stop_s,
                        timeout_s=len(entries) * settings.solver_deadline_s, kind=BATCH,
                        caller=f"batch:{owner}", on_start=lambda: started.append(self._charge_run(ids)))
                except Problem as problem:
                    answers = [(False, problem)] * len(ready)
                await asyncio.gather(*started)          # the run's charge is written before its outcome
                for (item, prepared), (ok, answer) in zip(ready, answers):
                    if ok:
                        done.append((item, designs.new_case(prepared.request, answer, catalog)))
                    else:
                        problem = problem_of(answer, item.id)
                        retry = problem.slug in RETRYABLE_SLUGS and item.attempts < settings.batch_max_attempts
                        done.append((item, (problem, retry)))
        except asyncio.CancelledError:
            raise
        except Exception as exc:
            done = [(item, (problem_of(exc, item.id), False)) for item in group]
        await run_in_threadpool(self.record, done)

    def prepare_group(self, group: list[ClaimedItem], catalog: Catalog) -> tuple[list, list]:
        """Validate and prepare each item: (item, prepared design) pairs, and (item, (problem, False)) refusals."""
        ready, refused = [], []
        for item in group:
            try:
                request = DesignRequest.model_validate(item.request)
                ready.append((item, designs.prepare(request, catalog, self.settings.solver_time_limit_s)))
            except Exception as exc:             # noqa: BLE001 - this item's problem, not the group's
                refused.append((item, (problem_of(exc, item.id), False)))
        return ready, refused

    # -- database steps (run in a thread) ----------------------------------------
    def claim_next(self) -> ClaimedItem | None:
        """Claim the oldest queued item of the next owner, or None when there is none."""
        group = self.claim_group(1)
        return group[0] if group else None

    def group_size(self, queued: int) -> int:
        """Items per group: a few rounds per worker (progress, fairness), at most ``batch_group_size``."""
        return max(1, min(self.settings.batch_group_size, math.ceil(queued / (self.pool.slots * GROUP_ROUNDS))))

    def claim_group(self, limit: int | None = None) -> list[ClaimedItem]:
        """Claim up to a group of queued items of one owner (owners take turns; oldest items first); [] when none."""
        with self.sessions() as session:
            for _ in range(10):
                # Whose turn it is, read before the write lock is taken (a scan of every queued item); the claim
                # below takes only what is still queued, and tries again if another server took it all.
                with read_transaction(session):
                    owners = session.execute(
                        select(Batch.created_by, func.count(), func.min(BatchItem.created_at))
                        .join(BatchItem, BatchItem.batch_id == Batch.id).where(BatchItem.status == "queued")
                        .group_by(Batch.created_by)).all()
                if not owners:
                    return []
                owner = min(owners, key=lambda row: (self._owner_turns.get(row[0], -1), row[2]))[0]
                size = limit or self.group_size(sum(row[1] for row in owners))
                # The write lock is held for the claim alone: the items' requests (JSON to decode) are read after it,
                # once they are ours and nothing else changes them.
                with write_transaction(session):
                    rows = session.execute(
                        select(BatchItem.id, BatchItem.attempts)
                        .join(Batch, BatchItem.batch_id == Batch.id)
                        .where(BatchItem.status == "queued", Batch.created_by == owner)
                        .order_by(BatchItem.created_at, BatchItem.position).limit(size)
                        .with_for_update(skip_locked=True, of=BatchItem)).all()
                    if not rows:
                        continue
                    rows = alone_if_run_before(rows)
                    now = utc_now()
                    ids = [row.id for row in rows]
                    session.execute(
                        update(BatchItem).where(BatchItem.id.in_(ids), BatchItem.status == "queued")
                        .values(status="running", claimed_by=self.server_id,
                                started_at=now, lease_expires_at=now + self.lease)
                        .execution_options(synchronize_session=False))
                    ours = set(session.scalars(select(BatchItem.id).where(
                        BatchItem.id.in_(ids), BatchItem.claimed_by == self.server_id,
                        BatchItem.started_at == now, BatchItem.status == "running")).all())
                if ours:
                    self._owner_turns[owner] = next(self._turns)
                    with read_transaction(session):
                        requests = dict(session.execute(
                            select(BatchItem.id, BatchItem.request).where(BatchItem.id.in_(ours))).all())
                    return [ClaimedItem(row.id, requests[row.id], row.attempts + 1, owner)
                            for row in rows if row.id in requests]
            return []                             # lost every race: try again on the next tick

    def _still_owned(self, item: BatchItem | None, item_id: str) -> bool:
        if item is None or item.status != "running" or item.claimed_by != self.server_id:
            log.warning("batch item %s is no longer ours (re-queued after a lapsed lease?); result dropped", item_id)
            return False
        return True

    def succeed(self, claimed: ClaimedItem, case) -> None:
        self.record([(claimed, case)])

    def fail(self, claimed: ClaimedItem, problem: Problem, retry: bool) -> None:
        """Record why the item failed; re-queue it when ``retry``."""
        self.record([(claimed, (problem, retry))])

    def record(self, outcomes: list[tuple[ClaimedItem, Any]]) -> None:
        """Write a group's outcomes in one transaction: each a design case (succeeded) or (problem, retry)."""
        # Every row is built before the write lock is taken, and the group is written in one flush: the lock, which
        # a small design's store waits for, is held for a few statements, not for the ORM's work on each item.
        errors = {claimed.id: outcome[0].document() for claimed, outcome in outcomes if isinstance(outcome, tuple)}
        cases = [outcome for _, outcome in outcomes if not isinstance(outcome, tuple)]
        documents = [*errors.values(), *json_documents(*cases)]
        with self.sessions() as session, write_transaction(session, documents):
            found = {item.id: item for item in session.scalars(
                select(BatchItem).where(BatchItem.id.in_([claimed.id for claimed, _ in outcomes])))}
            owned = [(found[claimed.id], outcome) for claimed, outcome in outcomes
                     if self._still_owned(found.get(claimed.id), claimed.id)]
            session.add_all([outcome for _, outcome in owned if not isinstance(outcome, tuple)])
            session.flush()                       # the design rows before the items that refer to them
            now = utc_now()
            for item, outcome in owned:
                item.claimed_by, item.lease_expires_at = None, None
                if not isinstance(outcome, tuple):
                    item.status, item.design_id, item.error, item.finished_at = "succeeded", outcome.id, None, now
                elif outcome[1]:                  # retry
                    item.status, item.error = "queued", errors[item.id]
                else:
                    item.status, item.error, item.finished_at = "failed", errors[item.id], now
        self._charged.difference_update(claimed.id for claimed, _ in outcomes)

    def mark_started(self, ids: list[str]) -> None:
        """Count a run on each item (still ours and running): a run counts when a worker takes it, so an item that
        waited in the pool's queue when its server died is not charged for it."""
        with self.sessions() as session, write_transaction(session):
            session.execute(
                update(BatchItem).where(BatchItem.id.in_(ids), BatchItem.status == "running",
                                        BatchItem.claimed_by == self.server_id)
                .values(attempts=BatchItem.attempts + 1).execution_options(synchronize_session=False))
        self._charged.update(ids)

    def renew_leases(self) -> None:
        with self.sessions() as session, write_transaction(session):
            session.execute(update(BatchItem)
                            .where(BatchItem.status == "running", BatchItem.claimed_by == self.server_id)
                            .values(lease_expires_at=utc_now() + self.lease))

    def release_own(self) -> None:
        """On shutdown: put the items this server was running back in the queue (their run did not count)."""
        with self.sessions() as session, write_transaction(session):
            mine = (BatchItem.status == "running", BatchItem.claimed_by == self.server_id)
            session.execute(update(BatchItem).where(*mine, BatchItem.id.in_(self._charged))
                            .values(attempts=BatchItem.attempts - 1).execution_options(synchronize_session=False))
            released = session.execute(
                update(BatchItem).where(*mine).values(status="queued", claimed_by=None, lease_expires_at=None)
                .execution_options(synchronize_session=False)).rowcount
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
