"""Where the solver runs: a pool of worker processes, or one thread for tests.

IPOPT is not thread-safe and the solver caches CasADi functions per thread,
so solver objects are never shared: in process mode each worker is a
separate ``spawn``-ed process that warms its own solver in its initializer;
in thread mode (``worker_processes=0``) everything runs on a single solver
thread. Requests ``await`` the pool (``asyncio.wrap_future``), so a long
solve blocks nobody.

Admission: at most one job per worker is handed over at a time (a
semaphore); the time limit runs from the hand-over, not from the queue. A
worker that dies (``BrokenProcessPool``) is answered with a 503 problem and
the pool is replaced; a job past its limit is answered 504 (its slot stays
taken until the worker really finishes).
"""

from __future__ import annotations

import asyncio
import gc
import logging
import multiprocessing
import os
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable

from app.core.errors import Problem
from app.services import jobs

log = logging.getLogger(__name__)


#: How often a worker checks that the server that started it is still alive [s].
ORPHAN_CHECK_INTERVAL_S = 1.0
#: How long the start waits for every worker to warm up [s].
WARM_UP_TIMEOUT_S = 300.0
#: How long shutdown waits for jobs in flight before leaving the workers to exit on their own [s].
SHUTDOWN_WAIT_S = 15.0


def _exit_when_orphaned(parent_pid: int) -> None:
    """A worker whose server died (SIGKILL, OOM) must not live on: exit once the parent is gone."""
    while True:
        time.sleep(ORPHAN_CHECK_INTERVAL_S)
        if os.getppid() != parent_pid:
            os._exit(0)


def _warm_up() -> None:
    try:
        report = jobs.warm_up()
        log.info("solver worker %s warm in %.2f s", report["pid"], report["seconds"])
    except Exception:                       # a failed warm-up must not break the pool: jobs build lazily
        log.exception("solver warm-up failed; functions will be built on first use")


def _initialize_worker(warm: bool, check_ins) -> None:
    """Runs first in every worker: watch the parent, warm the solver, then say so on ``check_ins``."""
    threading.Thread(target=_exit_when_orphaned, args=(os.getppid(),), name="orphan-watch", daemon=True).start()
    if warm:
        _warm_up()
    check_ins.put(os.getpid())


