"""The solver pool's scheduling: a bounded queue, interactive work first, fair shares, deadlines from arrival,
stuck workers killed, workers recycled past a memory limit, the caller's own work done while its job runs."""

from __future__ import annotations

import asyncio
import dataclasses
import os
import threading
import time
from pathlib import Path

import pytest

from app.core import arrival
from app.core.errors import Problem
from app.services import jobs
from app.services.solver_pool import BATCH, INTERACTIVE, SolverPool


def run(coroutine):
    return asyncio.run(coroutine)


class Gate:
    """Holds the one solver thread busy until opened; records the order in which the jobs behind it ran."""

    def __init__(self):
        self.opened = threading.Event()
        self.entered = threading.Event()
        self.order: list[str] = []

    def hold(self) -> None:
        self.entered.set()
        assert self.opened.wait(30), "the test never opened the gate"

    def record(self, name: str) -> str:
        self.order.append(name)
        return name


async def thread_pool(**options) -> SolverPool:
    pool = SolverPool(0, warm_up=False, **options)
    await pool.start()
    assert await pool.wait_ready(10)
    return pool


async def hold_the_worker(pool: SolverPool, gate: Gate) -> asyncio.Task:
    held = asyncio.create_task(pool.run(gate.hold, timeout_s=None, caller="holder"))
    await asyncio.to_thread(gate.entered.wait, 10)
    return held


def test_a_full_queue_is_a_503_with_retry_after():
    async def scenario():
        pool = await thread_pool(queue_limit=2, queue_limit_per_caller=5)
        gate = Gate()
        try:
            held = await hold_the_worker(pool, gate)
            waiting = [asyncio.create_task(pool.run(gate.record, name, timeout_s=None, caller=name))
                       for name in ("a", "b")]
            await asyncio.sleep(0)
            assert pool.queued() == 2
            with pytest.raises(Problem) as refused:
                await pool.run(gate.record, "c", timeout_s=None, caller="c")
            assert refused.value.status == 503 and refused.value.slug == "queue-full"
            assert int(refused.value.headers["Retry-After"]) >= 1
            gate.opened.set()
            assert await asyncio.gather(held, *waiting) == [None, "a", "b"]
            assert "c" not in gate.order and pool.describe()["refused"] == 1
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


def test_one_caller_cannot_fill_the_queue_alone():
    async def scenario():
        pool = await thread_pool(queue_limit=10, queue_limit_per_caller=1)
        gate = Gate()
        try:
            held = await hold_the_worker(pool, gate)
            first = asyncio.create_task(pool.run(gate.record, "a1", timeout_s=None, caller="a"))
            await asyncio.sleep(0)
            with pytest.raises(Problem) as refused:
                await pool.run(gate.record, "a2", timeout_s=None, caller="a")
            assert refused.value.status == 503
            other = asyncio.create_task(pool.run(gate.record, "b1", timeout_s=None, caller="b"))
            gate.opened.set()
            await asyncio.gather(held, first, other)
            assert gate.order == ["a1", "b1"]
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


def test_the_callers_meanwhile_runs_while_its_job_runs_and_one_that_fails_drops_its_job():
    async def scenario():
        pool = await thread_pool()
        gate = Gate()
        try:
            seen = []
            running = asyncio.create_task(pool.run(gate.hold, timeout_s=None, caller="a",
                                                   meanwhile=lambda: seen.append(gate.entered.wait(10))))
            await asyncio.to_thread(gate.entered.wait, 10)
            assert seen == [True] and not running.done()        # the job was in the worker, still running

            def failing() -> None:
                raise ValueError("the caller's own work failed")

            with pytest.raises(ValueError):
                await pool.run(gate.record, "dropped", timeout_s=None, caller="b", meanwhile=failing)
            assert pool.queued() == 0
            gate.opened.set()
            await running
            assert await pool.run(gate.record, "next", timeout_s=None, caller="b") == "next"
            assert gate.order == ["next"]
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


