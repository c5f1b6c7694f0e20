"""Why a sizing request has no design, and what would give it one.

Every figure in a diagnosis is computed for the request at hand: the stroke
the acceleration limit needs, the speed the strongest allowed set reaches
(an NLP maximising exit speed), the acceleration the gentlest launch at the
required speed needs (an NLP without the limit), the cord length the window
needs against what the path allows, and the roller travel that would be needed.
"""

from __future__ import annotations

import math

import numpy as np

from solver.domain import G
from solver.geometry import roller_floor_m, shortest_length_m, window_length_m
from solver.sizing.problem import DesignProblem, Diagnosis, Objective
from solver.sizing.space import start_acceleration_lower_bound_g

#: Acceleration limit used when asking "how gentle could it be?" [g].
UNLIMITED_ACCELERATION_G = 100.0
#: A set whose least release acceleration exceeds the limit by this much (relative) is skipped without an
#: NLP: ten times the re-simulation's tolerance, so no design IPOPT could return would pass verification.
RELEASE_BOUND_RTOL = 1e-3
#: The exit-speed bound's integration error is below this (relative): a cord is passed over only when its
#: bound falls this much short of the fastest launch found.
SPEED_BOUND_RTOL = 1e-5


def diagnose(run) -> Diagnosis:
    """Why ``run`` (a :class:`solver.sizing.search.SizingRun` that found nothing) has no design.

    Uses the run's public state (its spaces, demand, candidates' bounds and
    rejections) and its :meth:`~solver.sizing.search.SizingRun.solve` for the
    NLPs that measure how far each requirement is from being met.
    """
    p: DesignProblem = run.problem
    req = p.requirements
    v_req, L = run.required_speed, p.rail.stroke_m
    binding: list[str] = []
    suggestions: list[str] = []
    quantities: dict[str, float] = {"required_speed_m_s": v_req}
    findings: list[str] = []

    # 1. The stroke: average acceleration over the stroke cannot exceed the peak.
    stroke_needed = v_req**2 / (2 * req.max_acceleration_g * G)
    quantities["stroke_needed_at_acceleration_limit_m"] = stroke_needed
    if stroke_needed > L:
        binding.append("stroke")
        findings.append(f"reaching {v_req:.2f} m/s within {req.max_acceleration_g:g} g needs a stroke of at least "
                        f"{stroke_needed:.2f} m; the rail has {L:g} m")
        suggestions.append(f"lengthen the stroke to at least {stroke_needed:.2f} m, or allow at least "
                           f"{v_req**2 / (2 * L * G):.2f} g")

    # 2. The lightest set cannot be ranked without masses.
    if run.massless and p.objective is Objective.MIN_CORD_MASS:
        binding.append("cord_mass_unknown")
        findings.append("the lightest-set search needs each cord's mass per metre, unknown for "
                        + ", ".join(run.massless))
        suggestions.append("give mass_kg_per_m for " + ", ".join(run.massless) + ", or choose another objective")

    # 3. Geometry: cords whose window does not fit the rail.
    blocked = [s for s in run.spaces if not s.feasible]
    for space in blocked:
        findings.append(space.blocked)
    if blocked and len(blocked) == len(run.spaces):
        binding.append("elongation_window")
        suggestions.extend(_geometry_suggestions(run))
    usable = [s for s in run.spaces if s.feasible]

    # 4. Strongest allowed set: fastest launch within the acceleration limit. The cords are taken by their
    # exit-speed bound, highest first; one whose bound cannot beat the fastest launch found needs no NLP.
    best_speed = None
    tops = []
    for space in usable:
        counts = [n for n in range(1, p.max_cords + 1)
                  if start_acceleration_lower_bound_g(space, n, p.vehicle, p.rail, run.demand, p.include_cord_mass,
                                                      energy_needed_j=0.0) <= req.max_acceleration_g]
        if not counts:
            findings.append(f"cord {space.cord.id}: even one cord exceeds the {req.max_acceleration_g:g} g "
                            "limit at release")
            continue
        bound = math.inf if run.out_of_time() else run.speed_upper_bound_m_s(space, max(counts))
        tops.append((bound, space, max(counts)))
    for bound, space, n_top in sorted(tops, key=lambda top: -top[0]):
        if best_speed is not None and bound * (1 + SPEED_BOUND_RTOL) < best_speed.performance.exit_speed_m_s:
            break
        if run.out_of_time():
            break
        if start_acceleration_lower_bound_g(space, n_top, p.vehicle, p.rail, run.demand, p.include_cord_mass,
                                            energy_needed_j=0.0, over_rest_mass=True) > (
                req.max_acceleration_g * (1 + RELEASE_BOUND_RTOL)):
            # Every setting of this set jerks the UAV and cradle over the limit the instant the lock opens:
            # no design to find, and IPOPT's proof of that is its slowest answer.
            continue
        design, _ = run.solve(space, n_top, Objective.MIN_PEAK_ACCELERATION, speed_required=False,
                              start=run.fastest_start(space, n_top))
        if design is not None and (best_speed is None or
                                   design.performance.exit_speed_m_s > best_speed.performance.exit_speed_m_s):
            best_speed = design
    # Cut short by the time limit, the figures are the best found so far: they bound, but prove nothing.
    speed_cut_short = run.stats.timed_out
    if best_speed is not None:
        v_top = best_speed.performance.exit_speed_m_s
        quantities["fastest_allowed_exit_speed_m_s"] = v_top
        d = best_speed.design
        if v_top < v_req and speed_cut_short:
            findings.append(f"before the time limit, the fastest allowed set found, {d.count} × {d.cord_id}, "
                            f"reaches {v_top:.2f} m/s of the {v_req:.2f} m/s required")
        elif v_top < v_req:
            binding.append("exit_speed")
            findings.append(f"the strongest allowed set, {d.count} × {d.cord_id} (b = {d.cord_length_m:.3f} m, "
                            f"roller {d.roller_displacement_m:.3f} m), reaches {v_top:.2f} m/s of the "
                            f"{v_req:.2f} m/s required ({v_top / v_req:.1%})")
            energy_ratio = (v_req / v_top) ** 2
            suggestions.append(f"about {energy_ratio:.2f}× the launch energy is needed: a stronger cord, more "
                               f"cords than max_cords = {p.max_cords}, more roller travel or a longer stroke")

    # 5. Gentlest launch that does reach the speed, ignoring the acceleration limit. The cords are taken by
    # their lower bound on that peak, lowest first; one whose bounds cannot beat the gentlest found needs no NLP.
    gentlest = None
    unlimited = run.demand_below(UNLIMITED_ACCELERATION_G)
    ranked = []
    for space in usable:
        counts = [cand.count for cand in run.bounded(space, Objective.MIN_PEAK_ACCELERATION) if cand.pruned != "energy"]
        if counts:
            ranked.append((run.peak_lower_bounds_g(space, np.asarray(counts), unlimited), space, counts))
    for bounds, space, counts in sorted(ranked, key=lambda r: float(np.min(r[0]))):
        for i, n in enumerate(counts):
            if gentlest is not None and float(np.min(bounds[i:])) >= gentlest.objective_value:
                break   # no count left can be gentler than the launch found
            if run.out_of_time():
                break
            # From the roller-stop edge when it has the launch: certified there, or IPOPT starts close.
            start = run.gentlest_start(space, n, Objective.MIN_PEAK_ACCELERATION,
                                       acceleration_limit_g=UNLIMITED_ACCELERATION_G)
            design, _ = run.solve(space, n, Objective.MIN_PEAK_ACCELERATION,
                                  acceleration_limit_g=UNLIMITED_ACCELERATION_G, start=start)
            if design is not None:
                if gentlest is None or design.objective_value < gentlest.objective_value:
                    gentlest = design
                break  # more cords of the same type only pull harder at release
    gentlest_cut_short = run.stats.timed_out
    if gentlest is not None:
        g_need = gentlest.performance.peak_acceleration_g
        quantities["gentlest_peak_acceleration_g"] = g_need
        d = gentlest.design
        if g_need > req.max_acceleration_g and gentlest_cut_short:
            findings.append(f"before the time limit, the gentlest launch found reaching {v_req:.2f} m/s, "
                            f"{d.count} × {d.cord_id}, peaks at {g_need:.2f} g")
        elif g_need > req.max_acceleration_g:
            binding.append("peak_acceleration")
            findings.append(f"the gentlest launch reaching {v_req:.2f} m/s, {d.count} × {d.cord_id} "
                            f"(b = {d.cord_length_m:.3f} m), peaks at {g_need:.2f} g, above the "
                            f"{req.max_acceleration_g:g} g limit")
            suggestions.append(f"allow at least {g_need:.2f} g, or lengthen the stroke")
    elif usable and best_speed is None and not gentlest_cut_short:
        findings.append("no cord set starts the cradle within the limits")
        binding.append("exit_speed")

    if run.rejections:
        findings.extend(run.rejections[:3])
    if run.stats.timed_out:
        binding.append("time_limit")
        findings.append(time_limit_finding(run))
    if not binding:
        binding.append("combined")
        findings.append("each requirement can be met alone, but no cord, count, length and roller setting meets "
                        "all of them together")
    message = "No design meets every requirement: " + "; ".join(findings) + "."
    return Diagnosis(binding=list(dict.fromkeys(binding)), message=message,
                     suggestions=list(dict.fromkeys(suggestions)), quantities=quantities)


