"""Where the solver runs: worker processes of our own, or one thread for tests.

IPOPT is not thread-safe and the solver caches CasADi functions per thread,
so solver objects are never shared: in process mode each worker is a
separate process, talking to the server over its own pipe; in thread mode
(``worker_processes=0``) everything runs on a single solver thread. Requests
``await`` their job, so a long solve blocks nobody.

- **Warm once.** On Linux the workers are forked by multiprocessing's fork
  server, a clean single-threaded process that imports the solver and builds
  its functions once (:mod:`app.services.zygote`); every worker, a replaced
  one too, starts as a copy of that warm state. Elsewhere (or if the fork
  server cannot start) each worker is ``spawn``-ed and warms itself.

The pool is its own scheduler, so that it can keep its promises:

- **Deadlines from arrival.** A request's deadline counts from the instant it
  arrived (:mod:`app.core.arrival`), queue time included; a batch item's from
  the moment a worker takes it (it waited in the database, not in a
  request). The solver is handed the deadline minus the grace
  (``deadline_monotonic_s`` of the problem), so it stops with its best
  answer; at the deadline the request is answered 504, and a worker still on
  the job ``kill_grace_s`` later is killed and replaced.
- **A bounded queue.** At most ``queue_limit`` interactive jobs wait (and
  ``queue_limit_per_caller`` of one caller); past that, a 503 problem with
  ``Retry-After``.
- **Interactive first, fair shares.** A free worker takes interactive work
  (designs, simulations, field tools) before batch items, and within each
  class serves callers (API key, or client address) round-robin.
- **A reserve.** ``reserve_workers`` extra processes (nice 0, the general
  workers run at ``worker_nice``) take only interactive jobs of callers with
  nothing running whose recent jobs were short, so that a small design starts
  at once even while heavy callers hold every general worker.
- **Bounded memory.** A worker whose resident memory passes
  ``max_rss_bytes`` after a job is retired and a fresh one started.

A worker that dies is answered with a 503 problem and replaced.
"""

from __future__ import annotations

import asyncio
import ctypes
import dataclasses
import itertools
import logging
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import OrderedDict, deque
from concurrent.futures import ThreadPoolExecutor
from multiprocessing.reduction import ForkingPickler
from dataclasses import dataclass, field
from typing import Any, Callable

from app.core import arrival, auth, caller_limit
from app.core.errors import Problem
from app.services import jobs

log = logging.getLogger(__name__)


#: How often a worker checks that the server that started it is still alive [s].
ORPHAN_CHECK_INTERVAL_S = 1.0
#: How long the start waits for every worker to warm up [s].
WARM_UP_TIMEOUT_S = 300.0
#: How long shutdown waits for jobs in flight before stopping the workers anyway [s].
SHUTDOWN_WAIT_S = 15.0
#: Weight of the latest job in a caller's running mean job time (what the reserve looks at).
JOB_TIME_WEIGHT = 0.5
#: Longest Retry-After a full queue suggests [s].
RETRY_AFTER_MAX_S = 60
#: A caller with more interactive jobs than this waiting does not use the reserve.
RESERVE_MAX_WAITING = 1
#: A caller whose recent requests found another of its own in the pool more often than this does not use it.
RESERVE_MAX_OVERLAP = 0.5
#: Where a new caller's running mean of overlaps starts: as if its requests overlapped, so that one request alone
#: makes it light (1 → 0.5) and a second sent before the first is done keeps it off (0.75). Started at 0, a caller
#: opening with several requests at once had 0.5 after its second and took the reserve once its first was done.
NEW_CALLER_OVERLAP = 1.0
#: A job message up to this size is written to the idle worker's pipe from the event loop (the pipe's buffer,
#: 64 KiB on Linux, takes it without blocking); a larger one from a thread of its own, as the worker reads it.
INLINE_SEND_MAX_BYTES = 32_768
INTERACTIVE, BATCH = "interactive", "batch"
KINDS = (INTERACTIVE, BATCH)
#: Workers forked from the warm fork server; where not available, spawned (each warms itself).
FORKSERVER, SPAWN = "forkserver", "spawn"
#: What the fork server preloads: the solver's imports and its warm-up.
ZYGOTE_MODULE = "app.services.zygote"
#: How a worker came by its warm solver: forked from the warm fork server, or built itself.
INHERITED, SELF = "inherited", "self"


def forkserver_usable() -> bool:
    """Whether workers may be forked from the fork server: Linux (``PR_SET_PDEATHSIG`` ties a forked worker to it;
    forking a process that loaded CasADi and the math libraries is only known to be safe there), and a
    multiprocessing that keeps the fork server's "alive" pipe where :func:`_forked_parent` lets go of it (a private
    attribute: a forked worker that could not close it would keep the fork server alive after a killed server)."""
    from multiprocessing import forkserver

    return (sys.platform.startswith("linux") and FORKSERVER in multiprocessing.get_all_start_methods()
            and hasattr(getattr(forkserver, "_forkserver", None), "_forkserver_alive_fd"))


