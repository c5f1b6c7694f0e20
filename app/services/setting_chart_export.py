"""A setting chart (:class:`solver.field.SettingChart`) as CSV and as a printable SVG.

The solver computes the chart's numbers; this module only prints them. The
drawing reads at a glance: the settings the cords allow are a clear band,
what the window or the roller travel forbids is light grey, masses with no
setting at any temperature are light red, and each temperature's working
line is bold and labelled with the settings and masses it covers.
"""

from __future__ import annotations

import csv
import io
import math

import matplotlib
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from solver.domain import G
from solver.field import SettingChart
from solver.field.setting_chart import LIMIT_MARKS

CSV_COLUMNS = (
    ("uav_mass_kg", "{:.3f}"), ("temperature_c", "{:.1f}"), ("force_scale", "{:.4f}"),
    ("required_speed_m_s", "{:.3f}"), ("feasible", None), ("roller_displacement_m", "{:.4f}"), ("set_by", None),
    ("exit_speed_m_s", "{:.3f}"), ("peak_acceleration_g", "{:.3f}"), ("start_elongation", "{:.4f}"),
    ("end_elongation", "{:.4f}"), ("launch_time_s", "{:.4f}"), ("max_cord_force_n", "{:.1f}"),
    ("preload_force_n", "{:.1f}"), ("evaluated_roller_displacement_m", "{:.4f}"),
    ("needed_roller_displacement_m", "{:.4f}"),
)
#: The forbidden settings and the masses with no setting: light, so the working lines stand out.
FORBIDDEN_FILL = "#f2f2f2"
FORBIDDEN_EDGE = "#b0b0b0"
IMPOSSIBLE_FILL = "#fbe4e4"