def time_limit_finding(run) -> str:
    return f"the search stopped at {run.budget.describe()}"


def note_time_limit(diagnosis: Diagnosis, run) -> None:
    """Add the time limit to a diagnosis made before the run (or a search it started) ran out of time."""
    if run.stats.timed_out and "time_limit" not in diagnosis.binding:
        diagnosis.binding.append("time_limit")
        diagnosis.message = diagnosis.message[:-1] + "; " + time_limit_finding(run) + "."


def _geometry_suggestions(run) -> list[str]:
    p = run.problem
    L, P0, dmax = p.rail.stroke_m, p.rail.cord_path_length_m, p.rail.roller_travel_m
    out = []
    for space in run.spaces:
        lo, hi = space.window
        if hi <= lo:
            continue
        b_min = shortest_length_m((lo, hi), L, P0)
        if p.cord_length_m is not None and p.cord_length_m < window_length_m((lo, hi), L):
            out.append(f"use cords of at least {window_length_m((lo, hi), L):.3f} m (L/(hi − lo)) instead of "
                       f"{p.cord_length_m:g} m, or leave the length free")
        travel = roller_floor_m(b_min, lo, L, P0)
        if travel > dmax:
            out.append(f"give the rear roller at least {travel:.3f} m of travel (has {dmax:g} m) "
                       f"so that a {b_min:.3f} m cord ends the stroke at {lo:.0%}")
    return out