def default_start_method(warm_up: bool = True) -> str:
    """The fork server where :func:`forkserver_usable` and the workers are to be warm; ``spawn`` elsewhere, and for
    cold workers (their start costs only the imports, and the one fork server of a process is a warm one)."""
    return FORKSERVER if warm_up and forkserver_usable() else SPAWN


# -- inside a worker process ---------------------------------------------------------------------------------------
def resident_bytes() -> int | None:
    """This process's resident set size [bytes] (Linux ``/proc``; None elsewhere)."""
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


def _exit_when_orphaned(parent_pid: int, server_pid: int) -> None:
    """A worker whose server died (SIGKILL, OOM) must not live on: exit once its parent (the server, or the fork
    server, which exits with it) is gone, or the server is."""
    while True:
        time.sleep(ORPHAN_CHECK_INTERVAL_S)
        if os.getppid() != parent_pid or not _alive(server_pid):
            os._exit(0)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:                          # exists, but not ours to signal
        pass
    return True


def _warm_up() -> str:
    try:
        report = jobs.warm_up()
        log.info("solver worker warm in %.2f s", report["seconds"])
    except Exception:                       # a failed warm-up must not break the pool: jobs build lazily
        log.exception("solver warm-up failed; functions will be built on first use")
    return SELF


def _forked_parent() -> int:
    """In a worker forked by the fork server: let go of the server's "alive" pipe and return the fork server's pid.

    Every forked child inherits the write end of the pipe whose end-of-file tells the fork server its client (our
    server) is gone; a worker holding it would keep the fork server, and so itself, alive after a killed server."""
    from multiprocessing import forkserver

    server = getattr(forkserver, "_forkserver", None)
    alive_fd = getattr(server, "_forkserver_alive_fd", None)
    if alive_fd is not None:
        try:
            os.close(alive_fd)
        except OSError:
            pass
        server._forkserver_alive_fd = None
    zygote = sys.modules.get(ZYGOTE_MODULE)
    return zygote.PID if zygote is not None else os.getppid()


def _inherited_warm_up() -> bool:
    """Whether this process was forked from a fork server that warmed up successfully."""
    zygote = sys.modules.get(ZYGOTE_MODULE)
    return zygote is not None and zygote.warm_report() is not None


#: prctl(2) option: the signal the kernel sends this process when the thread that started it exits.
PR_SET_PDEATHSIG = 1


