"""A design's time histories as CSV and as the paper's Figure 6 (SVG)."""

from __future__ import annotations

import csv
import io
from typing import Any

from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread

from app.services.results import TRAJECTORY_SERIES

SPEED_COLOUR = "tab:blue"
ACCELERATION_COLOUR = "tab:red"


def trajectory_csv(trajectory: dict[str, Any]) -> str:
    """One row per grid point; columns are the series, named with their units."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(TRAJECTORY_SERIES)
    writer.writerows(zip(*(trajectory[name] for name in TRAJECTORY_SERIES)))
    return out.getvalue()


def trajectory_svg(trajectory: dict[str, Any], title: str) -> bytes:
    """Speed and acceleration against time on twin axes, with the required speed and the acceleration limit."""
    time_s = trajectory["time_s"]
    figure = Figure(figsize=(8, 4.8), layout="constrained")
    speed_axis = figure.add_subplot()
    acceleration_axis = speed_axis.twinx()

    speed_axis.plot(time_s, trajectory["speed_m_s"], color=SPEED_COLOUR, label="speed")
    speed_axis.axhline(trajectory["required_speed_m_s"], color=SPEED_COLOUR, linestyle="--",
                       label=f"required speed {trajectory['required_speed_m_s']:.3f} m/s")
    acceleration_axis.plot(time_s, trajectory["acceleration_g"], color=ACCELERATION_COLOUR, label="acceleration")
    acceleration_axis.axhline(trajectory["max_acceleration_g"], color=ACCELERATION_COLOUR, linestyle=":",
                              label=f"acceleration limit {trajectory['max_acceleration_g']:g} g")

    speed_axis.set_xlabel("time [s]")
    speed_axis.set_ylabel("speed [m/s]", color=SPEED_COLOUR)
    acceleration_axis.set_ylabel("acceleration [g, g = 9.81 m/s²]", color=ACCELERATION_COLOUR)
    speed_axis.set_xlim(0, time_s[-1])
    speed_axis.set_ylim(0, 1.1 * max(max(trajectory["speed_m_s"]), trajectory["required_speed_m_s"]))
    acceleration_axis.set_ylim(min(0.0, min(trajectory["acceleration_g"]) * 1.1),
                               1.1 * max(max(trajectory["acceleration_g"]), trajectory["max_acceleration_g"]))
    speed_axis.grid(True, alpha=0.3)
    speed_axis.set_title(title)
    lines = speed_axis.get_lines() + acceleration_axis.get_lines()
    speed_axis.legend(lines, [line.get_label() for line in lines], loc="lower center", fontsize="small")

    buffer = io.BytesIO()
    figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
