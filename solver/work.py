"""The work a thread has done, counted in deterministic units: what a search's budget charges.

A search's ``time_limit_s`` is not counted on a clock: elapsed time and even
CPU time move with the load (cache contention, hyper-threads). It is counted
in the work the search does, each piece charged where it is done by what it
is, never by how long it took:

* an IPOPT solve: a fixed cost per solve plus its iteration count times the
  size of the NLP (RK4 steps of its grid × scenarios);
* an evaluation of the NLP's rail-end conditions or KKT parts (the edge
  Newton steps, a vertex certificate): per RK4 step of the NLP's grid;
* a simulation: a fixed cost for its set-up and figures, and each of its
  integrations;
* a numeric integration of one launch (a simulation's shooting step, the
  exit-speed bound's comparison launch): a fixed cost plus its RK4 steps;
* the analytic bounds of one candidate (cord, count) and scenario.

Each unit's cost is the CPU time it took on the reference machine, in whole
microseconds (``bench/work_unit_costs.py`` measures them and prints these
constants), so that ``time_limit_s`` still reads as seconds: the seconds
this work takes on that machine, quiet. The same case does the same work,
so it stops at the same point on any machine under any load; only how long
that takes changes.

The counts are integers, kept per thread (a search runs on one thread; the
CasADi objects are per thread too), so a budget's used work is exact.
Building an NLP or a launch function (once per thread and curve structure,
before the worker's first job when it warms up) is not charged: it depends
on what the thread built before, not on the case. The request's wall-clock
deadline bounds it like everything else.
"""

from __future__ import annotations

import threading

# Per-unit costs [µs of CPU time on the reference machine]. Source: ``bench/work_unit_costs.py --passes 1``,
# 2026-12-15 02:22 UTC, on the team's 2-core x86-64 machine (Python 3.11, CasADi/IPOPT with MUMPS) at a load
# average of 3.4-3.7 (the other engineers' work), least-squares fits over 353 IPOPT solves, 253 NLP
# evaluations, 4310 integrations, 1018 simulations and 13 830 bounded candidates of the 60-request family and
# 12 robust sizings. With these costs the counted work was 0.79 (median; 0.54-0.90 p10-p90) of the CPU time
# of a nominal request and 0.89 of a robust one: the rest is bookkeeping no unit charges. A second run at a
# load of 5.5 fitted every cost 10-25 % higher: exactly the load dependence a work count leaves out.
# Three costs were then scaled by what calling CasADi through preallocated buffers (solver.numeric_function)
# took off them: the fit of both trees, run one after the other on one host on 2026-12-23 (load average 0.9,
# ``--passes 1``), gave NLP evaluations 21.34 -> 14.29 µs per step, integrations 36 -> 8 µs fixed and
# simulations 822 -> 483 µs, and the other costs moved within the noise (that host fits every cost at 1.2-1.7x the
# reference machine's).
# Each charge is rounded to whole microseconds, so the count is an exact integer.
#: One IPOPT solve, whatever its size: the call, the problem set-up, the first evaluation [µs].
IPOPT_SOLVE_US = 3300
#: One IPOPT iteration, per RK4 step of the NLP's grid and per scenario [µs].
IPOPT_ITERATION_PER_STEP_US = 34.0
#: One evaluation of the NLP's expressions with their Jacobian (edge Newton step, vertex certificate),
#: per RK4 step of the NLP's grid and per scenario [µs].
NLP_EVALUATION_PER_STEP_US = 12.0
#: One simulation's own work beside its integrations: set-up, the peak between grid points, the figures [µs].
SIMULATION_US = 317
#: One numeric integration of a launch, whatever its length [µs].
INTEGRATION_US = 10
#: One RK4 step of a numeric integration [µs].
RK4_STEP_US = 1.7
#: The analytic bounds of one candidate (cord, count) in one scenario [µs].
CANDIDATE_BOUND_US = 4.7

_local = threading.local()


def done_us() -> int:
    """The work this thread has done so far [µs of reference CPU time]; only differences mean anything."""
    return getattr(_local, "done_us", 0)


def charge_us(units: float) -> None:
    """Add ``units`` [µs of reference work], rounded to a whole number, to this thread's count."""
    _local.done_us = done_us() + round(units)


def charge_ipopt_solve(iterations: int, grid_steps: int, scenarios: int = 1) -> None:
    """One IPOPT solve of ``iterations`` iterations on an NLP of ``grid_steps`` RK4 steps per scenario."""
    charge_us(IPOPT_SOLVE_US + max(iterations, 0) * IPOPT_ITERATION_PER_STEP_US * grid_steps * scenarios)


def charge_nlp_evaluation(grid_steps: int, scenarios: int = 1) -> None:
    """One evaluation of an NLP's expressions and Jacobian (not by IPOPT)."""
    charge_us(NLP_EVALUATION_PER_STEP_US * grid_steps * scenarios)


def charge_simulation() -> None:
    """One simulation's work beside its integrations (these charge on their own)."""
    charge_us(SIMULATION_US)


def charge_integration(steps: int) -> None:
    """One numeric integration of a launch over ``steps`` RK4 steps."""
    charge_us(INTEGRATION_US + RK4_STEP_US * steps)


def charge_candidate_bounds(candidates: int) -> None:
    """The analytic bounds of ``candidates`` (cord, count, scenario) triples."""
    charge_us(CANDIDATE_BOUND_US * candidates)