def test_interactive_requests_run_before_batch_items():
    async def scenario():
        pool = await thread_pool()
        gate = Gate()
        try:
            held = await hold_the_worker(pool, gate)
            queued = [asyncio.create_task(pool.run(gate.record, f"batch-{i}", timeout_s=None, kind=BATCH,
                                                   caller="sweeper")) for i in range(3)]
            await asyncio.sleep(0)
            queued.append(asyncio.create_task(pool.run(gate.record, "design", timeout_s=None, caller="user")))
            await asyncio.sleep(0)
            gate.opened.set()
            await asyncio.gather(held, *queued)
            assert gate.order == ["design", "batch-0", "batch-1", "batch-2"]
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


def test_two_callers_take_turns():
    async def scenario():
        pool = await thread_pool()
        gate = Gate()
        try:
            held = await hold_the_worker(pool, gate)
            queued = [asyncio.create_task(pool.run(gate.record, f"a{i}", timeout_s=None, caller="a"))
                      for i in range(4)]
            await asyncio.sleep(0)
            queued += [asyncio.create_task(pool.run(gate.record, f"b{i}", timeout_s=None, caller="b"))
                       for i in range(2)]
            await asyncio.sleep(0)
            gate.opened.set()
            await asyncio.gather(held, *queued)
            # a came first and queued four; b's two still alternate with a's instead of waiting behind them
            assert gate.order == ["a0", "b0", "a1", "b1", "a2", "a3"]
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


def test_the_deadline_counts_from_arrival_and_includes_the_queue():
    async def scenario():
        pool = await thread_pool()
        gate = Gate()
        try:
            held = await hold_the_worker(pool, gate)
            arrival.stamp(time.monotonic(), "192.0.2.7")           # the request arrives now ...
            with pytest.raises(Problem) as late:                   # ... and waits behind the held worker
                await pool.run(gate.record, "late", timeout_s=0.3)
            assert late.value.status == 504 and "in the queue" in late.value.detail
            gate.opened.set()
            await held
            assert await pool.run(gate.record, "next", timeout_s=5) == "next"
            assert gate.order == ["next"], "a job answered 504 in the queue must never run"

            arrival.stamp(time.monotonic() - 10.0, "192.0.2.7")    # arrived 10 s ago: its 5 s are gone
            with pytest.raises(Problem) as expired:
                await pool.run(gate.record, "expired", timeout_s=5)
            assert expired.value.status == 504 and "expired" not in gate.order
        finally:
            gate.opened.set()
            await pool.close()

    run(scenario())


@dataclasses.dataclass(frozen=True)
class Deadlined:
    """Stands for a solver problem: a dataclass with an absolute deadline the pool fills in."""

    name: str
    deadline_monotonic_s: float | None = None


def deadline_of(problem: Deadlined) -> float | None:
    return problem.deadline_monotonic_s


def test_the_solver_is_handed_the_deadline_less_half_the_grace():
    async def scenario():
        pool = await thread_pool(solver_grace_s=2.0)
        try:
            arrived = time.monotonic() - 1.0
            handed = await pool.run(deadline_of, Deadlined("p"), timeout_s=10.0, arrived_s=arrived)
            assert handed == pytest.approx(arrived + 10.0 - 2.0 / 2)
            earlier = await pool.run(deadline_of, Deadlined("p", arrived + 3.0), timeout_s=10.0, arrived_s=arrived)
            assert earlier == arrived + 3.0                       # a problem's own, earlier deadline stays
        finally:
            await pool.close()

    run(scenario())