def chart_csv(chart: SettingChart) -> str:
    """The chart as CSV text: one row per (temperature, mass), SI units in the column names.

    Impossible rows have an empty ``roller_displacement_m`` and name the limit
    (``limit``, ``limit_value``, ``limit_threshold``, ``limit_unit``, ``limit_excess``) and a message.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([name for name, _ in CSV_COLUMNS] +
                    ["limit", "limit_value", "limit_threshold", "limit_unit", "limit_excess", "message"])
    for c in chart.rows():
        row = []
        for name, fmt in CSV_COLUMNS:
            value = getattr(c, name)
            if value is None:
                row.append("")
            elif fmt is None:
                row.append(str(value).lower() if isinstance(value, bool) else str(value))
            else:
                row.append(fmt.format(value))
        v = c.violations[0] if c.violations else None
        row += ["", "", "", "", ""] if v is None else [v.name, f"{v.value:.6g}", f"{v.limit:.6g}", v.unit,
                                                        f"{v.excess:.6g}"]
        row.append(c.message)
        writer.writerow(row)
    return buf.getvalue()


def chart_svg(chart: SettingChart, title: str | None = None) -> str:
    """The chart as a printable SVG (A5 landscape): roller setting against UAV mass, one line per temperature."""
    return render_chart(chart, title, "svg").decode("utf-8")


def working_range(masses: list[float], settings: list[float | None]) -> str | None:
    """What a working line says in words: "roller at 1.000 m for 52–73 kg" (None where no mass works)."""
    works = [(m, d) for m, d in zip(masses, settings) if d is not None]
    if not works:
        return None
    low, high = min(d for _, d in works), max(d for _, d in works)
    setting = f"roller at {low:.3f} m" if math.isclose(low, high, abs_tol=5e-4) else \
        f"roller {low:.3f}–{high:.3f} m"
    first, last = works[0][0], works[-1][0]
    span = f"{first:g} kg" if first == last else f"{first:g}–{last:g} kg"
    gaps = len(works) < masses.index(last) - masses.index(first) + 1
    return f"{setting} for {span}" + (" (with gaps)" if gaps else "")


def render_chart(chart: SettingChart, title: str | None = None, fmt: str = "svg") -> bytes:
    """The chart drawn by matplotlib in ``fmt`` (``svg``, ``png``, ``pdf``), as bytes."""
    d, rng = chart.design, chart.roller_range
    lo, hi = rng.window
    masses = list(chart.uav_masses_kg)
    with matplotlib.rc_context({"svg.hashsalt": "setting-chart", "svg.fonttype": "none", "font.size": 8.5}):
        fig = Figure(figsize=(8.27, 5.83))
        ax = fig.add_subplot()
        shown = [c.needed_roller_displacement_m or c.evaluated_roller_displacement_m or 0.0 for c in chart.rows()]
        y_top = max([rng.ceiling_m, d.rail.roller_travel_m, *shown]) * 1.12 + 0.02
        edges = _cell_edges(masses)
        handles = []
        if not rng.empty:
            # The settings the cords allow stay clear; what the window or the travel forbids is light grey.
            ceiling = (f"beyond the roller travel ({d.rail.roller_travel_m:.3f} m)"
                       if rng.ceiling_limit == "roller_travel" else f"start elongation above {hi:.0%}")
            for bottom, top, label in ((rng.ceiling_m, y_top, ceiling),
                                       (0.0, rng.floor_m, f"end elongation below {lo:.0%}")):
                if top <= bottom:
                    continue
                ax.axhspan(bottom, top, facecolor=FORBIDDEN_FILL, edgecolor="none", zorder=0)
                ax.text(edges[0], (bottom + top) / 2, f"  not allowed: {label}", va="center", ha="left",
                        fontsize=7, color="0.45", zorder=1)
            for y in (rng.floor_m, rng.ceiling_m):
                ax.axhline(y, color=FORBIDDEN_EDGE, linewidth=0.6, zorder=1)
            allowed = (f"d = {rng.floor_m:.3f} m only" if math.isclose(rng.floor_m, rng.ceiling_m, abs_tol=5e-4)
                       else f"{rng.floor_m:.3f}–{rng.ceiling_m:.3f} m")
            handles.append(Patch(facecolor="white", edgecolor=FORBIDDEN_EDGE,
                                 label=f"settings the window and the travel allow: {allowed}"))
            handles.append(Patch(facecolor=FORBIDDEN_FILL, edgecolor="none", label="not allowed: " + ceiling))
            if rng.floor_m > 0:
                handles.append(Patch(facecolor=FORBIDDEN_FILL, edgecolor="none",
                                     label=f"not allowed: end elongation below {lo:.0%}"))
        every = [j for j in range(len(masses)) if all(not row[j].feasible for row in chart.cells)]
        for j in every:
            ax.axvspan(edges[j], edges[j + 1], color=IMPOSSIBLE_FILL, linewidth=0, zorder=0.5)
        if every:
            handles.append(Patch(color=IMPOSSIBLE_FILL, label="impossible at every temperature"))
            reasons = sorted({chart.cells[0][j].limit or "?" for j in every})
            ax.text((edges[every[0]] + edges[every[-1] + 1]) / 2, 0.04 * y_top,
                    "no setting works\n(" + ", ".join(r.replace("_", " ") for r in reasons) + ")", ha="center",
                    va="bottom", fontsize=7.5, color="#a04040", zorder=2)

        cmap = matplotlib.colormaps["coolwarm"]
        known = [t for t in chart.temperatures_c if t is not None]
        t_lo, t_hi = (min(known), max(known)) if known else (0.0, 0.0)
        any_bad = False
        for i, (row, t) in enumerate(zip(chart.cells, chart.temperatures_c)):
            rgba = cmap(0.5 if t is None or t_hi == t_lo else (t - t_lo) / (t_hi - t_lo))
            # Darkened: a pale mid-range colour vanishes in print (a single line is near black).
            color = tuple(0.25 * x for x in rgba[:3]) if len(chart.cells) == 1 else tuple(0.75 * x for x in rgba[:3])
            name = "catalogue force" if t is None else f"{t:g} °C"
            settings = [c.roller_displacement_m if c.feasible else None for c in row]
            words = working_range(masses, settings)
            trend = [c.roller_displacement_m if c.feasible else
                     (c.needed_roller_displacement_m or c.evaluated_roller_displacement_m) for c in row]
            ax.plot(masses, [math.nan if y is None else y for y in trend], ":", color=color, linewidth=0.9,
                    zorder=3)
            line, = ax.plot(masses, [math.nan if y is None else y for y in settings], "-o", color=color,
                            markersize=4.5, linewidth=3.0, zorder=5, solid_capstyle="round",
                            label=f"{name}: {words}" if words else f"{name}: no mass works")
            handles.append(line)
            if words:
                works = [(m, y) for m, y in zip(masses, settings) if y is not None]
                m_mid, y_mid = works[len(works) // 2]
                ax.annotate(f"{name}: {words}" if len(chart.cells) > 1 else words, (m_mid, y_mid),
                            textcoords="offset points", xytext=(0, 9 + 11 * i), ha="center", fontsize=8.5,
                            fontweight="bold", color=color, zorder=6,
                            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1.5})
            for c, y in zip(row, trend):
                if c.feasible or y is None:
                    continue
                any_bad = True
                ax.plot([c.uav_mass_kg], [y], "x", color=color, markersize=5, markeredgewidth=1.2, zorder=4)
                v = c.violations[0]
                text = LIMIT_MARKS.get(v.name, "?") + (f" −{v.excess:.2f}" if v.unit == "m/s" else
                                                       f" +{v.excess:.2f}" if v.unit in ("g", "m") else
                                                       f" +{v.excess:.1%}" if v.unit == "-" else "")
                ax.annotate(text, (c.uav_mass_kg, y), textcoords="offset points", xytext=(4, -9 - 8 * i),
                            fontsize=6, color=color, zorder=4)
        if any_bad:
            handles.append(Line2D([], [], linestyle="none", marker="x", color="0.3",
                                  label="impossible at that mass (limit and shortfall marked)"))
        if rng.empty:
            ax.text(0.5, 0.5, "no setting works: " + chart.rows()[0].message, transform=ax.transAxes,
                    ha="center", va="center", wrap=True, fontsize=9)
        ax.set_xlim(edges[0], edges[-1])
        ax.set_ylim(0.0, y_top)
        ax.set_xlabel("UAV mass [kg]")
        ax.set_ylabel("rear-roller setting d [m] (back from home)")
        req = d.requirements
        margin = f"(1 + {req.speed_margin:g}) × stall"
        speeds = sorted({round(c.required_speed_m_s, 2) for c in chart.rows()})
        speed_text = f"{speeds[0]:.2f} m/s" if len(speeds) == 1 else f"{speeds[0]:.2f}–{speeds[-1]:.2f} m/s"
        ax.set_title(title or (f"Rear-roller setting: {d.summary()}"
                               + (", engine out" if chart.thrust_lost else "")
                               + f"\nleast preload reaching {speed_text} ({margin}); peak ≤ "
                               f"{req.max_acceleration_g:g} g (g = {G} m/s²); elongation {lo:.0%}–{hi:.0%}"),
                     fontsize=9)
        ax.grid(True, linewidth=0.3, alpha=0.5, zorder=0)
        rows_of_legend = math.ceil(len(handles) / 2)
        footer = ("× impossible, marked with the limit and by how much: v speed short [m/s], g acceleration over [g], "
                  "d roller travel short [m],\nε0/εL elongation outside the window, F rated load. Dotted: the trend "
                  "into impossible cases.")
        caveats = [n for n in chart.notes if "temperature coefficient" in n][:1]
        if caveats:
            footer += "\nNote: " + caveats[0]
        fig.text(0.01, 0.01, footer, fontsize=6)
        bottom = 0.05 + 0.015 * len(caveats) + 0.032 * rows_of_legend
        fig.legend(handles=handles, fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 0.055 + 0.015 * len(caveats)),
                   ncol=2, frameon=False)
        fig.tight_layout(rect=(0, bottom, 1, 1))
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, metadata={"Date": None} if fmt in ("svg", "pdf") else None, dpi=150)
    return buf.getvalue()


def _cell_edges(values: list[float]) -> list[float]:
    if len(values) == 1:
        half = max(0.05 * values[0], 0.5)
        return [values[0] - half, values[0] + half]
    mids = [(a + b) / 2 for a, b in zip(values, values[1:])]
    return [values[0] - (mids[0] - values[0]), *mids, values[-1] + (values[-1] - mids[-1])]
