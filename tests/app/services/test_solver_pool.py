"""The solver process pool: real worker processes, a crashing worker, the time limit."""

from __future__ import annotations

import asyncio
import multiprocessing.connection
import os
import time

import pytest
import uvloop
from numpy.testing import assert_allclose

from app.core import arrival
from app.core.errors import Problem
from app.services import jobs
from app.services.solver_pool import FORKSERVER, INHERITED, SELF, SPAWN, SolverPool, default_start_method
from catalog.curves import ForceCurve
from solver import per_thread
from solver.domain import CordSet, Launch, LaunchError


def run(coroutine):
    return asyncio.run(coroutine)


def test_process_pool_solves_in_other_processes_and_survives_a_crash():
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=False)
        await pool.start()
        try:
            assert await pool.wait_ready(60) and pool.describe()["mode"] == "process"
            worker_pid = await pool.run(jobs.process_id, timeout_s=60)
            assert worker_pid != os.getpid()

            solved = await pool.run(jobs.run_simulation, jobs.paper_launch(), (0.2, 0.8), timeout_s=60)
            assert_allclose(solved["performance"]["exit_speed_m_s"], 21.848, rtol=1e-4)

            paper = jobs.paper_launch()
            overstretched = Launch(paper.vehicle, paper.rail, CordSet(paper.cords.curve, 4, 7.0))   # 107 % at start
            with pytest.raises(LaunchError) as rejected:       # a LaunchError crosses the process boundary
                await pool.run(jobs.run_simulation, overstretched, (0.2, 0.8), timeout_s=60)
            assert rejected.value.reason == "elongation_out_of_range"
            assert rejected.value.details["start_elongation"] > 1.0

            with pytest.raises(Problem) as crashed:
                await pool.run(os._exit, 3, timeout_s=60)               # the worker dies
            assert crashed.value.status == 503 and pool.restarts == 1

            assert await pool.run(jobs.process_id, timeout_s=60) != worker_pid   # a fresh worker answers
        finally:
            await pool.close()

    run(scenario())


def test_a_worker_process_job_says_how_long_it_ran_there_and_how_long_its_answer_waited():
    """In process mode Server-Timing splits the hand-over: ``solve-wall`` is the job's wall time in the worker (a
    sleep's length, whatever its CPU time), ``answer-wait`` the time from its answer to the server's read of it;
    together they fit inside ``worker``."""
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=False, reserve_workers=0)
        await pool.start()
        try:
            assert await pool.wait_ready(60)
            arrival.stamp(time.monotonic(), "192.0.2.8")
            await pool.run(time.sleep, 0.2, timeout_s=20)
            phases = dict(arrival._timings.get())
        finally:
            await pool.close()
        return phases

    phases = run(scenario())
    assert 0.2 <= phases["solve-wall"] < 0.2 + 0.15
    assert phases["solve-cpu"] < 0.05                               # it slept: little CPU time
    assert 0 <= phases["answer-wait"] <= phases["worker"] - phases["solve-wall"]


def test_a_job_past_its_deadline_is_a_504():
    async def scenario():
        pool = SolverPool(worker_processes=0, warm_up=False)
        await pool.start()
        try:
            started = time.monotonic()
            with pytest.raises(Problem) as late:
                await pool.run(time.sleep, 1.0, timeout_s=0.2)
            assert late.value.status == 504 and time.monotonic() - started < 0.9
        finally:
            await pool.close()

    run(scenario())


def test_a_worker_still_warming_up_at_shutdown_is_stopped_not_waited_for():
    """A worker reads no message until its warm-up is done, so asking it to stop would wait out the warm-up."""
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=True, reserve_workers=0, start_method=SPAWN)
        await pool.start()
        (worker,) = pool._workers
        assert worker.state == "starting"
        await pool.close()
        return worker

    worker = run(scenario())
    assert worker._launched.wait(60)
    # Not join(): the pool's own reaper thread waits for the process too, and whichever reaps it second finds no
    # child and reads no exit code. The sentinel says it ended; the exit code then comes from either.
    assert multiprocessing.connection.wait([worker._process.sentinel], 10), "still running 10 s after the close"
    deadline_s = time.monotonic() + 10
    while worker._process.exitcode is None and time.monotonic() < deadline_s:
        time.sleep(0.01)
    assert worker._process.exitcode == -9, "killed while warming up (SIGKILL), not left to finish and exit"


# -- warm workers -----------------------------------------------------------------------------------------
def simulation_builds(launch: Launch | None = None) -> dict:
    """Run in a worker: what its thread cache held before a simulation, and how many functions the simulation
    built (0: it found every one warm)."""
    before = per_thread.cache_info()["builds"]
    jobs.run_simulation(launch or jobs.paper_launch(), (0.2, 0.8))
    return {"pid": os.getpid(), "parent": os.getppid(), "before": before,
            "built": per_thread.cache_info()["builds"] - before}


def five_point_launch() -> Launch:
    """A launch whose curve (four segments) the warm-up never simulates: the simulation builds new functions."""
    paper = jobs.paper_launch()
    curve = ForceCurve.from_points([0.1, 0.4, 0.7, 1.0, 1.3], [428.0, 722.0, 1015.0, 1309.0, 1603.0])
    return Launch(paper.vehicle, paper.rail, CordSet(curve, 4, 8.0))