def _die_with_server() -> None:
    """Linux: SIGKILL this worker the moment its server goes. The orphan watch thread below needs the GIL, which a
    worker inside a long CasADi build or IPOPT solve may hold for seconds; the kernel's signal does not wait."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):       # not Linux: the watch thread alone
        pass


def _worker_main(conn, warm: bool, nice: int, server_pid: int, forked: bool = False) -> None:
    """A worker process: warm up (or inherit the fork server's warm state), say so with how it came by it, then
    run ``("run", fn, args)`` messages until ``("stop",)``.

    ``server_pid``: the server, passed along because a server killed while this one was still importing leaves it
    a child of init before it could ask for its parent. ``forked``: started by the fork server, its parent, which
    exits with the server.
    """
    _die_with_server()
    parent_pid = _forked_parent() if forked else server_pid
    if os.getppid() != parent_pid or not _alive(server_pid):
        os._exit(0)
    threading.Thread(target=_exit_when_orphaned, args=(parent_pid, server_pid), name="orphan-watch",
                     daemon=True).start()
    warmed = None
    if forked and _inherited_warm_up():
        warmed = INHERITED
    elif warm:
        warmed = _warm_up()
    if nice:                                  # after the warm-up: a busy machine must not slow the start
        try:
            os.nice(nice)
        except OSError:
            pass
    conn.send(("ready", os.getpid(), resident_bytes(), warmed))
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message[0] != "run":
            return
        _, fn, args = message
        received_s = time.monotonic()         # the system's clock, the server's too: where the hand-over's time goes
        started_s = time.process_time()       # CPU time: what the job costs, however busy the host
        try:
            reply = ("done", True, fn(*args), resident_bytes(), time.process_time() - started_s)
        except BaseException as exc:          # noqa: BLE001 - every failure goes back to the caller
            reply = ("done", False, exc, resident_bytes(), time.process_time() - started_s)
        ran = (received_s, time.monotonic())
        try:
            conn.send(reply + ran)
        except OSError:                       # the server is gone (its fork server is going too): nothing to tell
            return
        except Exception as exc:              # noqa: BLE001 - an answer that does not pickle
            conn.send(("done", False, RuntimeError(f"the job's answer could not be sent: {exc}"), resident_bytes(),
                       reply[4], *ran))


# -- in the server ----------------------------------------------------------------------------------------------
def with_deadline(args: tuple[Any, ...], deadline_monotonic_s: float) -> tuple[Any, ...]:
    """``args`` with every problem that takes a deadline (a dataclass with ``deadline_monotonic_s``) given this one,
    unless it has an earlier one."""
    out = []
    for arg in args:
        if dataclasses.is_dataclass(arg) and not isinstance(arg, type) and hasattr(arg, "deadline_monotonic_s"):
            current = arg.deadline_monotonic_s
            if current is None or current > deadline_monotonic_s:
                arg = dataclasses.replace(arg, deadline_monotonic_s=deadline_monotonic_s)
        out.append(arg)
    return tuple(out)


@dataclass(eq=False)
class _Job:
    fn: Callable[..., Any]
    args: tuple[Any, ...]
    kind: str
    caller: str
    timeout_s: float | None
    #: Absolute (``time.monotonic()``) instant of the 504; None until a worker takes it when it counts from there.
    deadline_s: float | None
    future: asyncio.Future
    sequence: int
    queued_s: float = field(default_factory=time.monotonic)
    started_s: float | None = None
    #: Filled in when it ends: the CPU time the function took in the worker [s].
    solve_s: float | None = None
    #: In a worker process: when it took the job, when it was done, when the server read its answer (monotonic) [s].
    ran_s: tuple[float, float, float] | None = None
    worker: "_Worker | None" = None
    abandoned: bool = False
    timers: list[asyncio.TimerHandle] = field(default_factory=list)
    #: Called on the event loop when a worker takes the job (a batch item's run starts there, not when queued).
    on_start: Callable[[], None] | None = None
    #: Whether the reserve may take it (see :meth:`SolverPool.run`).
    reserve_ok: bool = True


class _Worker:
    """One solver: a process and its pipe, or (thread mode) a one-thread executor."""

    def __init__(self, pool: "SolverPool", number: int, reserve: bool):
        self.pool = pool
        self.number = number
        self.reserve = reserve
        self.state = "starting"            # starting -> idle <-> busy -> stopped
        self.job: _Job | None = None
        self.pid: int | None = None
        self.rss_bytes: int | None = None
        self.jobs_done = 0
        #: How it came by its warm solver (:data:`INHERITED`, :data:`SELF`; None: no warm-up asked), once in.
        self.warmed: str | None = None
        self._process = None
        self._conn = None
        self._executor: ThreadPoolExecutor | None = None
        #: Set once the process exists (a fork server's first fork waits for its warm-up: in its own thread).
        self._launched = threading.Event()

    # -- start / stop ---------------------------------------------------------------------------------------
    def start(self) -> None:
        pool = self.pool
        if pool.mode == "thread":
            self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="solver")
            self.pid = os.getpid()
            if pool.warm_up:
                self.state = "busy"
                future = self._executor.submit(_warm_up)
                future.add_done_callback(lambda f: pool._call_soon(pool._checked_in, self, os.getpid(), None,
                                                                   f.result()))
            else:
                self.state = "idle"
            return
        forked = pool.start_method == FORKSERVER
        context = multiprocessing.get_context(pool.start_method)
        if forked:                             # read when the fork server starts (one per server process)
            context.set_forkserver_preload([ZYGOTE_MODULE])
        parent_end, child_end = context.Pipe()
        nice = 0 if self.reserve else pool.worker_nice
        self._process = context.Process(target=_worker_main,
                                        args=(child_end, pool.warm_up, nice, os.getpid(), forked),
                                        name=f"solver-{self.number}", daemon=True)
        if forked:
            # Off the event loop: the first fork waits for the fork server's warm-up. (A spawned worker is started
            # here, on the loop's thread, which lives as long as the server: its PR_SET_PDEATHSIG fires when the
            # thread that started it ends. A forked worker's fires when the fork server goes.)
            threading.Thread(target=self._launch_and_watch, args=(parent_end, child_end),
                             name=f"solver-{self.number}-launch", daemon=True).start()
        else:
            self._launch(parent_end, child_end)
            self._watch()

    def _launch(self, parent_end, child_end) -> None:
        self._process.start()
        self.pid = self._process.pid
        child_end.close()
        self._conn = parent_end
        self._launched.set()
        if self.state == "stopped":           # killed while it was being started
            self._process.kill()
            self._process.join(10)

    def _launch_and_watch(self, parent_end, child_end) -> None:
        pool = self.pool
        try:
            self._launch(parent_end, child_end)
        except Exception:                      # noqa: BLE001 - e.g. the fork server did not start
            log.exception("the fork server could not start a solver worker; spawning workers from now on")
            pool.start_method = SPAWN
            pool._call_soon(pool._worker_died, self)     # replaced by a spawned one; nothing to kill
            return
        pool._call_soon(self._watch)

    def _watch(self) -> None:
        """On the event loop: read the worker's messages as they come. The loop reads the pipe itself (a reader
        thread's every answer cost a hand-over of the interpreter lock and a wake-up of the loop)."""
        if self.state == "stopped":            # killed while it was being started
            return
        self.pool._loop.add_reader(self._conn.fileno(), self._on_readable)
        # uvloop's add_reader makes the pipe non-blocking (asyncio's leaves it be), but a Connection reads and writes
        # a message whole with blocking calls: a message longer than the pipe's buffer would break off part-way.
        os.set_blocking(self._conn.fileno(), True)

    def _unwatch(self) -> None:
        try:
            self.pool._loop.remove_reader(self._conn.fileno())
        except (OSError, ValueError, RuntimeError):      # closed pipe or loop: nothing is watched any more
            pass

    def _on_readable(self) -> None:
        """Hand every message of the worker waiting in the pipe to the pool; say when the pipe closes."""
        pool = self.pool
        while True:
            try:
                if not self._conn.poll():
                    return
                message = self._conn.recv()
            except (EOFError, OSError):
                self._unwatch()
                pool._worker_died(self)
                return
            except Exception as exc:         # noqa: BLE001 - an answer that does not unpickle here
                message = ("done", False, RuntimeError(f"the job's answer could not be read: {exc}"), None, None)
            if message[0] == "ready":
                pool._checked_in(self, message[1], message[2], message[3])
            else:
                ran = (*message[5:7], time.monotonic()) if len(message) >= 7 else None
                pool._job_done(self, message[1], message[2], message[3], message[4], ran)

    def kill(self) -> None:
        """Stop at once (a job past its deadline): SIGKILL the process; in thread mode, abandon the thread."""
        self.state = "stopped"
        if self._process is not None and self._launched.is_set():   # not yet: its launch kills it when it exists
            self._process.kill()
            threading.Thread(target=self._process.join, args=(10,), daemon=True).start()   # reap it
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)

    def stop(self, wait: bool) -> None:
        """Ask the worker to exit after its job; ``wait``: join it (kill it if it will not go)."""
        if self.state == "starting" and self._process is not None:
            self.kill()                       # still warming up: nothing to finish, and it reads no message until done
            return
        self.state = "stopped"
        if self._executor is not None:
            self._executor.shutdown(wait=wait, cancel_futures=True)
            return
        if self._conn is not None:
            try:
                self._conn.send(("stop",))
            except (OSError, ValueError):
                pass
        if wait and self._process is not None:
            self._process.join(SHUTDOWN_WAIT_S)
            if self._process.is_alive():
                self._process.kill()
                self._process.join(5)

    # -- running ------------------------------------------------------------------------------------------------
    def submit(self, job: _Job, args: tuple[Any, ...]) -> None:
        self.job, self.state = job, "busy"
        pool = self.pool
        if self._executor is not None:
            def run() -> tuple[bool, Any, float]:
                started_s = time.thread_time()    # this thread's CPU time (the process's counts the server too)
                try:
                    return True, job.fn(*args), time.thread_time() - started_s
                except BaseException as exc:      # noqa: BLE001 - back to the caller
                    return False, exc, time.thread_time() - started_s

            def done(future) -> None:
                ok, payload, solve_s = future.result() if not future.cancelled() else (False, None, None)
                pool._call_soon(pool._job_done, self, ok, payload, resident_bytes(), solve_s)

            self._executor.submit(run).add_done_callback(done)
            return

        try:
            message = ForkingPickler.dumps(("run", job.fn, args))
        except Exception as exc:                       # noqa: BLE001 - arguments that do not pickle
            pool._call_soon(pool._job_done, self, False, exc, None, None)
            return

        def send() -> None:
            try:
                self._conn.send_bytes(message)
            except (OSError, ValueError):
                pass                                   # the reader thread reports the dead worker

        if len(message) <= INLINE_SEND_MAX_BYTES:
            send()         # an idle worker's pipe is empty, so this fits its buffer at once: no thread to start
        else:
            threading.Thread(target=send, name=f"solver-{self.number}-send", daemon=True).start()