async def wait_for(condition, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "the pool did not get there in time"
        await asyncio.sleep(0.05)


def test_a_worker_stuck_past_the_grace_is_killed_and_replaced():
    async def scenario():
        pool = SolverPool(1, warm_up=False, reserve_workers=0, kill_grace_s=0.5)
        await pool.start()
        try:
            assert await pool.wait_ready(120)
            stuck_pid = await pool.run(jobs.process_id, timeout_s=60)
            with pytest.raises(Problem) as late:
                await pool.run(time.sleep, 600, timeout_s=0.5)    # deliberately sleeps far past its deadline
            assert late.value.status == 504
            await wait_for(lambda: pool.killed == 1)
            await wait_for(lambda: not Path(f"/proc/{stuck_pid}").exists() or _zombie(stuck_pid))
            fresh_pid = await pool.run(jobs.process_id, timeout_s=120)
            assert fresh_pid != stuck_pid and pool.describe()["killed"] == 1
        finally:
            await pool.close()

    run(scenario())


def _zombie(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[1].split()[0] == "Z"
    except OSError:
        return True


def test_a_worker_past_the_memory_limit_is_recycled_between_jobs():
    async def scenario():
        pool = SolverPool(1, warm_up=False, reserve_workers=0, max_rss_bytes=1)   # any worker is over 1 byte
        await pool.start()
        try:
            assert await pool.wait_ready(120)
            first = await pool.run(jobs.process_id, timeout_s=120)     # answered, then its worker is retired
            assert pool.recycled == 1
            second = await pool.run(jobs.process_id, timeout_s=120)
            assert second != first and first != os.getpid()
            memory = pool.describe()["worker_memory"]
            assert memory and all(set(worker) == {"reserve", "state", "jobs", "warmed", "rss_mb"} for worker in memory)
        finally:
            await pool.close()

    run(scenario())


def test_the_reserve_takes_only_light_callers_interactive_work():
    from collections import deque

    from app.services.solver_pool import INTERACTIVE, _Job, _Worker

    loop = asyncio.new_event_loop()
    try:
        pool = SolverPool(1, warm_up=False, reserve_workers=1, reserve_max_job_s=1.0)   # not started: no processes
        general, reserve = _Worker(pool, 0, reserve=False), _Worker(pool, 1, reserve=True)
        pool._workers = [general, reserve]

        def job(kind: str, caller: str, sequence: int) -> _Job:
            return _Job(len, ((),), kind, caller, None, None, loop.create_future(), sequence)

        general.job, general.state = job(INTERACTIVE, "busy-caller", 0), "busy"
        pool._mean_job_s["slow-caller"] = 5.0                         # its recent jobs took 5 s
        for sequence, (kind, caller) in enumerate([(BATCH, "sweeper"), (INTERACTIVE, "busy-caller"),
                                                   (INTERACTIVE, "slow-caller"), (INTERACTIVE, "small-caller")], 1):
            pool._queues[kind].setdefault(caller, deque()).append(job(kind, caller, sequence))
        pool._mean_job_s.update({"small-caller": 0.05, "smaller-caller": 0.01})
        pool._queues[INTERACTIVE].setdefault("smaller-caller", deque()).append(job(INTERACTIVE, "smaller-caller", 5))
        assert [pool._next_for(reserve).caller for _ in range(2)] == ["smaller-caller", "small-caller"]
        assert pool._next_for(reserve) is None       # a caller with a job running, a slow one, a batch: not here
        assert [pool._next_for(general).caller for _ in range(3)] == ["busy-caller", "slow-caller", "sweeper"]
    finally:
        loop.close()


def test_a_job_kept_off_the_reserve_waits_for_a_general_worker_though_its_caller_is_light():
    from collections import deque

    from app.services.solver_pool import INTERACTIVE, _Job

    loop = asyncio.new_event_loop()
    try:
        pool, general, reserve, _ = pool_with_reserve(loop)
        pool._mean_job_s["batch-poster"] = 0.05                   # short jobs, one at a time: light
        acceptance = _Job(len, ((),), INTERACTIVE, "batch-poster", None, None, loop.create_future(), 0,
                          reserve_ok=False)
        pool._queues[INTERACTIVE].setdefault("batch-poster", deque()).append(acceptance)
        assert pool._light("batch-poster")
        assert pool._next_for(reserve) is None
        assert pool._next_for(general) is acceptance
    finally:
        loop.close()


def pool_with_reserve(loop):
    """A pool that is not started (no processes) with one general worker and the reserve, and ``enqueue(caller)``:
    what ``run()`` does when an interactive job arrives."""
    from collections import deque

    from app.services.solver_pool import INTERACTIVE, _Job, _Worker

    pool = SolverPool(1, warm_up=False, reserve_workers=1, reserve_max_job_s=1.0)
    general, reserve = _Worker(pool, 0, reserve=False), _Worker(pool, 1, reserve=True)
    pool._workers = [general, reserve]
    sequence = iter(range(100))

    def enqueue(caller: str) -> None:
        pool._note_overlap(caller)
        job = _Job(len, ((),), INTERACTIVE, caller, None, None, loop.create_future(), next(sequence))
        pool._queues[INTERACTIVE].setdefault(caller, deque()).append(job)

    return pool, general, reserve, enqueue


def test_a_caller_with_several_requests_in_flight_is_not_light_however_short_each():
    """Short requests kept several at a time in flight (a flood of cheap designs) do not take the reserve from a
    caller who sends one at a time: the reserve looks at whether a caller's requests overlap, and how many wait."""
    loop = asyncio.new_event_loop()
    try:
        pool, general, reserve, enqueue = pool_with_reserve(loop)
        pool._mean_job_s.update({"flooder": 0.01, "one-at-a-time": 0.05})   # the flooder's requests are shorter
        for _ in range(3):
            enqueue("flooder")                     # three in flight at once
        assert not pool._light("flooder")          # three waiting
        pool._queues[INTERACTIVE].clear()
        for _ in range(4):                         # then two in flight: each comes while the one before runs
            enqueue("flooder")
            general.job = pool._next_for(general)
        enqueue("flooder")
        general.job = None                         # the one before has just finished: nothing of it runs
        assert len(pool._queues[INTERACTIVE]["flooder"]) == 1 and pool._mean_overlap["flooder"] > 0.5
        assert not pool._light("flooder")          # one waiting, nothing running, short: still not light
        enqueue("stranger")
        assert not pool._light("stranger")         # nothing finished yet: its first job may be a long one
        enqueue("one-at-a-time")
        assert pool._light("one-at-a-time")
        assert pool._next_for(reserve).caller == "one-at-a-time"
        assert pool._next_for(reserve) is None
    finally:
        loop.close()


def test_a_caller_whose_short_requests_overlap_in_the_server_but_never_here_is_not_light():
    """A flood of cheap requests, four at a time: each one's job is done before the next reaches the pool (the others
    are being read, checked or stored), so the pool alone never sees two at once; the server's count of the
    caller's requests in flight does."""
    import contextvars

    from app.core import caller_limit

    loop = asyncio.new_event_loop()
    try:
        pool, general, reserve, enqueue = pool_with_reserve(loop)
        pool._mean_job_s.update({"flooder": 0.005, "one-at-a-time": 0.012})

        def arrives(caller: str, in_flight: int) -> None:
            caller_limit._callers_count.set(lambda: in_flight)   # what the middleware counts for the request
            enqueue(caller)
            general.job = pool._next_for(general)      # it runs ...
            general.job = None                         # ... and is done before the next one comes

        for _ in range(4):
            contextvars.copy_context().run(arrives, "flooder", 4)      # three more of its requests in the server
            contextvars.copy_context().run(arrives, "one-at-a-time", 1)
        assert not pool._light("flooder") and pool._light("one-at-a-time")
    finally:
        loop.close()


def test_a_new_caller_opening_with_requests_at_once_does_not_take_the_reserve_when_its_first_is_done():
    """An attack's first seconds: a new caller sends several requests at once and its first one is short. Once it
    is done the caller has a short mean job and nothing running, but its requests overlapped from the start."""
    loop = asyncio.new_event_loop()
    try:
        pool, general, reserve, enqueue = pool_with_reserve(loop)
        enqueue("opener")
        enqueue("opener")                          # the second comes while the first waits
        general.job = pool._next_for(general)      # the first runs ...
        general.job = None                         # ... and is done, short
        pool._mean_job_s["opener"] = 0.015
        assert len(pool._queues[INTERACTIVE]["opener"]) == 1
        assert not pool._light("opener") and pool._next_for(reserve) is None
        pool._mean_job_s["newcomer"] = 0.015
        enqueue("newcomer")                        # one request alone: light
        assert pool._light("newcomer") and pool._next_for(reserve).caller == "newcomer"
    finally:
        loop.close()


def test_a_light_caller_is_judged_by_its_jobs_cpu_time_not_by_its_wait():
    """A job's cost, for the reserve, is the CPU time it took in the worker: time spent waiting for a busy host
    (the hand-over, a loaded CPU) must not push a small caller off the reserve."""
    async def scenario():
        pool = await thread_pool(reserve_max_job_s=0.05)
        try:
            await pool.run(time.sleep, 0.3, timeout_s=None, caller="sleeper")    # 0.3 s of wall time, no CPU
            assert pool._mean_job_s["sleeper"] < 0.05
            assert pool._light("sleeper")
        finally:
            await pool.close()

    run(scenario())