def warmed(pool: SolverPool) -> list:
    return [w["warmed"] for w in pool.describe()["worker_memory"]]


@pytest.mark.skipif(default_start_method() != FORKSERVER, reason="workers are forked from a warm parent on Linux")
def test_forked_workers_and_their_replacements_start_warm_from_the_fork_server():
    """Every worker, one replaced after a crash, a kill past its deadline or recycling too, is forked from the fork
    server's warm state: its first simulation builds nothing, and a recycled worker's successor holds what the fork
    server built, not what the used worker built since."""
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=True, reserve_workers=0, kill_grace_s=0.2)
        await pool.start()
        try:
            assert await pool.wait_ready(300) and warmed(pool) == [INHERITED]
            first = await pool.run(simulation_builds, timeout_s=60)
            assert first["before"] > 0 and first["built"] == 0         # the warm cache reached the main thread
            fork_server = first["parent"]
            assert fork_server != os.getpid()                           # forked by the fork server, not by us
            seen = {first["pid"]}

            async def fresh_worker_is_warm():
                answer = await pool.run(simulation_builds, timeout_s=60)
                assert answer["pid"] not in seen and answer["parent"] == fork_server
                assert (answer["before"], answer["built"]) == (first["before"], 0)
                assert warmed(pool) == [INHERITED]
                seen.add(answer["pid"])
                return answer

            with pytest.raises(Problem) as crashed:
                await pool.run(os._exit, 3, timeout_s=60)
            assert crashed.value.status == 503 and pool.restarts == 1
            await fresh_worker_is_warm()

            with pytest.raises(Problem) as late:
                await pool.run(time.sleep, 60.0, timeout_s=0.3)
            assert late.value.status == 504
            while pool.killed == 0:                                    # killed after the grace, then replaced
                await asyncio.sleep(0.05)
            await fresh_worker_is_warm()

            used = await pool.run(simulation_builds, five_point_launch(), timeout_s=60)
            assert used["built"] > 0                                   # this worker now holds more than it inherited
            pool.max_rss_bytes = 1                                     # its next job's answer retires it
            await pool.run(jobs.process_id, timeout_s=60)
            pool.max_rss_bytes = None
            assert pool.recycled == 1
            await fresh_worker_is_warm()                               # from the fork server, not from the used one
        finally:
            await pool.close()

    run(scenario())


def test_a_spawned_worker_warms_itself():
    """The fallback where fork is not used: each worker builds its own functions, and says so."""
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=True, reserve_workers=0, start_method=SPAWN)
        await pool.start()
        try:
            assert await pool.wait_ready(300) and warmed(pool) == [SELF]
            answer = await pool.run(simulation_builds, timeout_s=60)
            assert answer["parent"] == os.getpid() and answer["before"] > 0 and answer["built"] == 0
        finally:
            await pool.close()

    run(scenario())


def test_the_start_method_is_checked():
    with pytest.raises(ValueError, match="start_method"):
        SolverPool(1, start_method="fork")


def test_without_the_fork_servers_alive_pipe_the_workers_are_spawned(monkeypatch):
    """The forked worker closes the fork server's "alive" pipe through a private attribute of multiprocessing; a
    Python without it gets spawned workers (each warms itself), asked for or not, rather than forked ones that would
    keep the fork server alive after a killed server."""
    from multiprocessing import forkserver

    class ForkServerWithoutAlivePipe:
        pass

    monkeypatch.setattr(forkserver, "_forkserver", ForkServerWithoutAlivePipe())
    assert default_start_method(warm_up=True) == SPAWN
    assert SolverPool(1, warm_up=True).start_method == SPAWN

    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=False, reserve_workers=0, start_method=FORKSERVER)
        await pool.start()
        try:
            assert await pool.wait_ready(120) and pool.describe()["start_method"] == SPAWN
            assert await pool.run(os.getppid, timeout_s=60) == os.getpid()     # spawned by us, no fork server
        finally:
            await pool.close()

    run(scenario())


@pytest.mark.parametrize("loop_factory", [asyncio.new_event_loop, uvloop.new_event_loop], ids=["asyncio", "uvloop"])
def test_messages_longer_than_a_pipe_buffer_cross_both_ways_on_either_event_loop(loop_factory):
    """The server runs on uvloop, whose add_reader makes the worker's pipe non-blocking; a message longer than the
    pipe's buffer then broke off part-way (a batch group's answers looked like a dead worker, and long arguments
    were never sent)."""
    async def scenario():
        pool = SolverPool(worker_processes=1, warm_up=False, reserve_workers=0)
        await pool.start()
        try:
            assert await pool.wait_ready(60)
            assert await pool.run(len, bytes(3_000_000), timeout_s=20) == 3_000_000     # arguments: 3 MB out
            assert await pool.run(bytes, 3_000_000, timeout_s=20) == bytes(3_000_000)   # an answer: 3 MB back
            assert pool.restarts == 0
        finally:
            await pool.close()

    with asyncio.Runner(loop_factory=loop_factory) as runner:
        runner.run(scenario())
