"""A Pareto front → the design answer the API stores (every figure from the model), and its plot (SVG)."""

from __future__ import annotations

import io
from dataclasses import asdict
from typing import Any, Sequence

from matplotlib import rc_context
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread

from app.core.json_values import json_safe
from app.services import results
from solver.sizing.pareto import ParetoFront


def outcome(front: ParetoFront) -> dict[str, Any]:
    """The design response without what the service adds; ``design`` is the front's gentlest launch (None when
    the time limit came first)."""
    members = []
    for point in front.points:
        found = results.candidate(point.candidate, front.required_speed_m_s)
        members.append({"design": found["design"], "performance": found["performance"],
                        "objectives": {**point.objectives, "cord_count": int(point.objectives["cord_count"])},
                        "margins": found["margins"]})
    best = members[0] if members else None      # none: the time limit came before any design was certified
    warnings = [f"{front.uncertified} non-dominated sample(s) left out: no certificate showed them undominated"
                ] if front.uncertified else []
    return {
        "status": front.status, "success": front.success, "message": front.message,
        "required_speed_m_s": float(front.required_speed_m_s), "objective": "pareto",
        "objective_value": best["objectives"]["peak_acceleration_g"] if best else None,
        "design": best["design"] if best else None, "performance": best["performance"] if best else None,
        "margins": best["margins"] if best else [],
        "alternatives": [], "diagnosis": None, "free_length_alternative": None,
        "pareto_front": members, "solver": json_safe(asdict(front.stats)), "warnings": warnings,
    }


def pareto_svg(members: Sequence[dict[str, Any]], title: str) -> bytes:
    """Peak acceleration against stored energy, one marker per design: colour = cord count, size = cord mass;
    each cord set labelled count × cord at its gentlest design."""
    figure = Figure(figsize=(8, 5.2), layout="constrained")
    axis = figure.add_subplot()
    objectives = [m["objectives"] for m in members]
    masses = [o["cord_mass_kg"] for o in objectives]
    top = max(masses) or 1.0
    points = axis.scatter([o["peak_acceleration_g"] for o in objectives], [o["stored_energy_j"] for o in objectives],
                          c=[o["cord_count"] for o in objectives], cmap="viridis",
                          s=[30 + 170 * m / top for m in masses], edgecolors="black", linewidths=0.5)
    figure.colorbar(points, ax=axis, label="cord count [-]")
    labelled = set()
    for member, o in zip(members, objectives):
        group = (o["cord_count"], member["design"]["cord_id"])
        if group in labelled:
            continue                      # one label per cord set, at its gentlest design
        labelled.add(group)
        axis.annotate(f"{group[0]} × {group[1]}, {o['cord_mass_kg']:.2f} kg", (o["peak_acceleration_g"],
                      o["stored_energy_j"]), textcoords="offset points", xytext=(8, -3), fontsize="small",
                      color="0.2")
    axis.set_xlabel("peak acceleration [g, g = 9.81 m/s²]")
    axis.set_ylabel("stored energy [J]")
    axis.grid(True, alpha=0.3)
    axis.set_title(f"{title}\n{len(members)} non-dominated designs (marker area grows with the cords' mass)",
                   fontsize="medium")
    buffer = io.BytesIO()
    with rc_context({"svg.fonttype": "none"}):
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
