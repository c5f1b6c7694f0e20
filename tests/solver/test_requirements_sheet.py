"""A requirements sheet for the paper's rail, sized whole and re-checked at every corner of its ranges.

The sheet: launch angle 5°…15° (the paper's adjustable rail), UAV 60…80 kg,
−20…+40 °C with a Ø18 line that has a stiffness temperature coefficient,
10 g. Every row of the answer is re-checked here by the independent DOP853
integration of ``test_reference_integration`` (the brief's force model
restated from scratch, the release over UAV + cradle included) at each
corner, and the crew figures by hand.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.domain import LaunchError, Rail, Thrust, Vehicle
from solver.field.compliance import RequirementsSheet, size_to_sheet
from solver.sizing.problem import DesignProblem
from tests.solver.test_reference_integration import Case, reference_launch

G_M_S2 = 9.81
#: The paper's Ø18 line (eq. 25: 0.98 daN per % + 33 daN). Mass per metre: the cord-data estimate (0.29 kg/m).
#: Coefficient +0.2 %/K: inside the +1.7…3.4 % per 10 °C that natural rubber shows (cord-data notes).
COEFFICIENT_PER_K = 0.002
STRAIN, FORCE = (0.2, 0.5, 0.8), (526.0, 820.0, 1114.0)
CORD = Cord(id="o18-tc", name="Ø18 line with a temperature coefficient", loading=ForceCurve.from_points(STRAIN, FORCE),
            mass_kg_per_m=0.29, temperature_coefficient_per_k=COEFFICIENT_PER_K, diameter_mm=18.0)
#: The paper's rail: 5 m stroke, 14.5 m cord path; 5 kg cradle, μ = 0.1, 250 N thrust, stall 18.7 m/s.
PROBLEM = DesignProblem(vehicle=Vehicle(70.0, 5.0, 0.1, Thrust(250.0)), rail=Rail(5.0, math.radians(10.0), 14.5, 1.5),
                        stall_speed_m_s=18.7, cords=(CORD,), max_cords=8, time_limit_s=60)
SHEET = RequirementsSheet(launch_angle_range_deg=(5.0, 15.0), take_off_mass_range_kg=(60.0, 80.0),
                          temperature_range_c=(-20.0, 40.0), max_acceleration_g=10.0, max_envelope_length_m=7.0,
                          front_overhang_m=0.5, rear_overhang_m=1.0, crew=2, winch_mechanical_advantage=8.0,
                          max_winch_force_per_person_n=450.0, max_cord_mass_kg=20.0)
RTOL = 1e-4


@pytest.fixture(scope="module")
def answer():
    return size_to_sheet(PROBLEM, SHEET)


def _reference_at(answer, corner):
    design = answer.design
    scale = 1.0 + COEFFICIENT_PER_K * (corner.temperature_c - 20.0)
    case = Case(name=corner.label, uav_mass_kg=corner.uav_mass_kg, cradle_mass_kg=5.0, friction_coefficient=0.1,
                thrust_static_n=250.0, thrust_zero_speed_m_s=None, wing_area_m2=0.0, drag_coefficient=0.0,
                lift_coefficient=0.0, air_density_kg_m3=1.225, stroke_m=5.0,
                elevation_rad=math.radians(corner.elevation_deg), cord_path_length_m=14.5, roller_travel_m=1.5,
                roller_displacement_m=corner.roller_displacement_m, cord_count=design.count,
                cord_length_m=design.cord_length_m, cord_mass_kg_per_m=0.29, force_scale=scale,
                loading_strain=STRAIN, loading_force_n=FORCE)
    return case, reference_launch(case)


def test_the_sheet_is_met_with_one_cord_set(answer):
    assert answer.success, answer.message
    rows = {r.requirement: r for r in answer.compliance}
    assert set(rows) == {"final_launch_velocity", "launch_angle_range", "take_off_mass_range", "temperature_range",
                         "max_envelope_length", "max_acceleration", "max_cord_mass", "max_winch_force_per_person"}
    assert all(r.status == "met" for r in rows.values()), [r for r in rows.values() if r.status != "met"]
    # One setting per corner: 2 angles × 2 masses × 2 temperatures.
    assert sorted((s.elevation_deg, s.uav_mass_kg, s.temperature_c) for s in answer.settings) == [
        (a, m, t) for a in (5.0, 15.0) for m in (60.0, 80.0) for t in (-20.0, 40.0)]


def test_every_corner_rechecked_by_independent_integration(answer):
    required = 1.15 * 18.7
    design = answer.design
    for corner in answer.settings:
        case, ref = _reference_at(answer, corner)
        assert ref.exit_speed_m_s >= required * (1 - RTOL), corner.label
        assert ref.peak_acceleration_m_s2 / G_M_S2 <= 10.0 * (1 + RTOL), corner.label
        assert corner.exit_speed_m_s == pytest.approx(ref.exit_speed_m_s, rel=1e-5)
        assert corner.peak_acceleration_g == pytest.approx(ref.peak_acceleration_m_s2 / G_M_S2, rel=1e-5)
        # The window (20-80 %) and the roller travel hold at every corner.
        start = (14.5 + 2 * corner.roller_displacement_m - design.cord_length_m) / design.cord_length_m
        assert 0.0 <= corner.roller_displacement_m <= 1.5 + 1e-12
        assert start <= 0.8 + 1e-6 and start - 5.0 / design.cord_length_m >= 0.2 - 1e-6


def test_rows_agree_with_hand_computation(answer):
    rows = {r.requirement: r for r in answer.compliance}
    design = answer.design
    assert rows["max_envelope_length"].value == pytest.approx(6.5)
    assert rows["max_envelope_length"].margin == pytest.approx(0.5)
    assert rows["max_cord_mass"].value == pytest.approx(design.count * design.cord_length_m * 0.29, rel=1e-12)
    worst_haul = 0.0
    for corner in answer.settings:
        scale = 1.0 + COEFFICIENT_PER_K * (corner.temperature_c - 20.0)
        start = (14.5 + 2 * corner.roller_displacement_m - design.cord_length_m) / design.cord_length_m
        per_cord = scale * (526.0 + 980.0 * (start - 0.2))          # the straight line through the points
        weight = (corner.uav_mass_kg + 5.0) * G_M_S2
        a = math.radians(corner.elevation_deg)
        worst_haul = max(worst_haul, design.count * per_cord - weight * math.sin(a) + 0.1 * weight * math.cos(a))
    assert rows["max_winch_force_per_person"].value == pytest.approx(worst_haul / 8.0 / 2, rel=1e-6)
    assert rows["max_acceleration"].value == pytest.approx(max(s.peak_acceleration_g for s in answer.settings))


def test_heaviest_mass_at_full_roller_travel(answer):
    """At the reported heaviest mass, full travel at the hardest corner just reaches the speed."""
    rows = {r.requirement: r for r in answer.compliance}
    heaviest = rows["take_off_mass_range"].value
    assert heaviest >= 80.0
    design = answer.design
    for mass, sign in ((heaviest * 0.995, +1), (heaviest * 1.005, -1)):
        case = Case(name="heaviest", uav_mass_kg=mass, cradle_mass_kg=5.0, friction_coefficient=0.1,
                    thrust_static_n=250.0, thrust_zero_speed_m_s=None, wing_area_m2=0.0, drag_coefficient=0.0,
                    lift_coefficient=0.0, air_density_kg_m3=1.225, stroke_m=5.0, elevation_rad=math.radians(15.0),
                    cord_path_length_m=14.5, roller_travel_m=1.5,
                    roller_displacement_m=min(1.5, (1.8 * design.cord_length_m - 14.5) / 2),
                    cord_count=design.count, cord_length_m=design.cord_length_m, cord_mass_kg_per_m=0.29,
                    force_scale=1.0 + COEFFICIENT_PER_K * (-20.0 - 20.0), loading_strain=STRAIN, loading_force_n=FORCE)
        assert sign * (reference_launch(case).exit_speed_m_s - 1.15 * 18.7) > 0


def test_an_unmeetable_sheet_names_the_failing_row_and_by_how_much():
    strict = RequirementsSheet(launch_angle_range_deg=(5.0, 15.0), take_off_mass_range_kg=(60.0, 80.0),
                               temperature_range_c=(-20.0, 40.0), max_acceleration_g=10.0,
                               max_envelope_length_m=6.0, front_overhang_m=0.5, rear_overhang_m=1.0,
                               crew=2, winch_mechanical_advantage=8.0, max_winch_force_per_person_n=100.0)
    answer = size_to_sheet(PROBLEM, strict)
    assert not answer.success
    rows = {r.requirement: r for r in answer.compliance}
    assert rows["max_envelope_length"].status == "not_met"
    assert rows["max_envelope_length"].margin == pytest.approx(-0.5)
    winch = rows["max_winch_force_per_person"]
    assert winch.status == "not_met" and winch.margin == pytest.approx(100.0 - winch.value)
    assert "max_envelope_length by 0.5 m" in answer.message
    assert f"max_winch_force_per_person by {abs(winch.margin):.4g} N" in answer.message


def test_temperature_not_checkable_without_a_coefficient():
    plain = Cord(id="o18", name="Ø18 line", loading=ForceCurve.from_points(STRAIN, FORCE), mass_kg_per_m=0.29)
    problem = DesignProblem(vehicle=PROBLEM.vehicle, rail=PROBLEM.rail, stall_speed_m_s=18.7, cords=(plain,),
                            max_cords=8, time_limit_s=60)
    answer = size_to_sheet(problem, RequirementsSheet(temperature_range_c=(-20.0, 40.0)))
    row = next(r for r in answer.compliance if r.requirement == "temperature_range")
    assert row.status == "not_checkable"
    assert "no stiffness temperature coefficient" in row.detail


def test_an_impossible_range_is_not_met():
    """80 kg at 21.5 m/s and 60 kg under 4 g cannot share one cord set on this rail."""
    answer = size_to_sheet(PROBLEM, RequirementsSheet(take_off_mass_range_kg=(30.0, 80.0), max_acceleration_g=4.0))
    assert not answer.success
    rows = {r.requirement: r for r in answer.compliance}
    assert rows["take_off_mass_range"].status == "not_met"
    assert answer.message.startswith("the sheet is not met")


def test_a_temperature_the_cord_cannot_take_names_the_sheet_range():
    # +0.2 %/K about 20 °C: 1 + 0.002 (T - 20) = 0 at T = -480 °C is out of reach, so a steeper cord:
    # +2 %/K gives no force at 20 - 1/0.02 = -30 °C, and the sheet reaches -40 °C.
    steep = Cord(id="o18-steep", name="Ø18 line, steep coefficient", loading=CORD.loading,
                 mass_kg_per_m=0.29, temperature_coefficient_per_k=0.02, diameter_mm=18.0)
    problem = dataclasses.replace(PROBLEM, cords=(steep,))
    sheet = dataclasses.replace(SHEET, temperature_range_c=(-40.0, 40.0))
    with pytest.raises(LaunchError) as caught:
        size_to_sheet(problem, sheet)
    assert caught.value.details["field"] == "requirements_sheet.temperature_range_c"
    assert caught.value.message.startswith("requirements_sheet.temperature_range_c: cord o18-steep: temperature -40")