class SolverPool:
    """Runs :mod:`app.services.jobs` functions off the event loop."""

    def __init__(self, worker_processes: int, warm_up: bool = True):
        self.worker_processes = worker_processes
        self.warm_up = warm_up
        self.mode = "process" if worker_processes > 0 else "thread"
        self.slots = max(worker_processes, 1)
        self.ready = False
        self.warm_up_error: str | None = None
        self.restarts = 0
        self.worker_pids: list[int] = []
        self._executor: Executor | None = None
        self._semaphore: asyncio.Semaphore | None = None
        self._warm_task: asyncio.Task | None = None
        self._check_ins = None

    # -- life cycle -----------------------------------------------------------
    def _new_executor(self) -> Executor:
        if self.mode == "thread":
            return ThreadPoolExecutor(max_workers=1, thread_name_prefix="solver")
        context = multiprocessing.get_context("spawn")
        self._check_ins = context.Queue()
        return ProcessPoolExecutor(max_workers=self.worker_processes, mp_context=context,
                                   initializer=_initialize_worker, initargs=(self.warm_up, self._check_ins))

    async def start(self) -> None:
        """Create the workers and warm them in the background (see :attr:`ready`)."""
        self._semaphore = asyncio.Semaphore(self.slots)
        self._executor = self._new_executor()
        self._warm_task = asyncio.create_task(self._warm_all(), name="solver-warm-up")

    async def _warm_all(self) -> None:
        try:
            if self.mode == "thread":
                if self.warm_up:
                    await self.run(_warm_up, timeout_s=None)
            else:
                # Workers are spawned on demand: one task each starts them all; each checks in once warm.
                check_ins = self._check_ins
                await asyncio.gather(*(self.run(jobs.process_id, timeout_s=None)
                                       for _ in range(self.worker_processes)))
                self.worker_pids = sorted([await asyncio.to_thread(check_ins.get, True, WARM_UP_TIMEOUT_S)
                                           for _ in range(self.worker_processes)])
                log.info("solver pool ready: %d workers (pids %s)", len(self.worker_pids), self.worker_pids)
            self.ready = True
        except Exception as exc:  # noqa: BLE001 - reported by /health
            self.warm_up_error = f"{type(exc).__name__}: {exc}"
            log.exception("solver pool failed to start")

    async def wait_ready(self, timeout_s: float | None = None) -> bool:
        if self._warm_task is not None:
            await asyncio.wait_for(asyncio.shield(self._warm_task), timeout_s)
        return self.ready

    async def close(self) -> None:
        """Cancel queued jobs, let running ones finish (up to :data:`SHUTDOWN_WAIT_S`), stop the workers."""
        if self._warm_task is not None and not self._warm_task.done():
            self._warm_task.cancel()
        executor, self._executor = self._executor, None
        if executor is not None:
            try:
                await asyncio.wait_for(asyncio.to_thread(executor.shutdown, wait=True, cancel_futures=True),
                                       SHUTDOWN_WAIT_S)
            except TimeoutError:
                log.warning("solver jobs still running after %.0f s at shutdown; not waiting for them",
                            SHUTDOWN_WAIT_S)
        if self._check_ins is not None:
            self._check_ins.close()
            self._check_ins = None
        # Free the queues' semaphores now: uvicorn ends the process by re-raising the stop signal, which skips the
        # interpreter's finalisation (and multiprocessing would report them leaked).
        del executor
        gc.collect()

    # -- running ---------------------------------------------------------------
    def _replace(self, broken: Executor) -> None:
        if self._executor is broken:
            log.error("a solver worker died; replacing the pool")
            self.restarts += 1
            self.worker_pids = []           # the new workers start on demand
            if self._check_ins is not None:
                self._check_ins.close()
            self._executor = self._new_executor()
            broken.shutdown(wait=False, cancel_futures=True)

    async def run(self, fn: Callable[..., Any], *args: Any, timeout_s: float | None) -> Any:
        """``fn(*args)`` in a worker. Raises 503 (worker died, or shutting down) / 504 (time limit) problems."""
        if self._executor is None or self._semaphore is None:
            raise Problem(503, "the solver is not running (the service is starting or stopping)",
                          slug="solver-unavailable")
        loop = asyncio.get_running_loop()
        await self._semaphore.acquire()
        executor = self._executor
        try:
            future: Future = executor.submit(fn, *args)
        except (BrokenProcessPool, RuntimeError) as exc:
            self._semaphore.release()
            self._replace(executor)
            raise Problem(503, f"the solver pool was unavailable ({exc}); it has been restarted: retry",
                          slug="solver-unavailable", headers={"Retry-After": "1"}) from None
        future.add_done_callback(lambda _: self._release_from_thread(loop))
        try:
            return await asyncio.wait_for(asyncio.shield(asyncio.wrap_future(future)), timeout_s)
        except TimeoutError:
            raise Problem(504, f"the solver did not answer within {timeout_s:g} s; try a smaller search "
                               "(fewer cords, a fixed cord length) or retry later",
                          slug="solver-timeout") from None
        except BrokenProcessPool:
            self._replace(executor)
            raise Problem(503, "the solver worker running this request died; the pool has been restarted: "
                               "retry", slug="solver-crashed", headers={"Retry-After": "1"}) from None

    def _release_from_thread(self, loop: asyncio.AbstractEventLoop) -> None:
        try:
            loop.call_soon_threadsafe(self._semaphore.release)
        except RuntimeError:           # the loop is closed: the service is shutting down
            pass

    def describe(self) -> dict[str, Any]:
        return {"mode": self.mode, "workers": self.worker_processes, "ready": self.ready, "restarts": self.restarts,
                "worker_pids": self.worker_pids, **({"error": self.warm_up_error} if self.warm_up_error else {})}
