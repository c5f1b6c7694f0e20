"""The solver process pool: real worker processes, a crashing worker, the time limit."""

from __future__ import annotations

import asyncio
import os
import time

import pytest
from numpy.testing import assert_allclose

from app.core.errors import Problem
from app.services import jobs
from app.services.solver_pool import SolverPool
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
        pool = SolverPool(worker_processes=1, warm_up=True, reserve_workers=0)
        await pool.start()
        (worker,) = pool._workers
        assert worker.state == "starting"
        await pool.close()
        return worker

    worker = run(scenario())
    worker._process.join(10)
    assert worker._process.exitcode == -9, "killed while warming up (SIGKILL), not left to finish and exit"