class SolverPool:
    """Runs :mod:`app.services.jobs` functions off the event loop, on the terms of the module docstring."""

    def __init__(self, worker_processes: int, warm_up: bool = True, *, reserve_workers: int = 1,
                 queue_limit: int = 64, queue_limit_per_caller: int = 16, solver_grace_s: float = 0.0,
                 kill_grace_s: float = 5.0, max_rss_bytes: int | None = None, reserve_max_job_s: float = 0.5,
                 worker_nice: int = 0, start_method: str | None = None):
        self.worker_processes = worker_processes
        self.warm_up = warm_up
        self.mode = "process" if worker_processes > 0 else "thread"
        #: How worker processes start: :data:`FORKSERVER` (warm once, fork each) or :data:`SPAWN` (each warms).
        self.start_method = start_method or default_start_method(warm_up)
        if self.start_method not in (FORKSERVER, SPAWN):
            raise ValueError(f"start_method must be {FORKSERVER!r} or {SPAWN!r}, got {self.start_method!r}")
        if self.start_method == FORKSERVER and not forkserver_usable():
            log.warning("the fork server cannot be used here (not Linux, or this Python's multiprocessing has no "
                        "fork server alive pipe to let go of); spawning the solver workers instead")
            self.start_method = SPAWN
        #: General workers: how many jobs (batch groups included) run at once besides the reserve.
        self.slots = max(worker_processes, 1)
        self.reserve_workers = reserve_workers if self.mode == "process" else 0
        self.queue_limit = queue_limit
        self.queue_limit_per_caller = queue_limit_per_caller
        self.solver_grace_s = solver_grace_s
        self.kill_grace_s = kill_grace_s
        self.max_rss_bytes = max_rss_bytes
        self.reserve_max_job_s = reserve_max_job_s
        self.worker_nice = worker_nice
        self.ready = False
        self.warm_up_error: str | None = None
        self.restarts = 0
        self.killed = 0
        self.recycled = 0
        self.timed_out = 0
        self.refused = 0
        self._workers: list[_Worker] = []
        self._numbers = itertools.count()
        self._sequence = itertools.count()
        self._queues: dict[str, OrderedDict[str, deque[_Job]]] = {kind: OrderedDict() for kind in KINDS}
        self._last_served: dict[str, int] = {}
        self._turns = itertools.count()
        self._mean_job_s: dict[str, float] = {}
        #: Per caller, running mean of "another job of its was here when one came" (0 or 1).
        self._mean_overlap: dict[str, float] = {}
        self._overall_job_s = 1.0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._all_in: asyncio.Event | None = None
        self._closing = False

    @classmethod
    def from_settings(cls, settings) -> "SolverPool":
        return cls(settings.worker_processes, warm_up=settings.warm_up_solver,
                   reserve_workers=settings.solver_reserve_workers, queue_limit=settings.solver_queue_limit,
                   queue_limit_per_caller=settings.solver_queue_limit_per_caller,
                   solver_grace_s=settings.solver_grace_s, kill_grace_s=settings.solver_kill_grace_s,
                   max_rss_bytes=int(settings.worker_max_rss_mb * 2**20),
                   reserve_max_job_s=settings.solver_reserve_max_job_s, worker_nice=settings.worker_nice)

    @property
    def worker_pids(self) -> list[int]:
        return sorted(w.pid for w in self._workers if w.pid is not None and w.state != "stopped")

    # -- life cycle -----------------------------------------------------------------------------------------
    async def start(self) -> None:
        """Create the workers; each warms up in the background and checks in (see :attr:`ready`)."""
        self._loop = asyncio.get_running_loop()
        self._all_in = asyncio.Event()
        for _ in range(self.slots):
            self._add_worker(reserve=False)
        if self._forking:                     # a forked worker costs nothing to warm: the reserve starts with them
            for _ in range(self.reserve_workers):
                self._add_worker(reserve=True)
        self._check_all_in()

    @property
    def _forking(self) -> bool:
        return self.mode == "process" and self.start_method == FORKSERVER

    def _add_worker(self, reserve: bool) -> _Worker:
        worker = _Worker(self, next(self._numbers), reserve)
        self._workers.append(worker)
        worker.start()
        return worker

    def _call_soon(self, callback: Callable[..., Any], *args: Any) -> None:
        """From any thread: ``callback(*args)`` on the event loop (dropped once the loop is closed)."""
        try:
            self._loop.call_soon_threadsafe(callback, *args)
        except RuntimeError:
            pass

    def _checked_in(self, worker: _Worker, pid: int, rss_bytes: int | None, warmed: str | None = None) -> None:
        if worker.state == "stopped":
            return
        worker.pid, worker.rss_bytes, worker.state, worker.warmed = pid, rss_bytes, "idle", warmed
        self._check_all_in()
        self._schedule()

    def _check_all_in(self) -> None:
        """Ready once every general worker is warm (forked: the reserve too, started with them); else the reserve
        starts then, and joins when it is warm."""
        waited = [w for w in self._workers if self._forking or not w.reserve]
        if not self.ready and waited and all(w.state != "starting" and not (w.state == "busy" and w.job is None)
                                             for w in waited):
            self.ready = True
            log.info("solver pool ready: %d %s worker(s); %d reserve %s", self.slots, self.mode,
                     self.reserve_workers, "ready" if self._forking else "starting")
            self._all_in.set()
            # Spawned: started now, as warming beside the others would slow the start (none twice, should the pool
            # have fallen back to spawning after starting its reserve with the fork server).
            for _ in range(self.reserve_workers - sum(w.reserve for w in self._workers)):
                self._add_worker(reserve=True)

    async def wait_ready(self, timeout_s: float | None = None) -> bool:
        if self._all_in is not None:
            await asyncio.wait_for(self._all_in.wait(), timeout_s)
        return self.ready

    async def close(self) -> None:
        """Refuse queued jobs, let running ones finish (up to :data:`SHUTDOWN_WAIT_S`), stop the workers."""
        self._closing = True
        for queues in self._queues.values():
            for queue in queues.values():
                for job in queue:
                    self._fail(job, self._unavailable())
            queues.clear()
        running = [w.job.future for w in self._workers if w.job is not None and not w.job.future.done()]
        if running:
            done, pending = await asyncio.wait(running, timeout=SHUTDOWN_WAIT_S)
            if pending:
                log.warning("solver jobs still running after %.0f s at shutdown; stopping them", SHUTDOWN_WAIT_S)
        workers, self._workers = self._workers, []
        try:
            await asyncio.wait_for(asyncio.gather(*(asyncio.to_thread(w.stop, True) for w in workers)),
                                   SHUTDOWN_WAIT_S + 10)
        except TimeoutError:                   # a thread-mode job that never ends: leave it to the process exit
            log.warning("solver workers did not stop at shutdown; not waiting for them")

    # -- admission ------------------------------------------------------------------------------------------
    @staticmethod
    def _unavailable() -> Problem:
        return Problem(503, "the solver is not running (the service is starting or stopping)",
                       slug="solver-unavailable", headers={"Retry-After": "1"})

    def queued(self, kind: str | None = None) -> int:
        kinds = KINDS if kind is None else (kind,)
        return sum(len(q) for k in kinds for q in self._queues[k].values())

    def _retry_after_s(self) -> int:
        """About how long until the queue has room: the jobs ahead at the mean job time, spread over the workers."""
        ahead_s = (self.queued(INTERACTIVE) + 1) * self._overall_job_s / (self.slots + self.reserve_workers)
        return max(1, min(RETRY_AFTER_MAX_S, math.ceil(ahead_s)))

    def _admit(self, kind: str, caller: str) -> None:
        if kind != INTERACTIVE:
            return                             # batch items wait in the database; the dispatcher feeds the pool
        own = len(self._queues[kind].get(caller, ()))
        if own >= self.queue_limit_per_caller or self.queued(INTERACTIVE) >= self.queue_limit:
            self.refused += 1
            whose = "your" if own >= self.queue_limit_per_caller else "the"
            limit = self.queue_limit_per_caller if whose == "your" else self.queue_limit
            raise Problem(503, f"the solver queue is full ({whose} {limit} waiting requests): retry after the "
                               "Retry-After seconds", slug="queue-full", title="The solver queue is full",
                          headers={"Retry-After": str(self._retry_after_s())})

    # -- running --------------------------------------------------------------------------------------------
    @staticmethod
    def caller_of_context() -> str:
        """Who the work in hand is for: the API key, else the client's address, else anonymous."""
        principal = auth.current_principal()
        if principal.key_id:
            return f"key:{principal.key_id}"
        address = arrival.client_address()
        return f"address:{address}" if address else auth.ANONYMOUS

    async def run(self, fn: Callable[..., Any], *args: Any, timeout_s: float | None, kind: str = INTERACTIVE,
                  caller: str | None = None, arrived_s: float | None = None,
                  on_start: Callable[[], None] | None = None, reserve: bool = True,
                  meanwhile: Callable[[], object] | None = None) -> Any:
        """``fn(*args)`` in a worker. Raises 503 (queue full, worker died, stopping) / 504 (deadline) problems.

        ``timeout_s`` counts from ``arrived_s``, by default the arrival of the request in hand
        (:mod:`app.core.arrival`); without one (batch items), from the moment a worker takes the job.
        ``caller``: whose fair share the job takes (default: the request's key or address).
        ``on_start``: called (on the event loop) when a worker takes the job.
        ``reserve``: whether the reserve may take it, if its caller is light; False for work that is the first step
        of something heavy (a batch's acceptance), however short itself.
        ``meanwhile``: called (on the event loop) once the job is queued, and handed to a worker if one was free: the
        caller's own work that needs no answer, done while the worker solves rather than before or after.
        """
        if self._loop is None or self._closing:
            raise self._unavailable()
        caller = caller or self.caller_of_context()
        if arrived_s is None and kind == INTERACTIVE:
            arrived_s = arrival.arrived_monotonic_s()
        self._admit(kind, caller)
        if kind == INTERACTIVE:
            self._note_overlap(caller)
        deadline_s = arrived_s + timeout_s if arrived_s is not None and timeout_s is not None else None
        job = _Job(fn, args, kind, caller, timeout_s, deadline_s, self._loop.create_future(), next(self._sequence),
                   on_start=on_start, reserve_ok=reserve)
        self._queues[kind].setdefault(caller, deque()).append(job)
        if deadline_s is not None:
            job.timers.append(self._loop.call_at(self._loop_time(deadline_s), self._expire, job))
        self._schedule()
        if arrived_s is not None:
            arrival.note("before-queue", job.queued_s - arrived_s)
            arrival.note("caller-mean-job", self._mean_job_s.get(caller, 0.0))   # what the reserve looks at
        try:
            if meanwhile is not None:
                try:
                    meanwhile()
                except Exception:
                    self._abandon(job)         # the caller has failed: its job is not wanted
                    raise
            return await asyncio.shield(job.future)
        except asyncio.CancelledError:
            self._abandon(job)                 # the caller went away: a queued job never runs
            raise
        finally:
            self._note_times(job)

    def _note_overlap(self, caller: str) -> None:
        """Whether the caller already had a request in flight (in the server, waiting here or running) when this
        one came, in its running mean: a caller keeping several requests in flight is not a small one, however short
        each request is. The server's count matters when the jobs are short: then another request of the caller is
        mostly being read, checked or stored, not here."""
        busy = caller_limit.others_in_flight() > 0 or bool(self._queues[INTERACTIVE].get(caller)) or any(
            w.job is not None and w.job.caller == caller for w in self._workers)
        mean = self._mean_overlap.get(caller, NEW_CALLER_OVERLAP)
        self._mean_overlap[caller] = mean + JOB_TIME_WEIGHT * (float(busy) - mean)

    @staticmethod
    def _note_times(job: _Job) -> None:
        """The job's queue wait, hand-over (pickling, pipes, the loop's delay) and solve in Server-Timing."""
        if job.started_s is None:
            arrival.note("queue", time.monotonic() - job.queued_s)
            return
        arrival.note("queue", job.started_s - job.queued_s)
        arrival.note("worker", time.monotonic() - job.started_s)     # hand-over to the worker and back included
        if job.solve_s is not None:
            arrival.note("solve-cpu", job.solve_s)
        if job.ran_s is not None:            # a worker process's instants: taken, done, and its answer read here
            taken_s, done_s, read_s = job.ran_s
            arrival.note("solve-wall", done_s - taken_s)
            arrival.note("answer-wait", read_s - done_s)
        arrival.note("reserve" if job.worker is not None and job.worker.reserve else "general", 0.0)

    def _loop_time(self, monotonic_s: float) -> float:
        return self._loop.time() + (monotonic_s - time.monotonic())

    def _abandon(self, job: _Job) -> None:
        job.abandoned = True
        if job.worker is None:
            self._unqueue(job)
            for timer in job.timers:
                timer.cancel()

    def _unqueue(self, job: _Job) -> None:
        queue = self._queues[job.kind].get(job.caller)
        if queue is not None and job in queue:
            queue.remove(job)
            if not queue:
                del self._queues[job.kind][job.caller]

    def _expire(self, job: _Job) -> None:
        """The job's deadline: answer 504; a worker still on it after the kill grace is killed."""
        if job.future.done():
            return
        self.timed_out += 1
        waited = "in the queue" if job.worker is None else "in the solver"
        self._fail(job, Problem(504, f"the solver did not answer within {job.timeout_s:g} s of the request's arrival "
                                     f"(it was still {waited}); try a smaller search (fewer cords, a fixed cord "
                                     "length) or retry later", slug="solver-timeout"))
        self._abandon(job)
        if job.worker is not None:
            job.timers.append(self._loop.call_later(self.kill_grace_s, self._kill_if_still_on, job))

    def _kill_if_still_on(self, job: _Job) -> None:
        worker = job.worker
        if worker is None or worker.job is not job or worker.state != "busy":
            return
        log.error("a solver worker was still on a job %.1f s past its deadline; killing and replacing it",
                  self.kill_grace_s)
        self.killed += 1
        self._replace(worker, kill=True)

    def _fail(self, job: _Job, problem: BaseException) -> None:
        if not job.future.done():
            job.future.set_exception(problem)

    def _replace(self, worker: _Worker, kill: bool) -> None:
        if worker in self._workers:
            self._workers.remove(worker)
        worker.state = "stopped"
        if kill:
            worker.kill()
        else:
            threading.Thread(target=worker.stop, args=(True,), daemon=True).start()
        worker.job = None
        if not self._closing:
            self._add_worker(worker.reserve)

    def _worker_died(self, worker: _Worker) -> None:
        if worker.state == "stopped" or worker not in self._workers:
            return
        job = worker.job
        log.error("a solver worker died; replacing it")
        self.restarts += 1
        self._replace(worker, kill=True)
        if job is not None:
            self._fail(job, Problem(503, "the solver worker running this request died; it has been replaced: retry",
                                    slug="solver-crashed", headers={"Retry-After": "1"}))
        self._schedule()

    def _job_done(self, worker: _Worker, ok: bool, payload: Any, rss_bytes: int | None,
                  solve_s: float | None = None, ran_s: tuple[float, float, float] | None = None) -> None:
        job = worker.job
        if job is None or worker.state != "busy":
            return
        job.solve_s, job.ran_s = solve_s, ran_s
        for timer in job.timers:
            timer.cancel()
        worker.job, worker.state = None, "idle"
        worker.jobs_done += 1
        if rss_bytes is not None:
            worker.rss_bytes = rss_bytes
        ran_s = time.monotonic() - (job.started_s or time.monotonic())
        self._overall_job_s += JOB_TIME_WEIGHT * (ran_s - self._overall_job_s)
        if job.kind == INTERACTIVE:
            # The job's CPU time in the worker, not its time here: under load the hand-over (pickling, pipes, a
            # busy event loop) and a busy CPU slow a small job too, and counting that would push a light caller
            # off the reserve just when it needs it.
            cost_s = ran_s if solve_s is None else solve_s
            mean = self._mean_job_s.get(job.caller, cost_s)
            self._mean_job_s[job.caller] = mean + JOB_TIME_WEIGHT * (cost_s - mean)
        if not job.future.done():
            if ok:
                job.future.set_result(payload)
            else:
                job.future.set_exception(payload if isinstance(payload, BaseException)
                                         else RuntimeError("the solver job was lost"))
        if (self.mode == "process" and self.max_rss_bytes is not None and rss_bytes is not None
                and rss_bytes > self.max_rss_bytes):
            log.warning("a solver worker holds %.0f MB, more than the %.0f MB limit: recycling it",
                        rss_bytes / 2**20, self.max_rss_bytes / 2**20)
            self.recycled += 1
            self._replace(worker, kill=False)
        self._schedule()

    # -- scheduling -------------------------------------------------------------------------------------------
    def _light(self, caller: str) -> bool:
        """May use the reserve: nothing of the caller's is running, no more than one job of its waits, its recent
        jobs did not overlap one another (a caller keeping several requests in flight is not a small one, however
        short each), and they took little CPU time (a caller with none finished yet: not light)."""
        if any(w.job is not None and w.job.caller == caller for w in self._workers):
            return False
        if len(self._queues[INTERACTIVE].get(caller, ())) > RESERVE_MAX_WAITING:
            return False
        if self._mean_overlap.get(caller, 0.0) > RESERVE_MAX_OVERLAP:
            return False
        # A caller with no finished job yet is not light: its first job may be a long one (a first-of-its-kind build
        # takes a second of CPU), and a reserve held by it is no reserve.
        return self._mean_job_s.get(caller, math.inf) <= self.reserve_max_job_s

    def _next_for(self, worker: _Worker) -> _Job | None:
        """The job a free worker takes: interactive before batch; the caller served longest ago first (the reserve:
        the lightest caller)."""
        for kind in ((INTERACTIVE,) if worker.reserve else KINDS):
            callers = [c for c, q in self._queues[kind].items()
                       if q and (not worker.reserve or (q[0].reserve_ok and self._light(c)))]
            if not callers:
                continue
            if worker.reserve:                 # the reserve serves the lightest caller waiting
                caller = min(callers, key=lambda c: (self._mean_job_s.get(c, 0.0), self._queues[kind][c][0].sequence))
            else:
                caller = min(callers, key=lambda c: (self._last_served.get(c, -1), self._queues[kind][c][0].sequence))
            queue = self._queues[kind][caller]
            job = queue.popleft()
            if not queue:
                del self._queues[kind][caller]
            self._last_served[caller] = next(self._turns)
            return job
        return None

    def _schedule(self) -> None:
        if self._closing:
            return
        idle = sorted((w for w in self._workers if w.state == "idle"), key=lambda w: w.reserve)
        for worker in idle:
            job = self._next_for(worker)
            now = time.monotonic()
            while job is not None and job.deadline_s is not None and job.deadline_s <= now:
                self._expire(job)                # its time went by in the queue: answered 504, never run
                job = self._next_for(worker)
            if job is None:
                continue
            job.started_s, job.worker = now, worker
            if job.deadline_s is None and job.timeout_s is not None:
                job.deadline_s = now + job.timeout_s
                job.timers.append(self._loop.call_later(job.timeout_s, self._expire, job))
            args = job.args
            if job.deadline_s is not None:
                # Half the grace: the work limit's search may take longer than the limit in wall time; see
                # Settings.solver_wall_stop_s.
                args = with_deadline(args, job.deadline_s - self.solver_grace_s / 2)
            worker.submit(job, args)
            if job.on_start is not None:
                try:
                    job.on_start()
                except Exception:                 # the caller's bookkeeping must not stop the scheduling
                    log.exception("a job's start callback failed")

    def describe(self) -> dict[str, Any]:
        """The pool for /health: mode, workers (with their resident memory, no process ids), queue and counters."""
        workers = [{"reserve": w.reserve, "state": w.state, "jobs": w.jobs_done, "warmed": w.warmed,
                    "rss_mb": None if w.rss_bytes is None else round(w.rss_bytes / 2**20, 1)}
                   for w in self._workers]
        return {"mode": self.mode, "workers": self.worker_processes, "reserve_workers": self.reserve_workers,
                **({"start_method": self.start_method} if self.mode == "process" else {}),
                "ready": self.ready, "restarts": self.restarts, "killed": self.killed, "recycled": self.recycled,
                "timed_out": self.timed_out, "refused": self.refused,
                "queued": {kind: self.queued(kind) for kind in KINDS}, "worker_memory": workers,
                "max_rss_mb": None if self.max_rss_bytes is None else round(self.max_rss_bytes / 2**20, 1),
                "worker_pids": self.worker_pids,     # /health shows these to admins only
                **({"error": self.warm_up_error} if self.warm_up_error else {})}
