"""The Pareto front of a sizing problem over peak acceleration, cord count, cord mass and stored energy.

Built on the search's own pieces (:class:`~solver.sizing.search.SizingRun`:
its candidates, NLP solve and verification), by the ε-constraint method:

1. For every (cord, count) the bounds leave, the gentlest launch (least peak
   acceleration) is solved; the lowest such peak over all sets and the
   acceleration limit span :data:`PEAK_LEVELS` levels ε.
2. At each level a set can meet, the least stored energy and the lightest
   cords with the peak held to ε are solved. Every answer is re-simulated
   (:meth:`SizingRun.verify`), so every point is a verified design.
3. The non-dominated points are kept, and each is then *certified*: for every
   set with no more cords, the least energy (and the least mass) reachable
   with a peak no higher than the point's is known to be no better than the
   point's, from the level just above its peak (the least energy can only fall
   as ε rises) or, where that cannot decide, from an NLP solved at exactly its
   peak. A point no certificate covers is dropped: the front holds only
   designs that no other design dominates (to the NLPs' optimality and
   :data:`DOMINANCE_RTOL`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.sizing.problem import DesignCandidate, DesignProblem, Objective, SolverStats
from solver.sizing.search import SizingRun, check_search

#: The objectives of the front, all minimised, in the order the API lists them.
PARETO_OBJECTIVES = ("peak_acceleration_g", "cord_count", "cord_mass_kg", "stored_energy_j")
#: Peak-acceleration levels of each set's ε-constraint sweep, between its gentlest launch and the peak of its
#: least-energy (or lightest) one.
PEAK_LEVELS = 3
#: Two figures closer than this (relative) are the same: neither point is better there [-].
DOMINANCE_RTOL = 1e-4


@dataclass
class ParetoPoint:
    """A verified design on the front and its four objectives."""

    candidate: DesignCandidate
    objectives: dict[str, float]


@dataclass
class ParetoFront:
    """The answer of :func:`pareto_front`: the non-dominated designs, gentlest launch first."""

    success: bool
    status: str                     # "optimal" | "feasible" (time limit: certified so far) | "infeasible"
    message: str
    required_speed_m_s: float
    points: list[ParetoPoint]
    stats: SolverStats
    uncertified: int = 0            # non-dominated samples dropped for want of a certificate


def objectives_of(candidate: DesignCandidate) -> dict[str, float]:
    perf = candidate.performance
    return {"peak_acceleration_g": float(perf.peak_acceleration_g), "cord_count": float(candidate.design.count),
            "cord_mass_kg": float(perf.cords_mass_kg), "stored_energy_j": float(perf.stored_energy_j)}


def _better_or_equal(a: float, b: float) -> bool:
    return a <= b + DOMINANCE_RTOL * max(abs(b), 1e-9)


def _strictly_better(a: float, b: float) -> bool:
    return a < b - DOMINANCE_RTOL * max(abs(b), 1e-9)


def dominates(a: dict[str, float], b: dict[str, float]) -> bool:
    """``a`` is no worse than ``b`` in every objective and better in one (beyond :data:`DOMINANCE_RTOL`)."""
    return all(_better_or_equal(a[k], b[k]) for k in PARETO_OBJECTIVES) and any(
        _strictly_better(a[k], b[k]) for k in PARETO_OBJECTIVES)


def non_dominated(points: list[ParetoPoint]) -> list[ParetoPoint]:
    """The points no other dominates; of points equal in every objective, the first."""
    kept: list[ParetoPoint] = []
    for i, p in enumerate(points):
        if any(dominates(q.objectives, p.objectives) for q in points):
            continue
        if any(not dominates(p.objectives, q.objectives) and all(
                _better_or_equal(q.objectives[k], p.objectives[k]) for k in PARETO_OBJECTIVES) for q in kept):
            continue                      # the same objectives as one already kept
        kept.append(p)
    return kept


class _SetCurve:
    """One (cord, count): its gentlest design and, per peak level, its least-energy and lightest designs."""

    def __init__(self, run: SizingRun, cand):
        self.run, self.cand = run, cand
        self.space, self.count = cand.space, cand.count
        self.gentlest: DesignCandidate | None = None
        self.at_level: dict[float, dict[Objective, DesignCandidate | None]] = {}

    def solve_gentlest(self) -> None:
        run = self.run
        start = run.gentlest_start(self.space, self.count, Objective.MIN_PEAK_ACCELERATION)
        if start is None and not run.speed_reachable(self.space, self.count):
            return
        self.gentlest, _ = run.solve(self.space, self.count, Objective.MIN_PEAK_ACCELERATION, start=start)

    def objectives(self) -> list[Objective]:
        out = [Objective.MIN_STORED_ENERGY]
        if self.space.cord.mass_kg_per_m:
            out.append(Objective.MIN_CORD_MASS)
        return out

    def solve_at(self, level_g: float) -> dict[Objective, DesignCandidate | None]:
        """Least energy and lightest set with the peak held to ``level_g`` (cached per level)."""
        if level_g not in self.at_level:
            found = {}
            for objective in self.objectives():
                found[objective], _ = self.run.solve(self.space, self.count, objective,
                                                     acceleration_limit_g=level_g)
            self.at_level[level_g] = found
        return self.at_level[level_g]

    def designs(self) -> list[DesignCandidate]:
        found = [self.gentlest] if self.gentlest is not None else []
        found += [c for level in self.at_level.values() for c in level.values() if c is not None]
        return found

    def cannot_dominate(self, point: dict[str, float]) -> bool | None:
        """True when no design of this set dominates ``point``; None when the sampled levels cannot tell."""
        if self.count > point["cord_count"]:
            return True
        peak = point["peak_acceleration_g"]
        if self.gentlest is None or _strictly_better(peak, self.gentlest.performance.peak_acceleration_g):
            return True                   # the set cannot launch as gently as the point
        if not _strictly_better(self.gentlest.performance.peak_acceleration_g, peak):
            # As gentle as this set goes: a design dominating the point would be its gentlest launch.
            return not dominates(objectives_of(self.gentlest), point)
        # The least energy (mass) at a peak <= ε can only fall as ε rises: the level just above the point's peak
        # bounds it from below.
        above = [level for level in self.at_level if level >= peak]
        if above and self._beyond(self.at_level[min(above)], point):
            return True
        return None

    @staticmethod
    def _beyond(found: dict[Objective, DesignCandidate | None], point: dict[str, float]) -> bool:
        """True when no design as gentle as the point stores less energy, or none weighs less: then none of
        this set dominates it (beyond a tie to :data:`DOMINANCE_RTOL`)."""
        energy, lightest = found.get(Objective.MIN_STORED_ENERGY), found.get(Objective.MIN_CORD_MASS)
        if energy is not None and not _strictly_better(energy.performance.stored_energy_j, point["stored_energy_j"]):
            return True
        if lightest is not None and not _strictly_better(lightest.performance.cords_mass_kg, point["cord_mass_kg"]):
            return True
        return False

    def certify_at(self, point: dict[str, float]) -> bool:
        """Settle :meth:`cannot_dominate` with NLPs solved at exactly the point's peak."""
        return self._beyond(self.solve_at(point["peak_acceleration_g"] * (1 + DOMINANCE_RTOL)), point)


