"""The setting chart printed: CSV with units, and an SVG whose working line is bold and labelled.

The charts are the solver tests' (the paper's rail, the Ø18 line with a temperature coefficient); the
figures printed are checked against the chart's own cells, and the labels against the chart's ranges.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import xml.etree.ElementTree as ET

import pytest

from app.services.setting_chart_export import chart_csv, chart_svg, working_range
from solver.field import setting_chart
from tests.solver.test_field_setting_chart import (MASSES_KG, TEMPERATURES_C, chart, design,  # noqa: F401
                                                   nominal, problem)


def test_csv_lists_every_cell_with_units(chart):  # noqa: F811
    rows = list(csv.DictReader(io.StringIO(chart_csv(chart))))
    assert len(rows) == len(MASSES_KG) * len(TEMPERATURES_C)
    assert {"uav_mass_kg", "temperature_c", "roller_displacement_m", "exit_speed_m_s", "peak_acceleration_g",
            "start_elongation", "end_elongation", "limit", "limit_excess"} <= set(rows[0])
    for row, cell in zip(rows, chart.rows()):
        assert float(row["uav_mass_kg"]) == cell.uav_mass_kg
        if cell.feasible:
            assert row["feasible"] == "true" and row["limit"] == ""
            assert float(row["roller_displacement_m"]) == pytest.approx(cell.roller_displacement_m, abs=5e-5)
        else:
            assert row["feasible"] == "false" and row["roller_displacement_m"] == ""
            assert row["limit"] == cell.limit and float(row["limit_excess"]) > 0


def test_svg_is_printable_and_labelled(chart):  # noqa: F811
    svg = chart_svg(chart)
    root = ET.fromstring(svg)                           # well-formed XML
    assert root.tag.endswith("svg")
    for text in ("UAV mass [kg]", "rear-roller setting d [m]", "-20 °C", "40 °C", "impossible at every temperature",
                 "not allowed: start elongation above 80%", "not allowed: end elongation below 20%"):
        assert text in svg, text
    assert chart_svg(chart) == svg                      # deterministic: prints the same every time


def test_each_working_line_is_labelled_with_its_settings_and_masses(chart):  # noqa: F811
    svg = chart_svg(chart)
    for row, t in zip(chart.cells, chart.temperatures_c):
        works = [c for c in row if c.feasible]
        if not works:
            continue
        settings = [c.roller_displacement_m for c in works]
        low, high = f"{min(settings):.3f}", f"{max(settings):.3f}"
        label = f"{t:g} °C: roller {low}–{high} m" if low != high else f"{t:g} °C: roller at {low} m"
        assert label in svg, label
        assert f"for {works[0].uav_mass_kg:g}–{works[-1].uav_mass_kg:g} kg" in svg


def test_working_range_in_words():
    assert working_range([50.0, 55.0, 60.0, 65.0], [None, 1.0, 1.0, None]) == "roller at 1.000 m for 55–60 kg"
    assert working_range([50.0, 55.0, 60.0], [0.65, None, 0.7]) == "roller 0.650–0.700 m for 50–60 kg (with gaps)"
    assert working_range([50.0], [None]) is None


def test_an_all_impossible_chart_still_prints(design):  # noqa: F811
    short = dataclasses.replace(design, cord_length_m=8.0, roller_displacement_m=0.0)
    assert "<svg" in chart_svg(setting_chart(short, [60.0, 70.0], [0.0]))
