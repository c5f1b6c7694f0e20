"""A sweep's feasibility map over two axes (SVG): objective contours where designs exist, and the
infeasible region shaded light and labelled by what binds there."""

from __future__ import annotations

import io
from typing import Any, Sequence

import numpy as np
from matplotlib import rc_context
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread

#: The objective each design minimised, as the map's contour label.
OBJECTIVE_LABELS = {
    "min_peak_acceleration": "peak acceleration [g]",
    "min_stored_energy": "stored energy [J]",
    "min_cord_mass": "cord mass [kg]",
    "min_cord_count": "cord count [-]",
}
#: Light fills for the regions without a design, one per reason (the feasible region stays coloured).
REGION_FILLS = ("#f2d7d5", "#d6eaf8", "#fdebd0", "#e8daef", "#d5f5e3", "#eaecee", "#fcf3cf")


def region_reason(row: dict[str, Any]) -> str | None:
    """None where the point has a design; else why not: what binds, or that it failed or has not run."""
    if row.get("success"):
        return None
    if row.get("item_status") in ("queued", "running"):
        return "not run yet"
    if row.get("item_status") == "cancelled":
        return "cancelled"
    if row.get("item_status") == "failed":
        return "failed"
    binding = row.get("binding")
    return f"infeasible: {binding.replace(';', ' + ').replace('_', ' ')}" if binding else "infeasible"


def map_grid(rows: Sequence[dict[str, Any]], axes: Sequence[dict[str, Any]], x: str, y: str
             ) -> tuple[list[float], list[float], np.ndarray, list[list[str | None]], dict[str, Any]]:
    """The x and y values, the objective on the (y, x) grid (NaN without a design), each cell's reason, and the
    values the other axes are held at (their first)."""
    xs = next(a["values"] for a in axes if a["path"] == x)
    ys = next(a["values"] for a in axes if a["path"] == y)
    held = {a["path"]: a["values"][0] for a in axes if a["path"] not in (x, y)}
    objective = np.full((len(ys), len(xs)), np.nan)
    reasons: list[list[str | None]] = [["not run yet"] * len(xs) for _ in ys]
    column = {value: i for i, value in enumerate(xs)}
    line = {value: j for j, value in enumerate(ys)}
    for row in rows:
        if any(row.get(path) != value for path, value in held.items()):
            continue
        i, j = column.get(row.get(x)), line.get(row.get(y))
        if i is None or j is None:
            continue
        reasons[j][i] = region_reason(row)
        if reasons[j][i] is None and row.get("objective_value") is not None:
            objective[j, i] = float(row["objective_value"])
    return [float(v) for v in xs], [float(v) for v in ys], objective, reasons, held


def sweep_map_svg(rows: Sequence[dict[str, Any]], axes: Sequence[dict[str, Any]], x: str, y: str,
                  title: str) -> bytes:
    """The map as SVG: one cell per point, coloured by the objective where a design exists, with its contour
    lines; each region without a design light and labelled with what binds there, at its centre."""
    xs, ys, objective, reasons, held = map_grid(rows, axes, x, y)
    objective_name = next((r.get("objective") for r in rows if r.get("objective")), "min_peak_acceleration")
    X, Y = np.meshgrid(xs, ys)
    figure = Figure(figsize=(8, 5.6), layout="constrained")
    ax = figure.add_subplot()

    kinds = sorted({r for line in reasons for r in line if r is not None})
    if kinds:
        codes = np.array([[np.nan if r is None else kinds.index(r) for r in line] for line in reasons])
        fills = ListedColormap([REGION_FILLS[k % len(REGION_FILLS)] for k in range(len(kinds))])
        ax.pcolormesh(X, Y, np.ma.masked_invalid(codes), cmap=fills, vmin=-0.5, vmax=len(kinds) - 0.5,
                      shading="nearest")
        for k, kind in enumerate(kinds):
            where = np.argwhere(codes == k)
            j, i = where[np.argmin(((where - where.mean(axis=0)) ** 2).sum(axis=1))]   # the cell nearest its centre
            ax.text(xs[i], ys[j], f"{kind} ({len(where)} points)", ha="center", va="center", fontsize="small",
                    color="#5d6d7e", bbox={"facecolor": "white", "alpha": 0.7, "edgecolor": "none", "pad": 2})

    feasible = np.isfinite(objective)
    if feasible.any():
        cells = ax.pcolormesh(X, Y, np.ma.masked_invalid(objective), cmap="viridis", shading="nearest", alpha=0.9)
        figure.colorbar(cells, ax=ax, label=f"{OBJECTIVE_LABELS.get(objective_name, objective_name)} "
                                            "(feasible designs)")
        if feasible.sum() >= 4 and len(xs) > 1 and len(ys) > 1:
            lines = ax.contour(X, Y, np.ma.masked_invalid(objective), levels=8, colors="black", linewidths=0.6)
            ax.clabel(lines, fontsize="x-small", fmt="%.3g")
        ax.scatter(X[feasible], Y[feasible], s=7, color="white", edgecolors="black", linewidths=0.3,
                   label=f"design found ({int(feasible.sum())})")
        ax.legend(loc="lower left", bbox_to_anchor=(0, 1.0), fontsize="small", frameon=False)

    ax.set_xlabel(_axis_label(x))
    ax.set_ylabel(_axis_label(y))
    held_text = ", ".join(f"{p} = {v}" for p, v in held.items())
    ax.set_title(title + (f"\n(other axes held at {held_text})" if held_text else ""), fontsize="medium")
    buffer = io.BytesIO()
    with rc_context({"svg.fonttype": "none"}):     # labels stay text: searchable, and a smaller file
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()


def _axis_label(path: str) -> str:
    """``uav.mass_kg`` → ``uav.mass [kg]`` (the unit from the SI suffix of the name)."""
    for suffix, unit in (("_m_s", "m/s"), ("_kg_m3", "kg/m³"), ("_kg", "kg"), ("_m2", "m²"), ("_deg", "deg"),
                         ("_n", "N"), ("_g", "g"), ("_m", "m"), ("_c", "°C"), ("_j", "J")):
        if path.endswith(suffix):
            return f"{path[: -len(suffix)]} [{unit}]"
    return f"{path} [-]"