def pareto_front(problem: DesignProblem, levels: int = PEAK_LEVELS) -> ParetoFront:
    """The non-dominated designs of ``problem`` over :data:`PARETO_OBJECTIVES`, each re-simulated and certified.

    ``problem.objective`` is ignored (every objective counts); the time limit
    holds: past it the front certified so far is returned, ``status``
    "feasible". A cord without a known mass per metre weighs 0 kg here.
    """
    check_search(problem)
    run = SizingRun(problem)
    candidates = run.candidates(Objective.MIN_PEAK_ACCELERATION)
    run.stats.candidates = len(candidates)
    live = [c for c in candidates if c.pruned is None]
    run.stats.pruned = len(candidates) - len(live)
    sets = [_SetCurve(run, c) for c in live]
    for curve in sets:
        if run.out_of_time():
            run.stats.timed_out = True
            break
        curve.solve_gentlest()
    reachable = [s for s in sets if s.gentlest is not None]
    limit = problem.requirements.max_acceleration_g
    # First the least energy and the lightest set at the limit itself; then the levels between the gentlest launch
    # and the peaks of those, where the objectives trade against each other.
    for curve in reachable:
        if run.out_of_time():
            run.stats.timed_out = True
            break
        curve.solve_at(limit)
    for curve in reachable:
        top = max([c.performance.peak_acceleration_g for c in curve.at_level.get(limit, {}).values() if c] or [0.0])
        bottom = curve.gentlest.performance.peak_acceleration_g
        if not _strictly_better(bottom, top):
            continue
        for level in np.linspace(bottom, top, levels + 2)[1:-1]:
            if run.out_of_time():
                run.stats.timed_out = True
                break
            curve.solve_at(float(level))

    samples = [ParetoPoint(c, objectives_of(c)) for s in reachable for c in s.designs()]
    front, uncertified = [], 0
    for point in non_dominated(samples):
        certified = True
        for curve in reachable:
            verdict = curve.cannot_dominate(point.objectives)
            if verdict is None:
                if run.out_of_time():
                    run.stats.timed_out = True
                    certified = False
                    break
                verdict = curve.certify_at(point.objectives)
            if not verdict:
                certified = False
                break
        if certified:
            front.append(point)
        else:
            uncertified += 1
    # Re-verify against the request's own limit: the margins then say how far each design is from it.
    for point in front:
        d = point.candidate.design
        space = next(s.space for s in reachable if s.space.cord.id == d.cord_id)
        checked = run.verify(space, d.count, d.cord_length_m, d.roller_displacement_m,
                             Objective.MIN_PEAK_ACCELERATION)
        if checked is not None:
            checked.objective_value = point.candidate.objective_value
            point.candidate = checked
    front.sort(key=lambda p: (p.objectives["peak_acceleration_g"], p.objectives["stored_energy_j"]))
    run.stats.wall_time_ms = run.elapsed_s() * 1e3
    if front:
        status = run.outcome_status(True)
        message = (f"{len(front)} non-dominated designs, peak {front[0].objectives['peak_acceleration_g']:.2f} … "
                   f"{front[-1].objectives['peak_acceleration_g']:.2f} g")
        if run.stats.timed_out:
            message += " (time limit reached: the front certified so far)"
    else:
        status = run.outcome_status(False)
        message = "no design meets every requirement" if not run.stats.timed_out else \
            "the time limit was reached before a design was certified"
    return ParetoFront(bool(front), status, message, run.required_speed, front, run.stats, uncertified)


__all__ = ["DOMINANCE_RTOL", "PARETO_OBJECTIVES", "ParetoFront", "ParetoPoint", "dominates", "non_dominated",
           "objectives_of", "pareto_front"]
