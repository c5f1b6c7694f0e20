"""Force against elongation of a design's cord, with the working window and the launch's operating span (SVG).

The curve is the cord's (catalogue or inline) as the launch used it: the
branch the launch runs on, scaled for temperature and derating; the window
and the span's end points are the stored case's figures, so a marker that
sits off the curve would show a case that no longer matches its cord.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from catalog.cord import Cord
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread

CURVE_COLOUR = "tab:blue"
SPAN_COLOUR = "tab:red"
WINDOW_COLOUR = "tab:green"


@dataclass(frozen=True)
class OperatingSpan:
    """The stored figures of a launch the plot marks (per cord, the forces at both ends of the stroke)."""

    count: int
    start_elongation: float                 # locked start [-]
    end_elongation: float                   # rail end [-]
    start_force_n: float                    # one cord at the locked start [N]
    end_force_n: float                      # one cord at the rail end [N]
    window: tuple[float, float]             # working window the design was held to [-]
    force_scale: float = 1.0                # temperature × derating on the catalogue force [-]


def cord_force_svg(cord: Cord, span: OperatingSpan, title: str) -> bytes:
    """One cord's force [N] against elongation [-] (the whole set's on the right axis)."""
    figure = Figure(figsize=(8, 4.8), layout="constrained")
    axis = figure.add_subplot()
    branches = [("loading", cord.loading)] + ([("unloading", cord.unloading)] if cord.unloading else [])
    for branch, curve in branches:
        strain = np.linspace(curve.strain_min, curve.strain_max, 200)
        runs = branch == cord.launch_branch
        axis.plot(strain, span.force_scale * curve.force_n(strain), color=CURVE_COLOUR,
                  linestyle="-" if runs else "--", linewidth=1.6 if runs else 1.0,
                  label=f"{branch} branch" + (" (the launch runs on it)" if runs else "")
                  + (f", × {span.force_scale:.4g} (temperature, derating)" if span.force_scale != 1 else ""))

    lo, hi = span.window
    axis.axvspan(lo, hi, color=WINDOW_COLOUR, alpha=0.12, label=f"working window {lo:.0%} … {hi:.0%}")
    ends = ((span.end_elongation, span.end_force_n, "rail end"), (span.start_elongation, span.start_force_n,
                                                                   "locked start"))
    axis.plot([e for e, _, _ in ends], [f for _, f, _ in ends], color=SPAN_COLOUR, linewidth=4, alpha=0.55,
              solid_capstyle="butt", marker="o",
              label=f"operating span ε {span.end_elongation:.3f} … {span.start_elongation:.3f}")
    for strain, force, where in ends:
        axis.annotate(f"{where}\nε = {strain:.3f}, F = {force:.0f} N", (strain, force), textcoords="offset points",
                      xytext=(8, -26) if where == "rail end" else (-8, 8), fontsize="small",
                      ha="left" if where == "rail end" else "right")
    if cord.rated_load_n is not None:
        axis.axhline(cord.rated_load_n, color="0.3", linestyle=":", label=f"rated load {cord.rated_load_n:g} N")

    axis.set_xlabel("elongation ε = stretch / un-stretched length [-]")
    axis.set_ylabel("force of one cord [N]")
    axis.set_xlim(0, max(1.0, *(curve.strain_max for _, curve in branches)))
    axis.set_ylim(bottom=0)
    set_axis = axis.secondary_yaxis("right", functions=(lambda f: f * span.count, lambda f: f / span.count))
    set_axis.set_ylabel(f"force of the set of {span.count} [N]")
    axis.grid(True, alpha=0.3)
    axis.set_title(title)
    axis.legend(loc="upper left", fontsize="small")
    return svg_bytes(figure)


def svg_bytes(figure: Figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
