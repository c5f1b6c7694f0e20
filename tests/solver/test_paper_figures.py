"""The paper's numerical example (brief section 5), reproduced by the simulator.

Reference values are the brief's recomputed table (the paper's own equations
evaluated without its errata), typed in here, plus the paper's printed values
as a looser check.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from solver.simulate import simulate

FOUR_SIGNIFICANT_FIGURES = 5e-4  # relative

ALPHA_STATED_RAD = 0.175
ALPHA_15_DEG_RAD = math.radians(15.0)

# Brief section 5 table: (model, elevation) -> (tF [s], vF [m/s], a(0+) [g], a(L) [g]), g = 9.81 m/s².
PUBLISHED_TABLE = {
    ("fictive", ALPHA_STATED_RAD): (0.3930, 21.590, 7.664, 1.839),
    ("real", ALPHA_STATED_RAD): (0.4116, 21.848, 6.648, 3.083),
    ("fictive", ALPHA_15_DEG_RAD): (0.3955, 21.401, 7.581, 1.756),
    ("real", ALPHA_15_DEG_RAD): (0.4145, 21.661, 6.565, 3.000),
}
# Decimal places printed in the table, per column.
TABLE_DECIMALS = (4, 3, 3, 3)

# Brief section 5, energies at 15° [J].
FICTIVE_CORD_WORK_J = 16000.0
REAL_CORD_WORK_J = 16392.0
THRUST_WORK_J = 1250.0
GRAVITY_WORK_15_DEG_J = 888.7
FRICTION_WORK_15_DEG_J = 331.7

ROWS = sorted(PUBLISHED_TABLE, key=lambda key: (key[1], key[0]))
ROW_IDS = [f"{model}-{'0.175rad' if alpha == ALPHA_STATED_RAD else '15deg'}" for model, alpha in ROWS]


@pytest.fixture(scope="module")
def results(paper_case):
    return {key: simulate(paper_case.launch(*key)) for key in ROWS}


def _figures(result) -> np.ndarray:
    return np.array([result.launch_time_s, result.exit_speed_m_s,
                     result.initial_acceleration_g, result.final_acceleration_g])


@pytest.mark.parametrize("key", ROWS, ids=ROW_IDS)
def test_table_row_to_four_significant_figures(results, key):
    assert_allclose(_figures(results[key]), PUBLISHED_TABLE[key], rtol=FOUR_SIGNIFICANT_FIGURES, atol=0)


@pytest.mark.parametrize("key", ROWS, ids=ROW_IDS)
def test_table_row_rounds_to_printed_digits(results, key):
    """Stricter than 4 s.f.: each figure rounds to the digits the table prints."""
    half_last_digit = np.array([0.5 * 10.0**-d for d in TABLE_DECIMALS])
    error = np.abs(_figures(results[key]) - np.array(PUBLISHED_TABLE[key]))
    assert np.all(error <= half_last_digit * (1 + 1e-9)), (error, half_last_digit)


@pytest.mark.parametrize("key", ROWS, ids=ROW_IDS)
def test_energy_balance_closes(results, key):
    assert results[key].energy.relative_residual < 1e-6


@pytest.mark.parametrize("model, cord_work_j", [("fictive", FICTIVE_CORD_WORK_J), ("real", REAL_CORD_WORK_J)])
def test_energies_at_15_degrees(results, model, cord_work_j):
    energy = results[(model, ALPHA_15_DEG_RAD)].energy
    assert_allclose(
        [energy.cord_work_j, energy.thrust_work_j, energy.gravity_work_j, energy.friction_work_j],
        [cord_work_j, THRUST_WORK_J, GRAVITY_WORK_15_DEG_J, FRICTION_WORK_15_DEG_J],
        rtol=FOUR_SIGNIFICANT_FIGURES, atol=0,
    )
    assert energy.drag_work_j == 0.0
    assert energy.cord_kinetic_energy_j == 0.0
    # Kinetic energy is what the works leave (paper eq. 23, closed exactly).
    expected_kinetic_j = cord_work_j + THRUST_WORK_J - GRAVITY_WORK_15_DEG_J - FRICTION_WORK_15_DEG_J
    assert_allclose(energy.kinetic_energy_j, expected_kinetic_j, rtol=1e-4)


def test_real_cord_stored_energy_is_eq_28_over_1_5_to_6_5_m(results, paper_case):
    """Erratum: eq. 28 prints ∫ from 1.5 to 6 m, but 4098 J per cord is the integral from 1.5 to 6.5 m."""
    result = results[("real", ALPHA_STATED_RAD)]
    assert_allclose(result.stored_energy_j / paper_case.real_cord_count, 4098.0, rtol=1e-9)
    q1, n1 = paper_case.real_cord_stiffness_n_per_m, paper_case.real_cord_force_at_zero_n
    printed_limits_j = q1 * (6.0**2 - 1.5**2) / 2 + n1 * (6.0 - 1.5)
    assert abs(printed_limits_j - 4098.0) > 500.0


def test_paper_design_runs_outside_the_20_80_window(results, paper_case):
    """The paper's cords run from 81.25 % down to 18.75 %: just outside 20-80 %."""
    result = results[("real", ALPHA_STATED_RAD)]
    assert_allclose([result.start_elongation, result.end_elongation], [0.8125, 0.1875], rtol=1e-12)
    assert not any("working window" in w for w in result.warnings)
    windowed = simulate(paper_case.launch("real", ALPHA_STATED_RAD), working_window=(0.20, 0.80))
    assert any("working window" in w for w in windowed.warnings)


# --- the paper's own printed values (looser; errata noted) -----------------------------------

# Printed values: fictive 21.5 m/s, 7.5 g, 1.6 g (eq. 16-17 text, Fig. 4 and conclusions);
# real 0.41 s, 21.86 m/s, 6.5 g, 3.2 g. Speeds agree with the recomputation to < 0.5 %;
# the accelerations are read off the paper's graphs (Fig. 4, 6) and agree to about
# 0.25 g. All of them come from α = 0.175 rad (10.03°), not the 15° the paper states.
PAPER_PRINTED = {
    "fictive": {"exit_speed_m_s": 21.5, "initial_acceleration_g": 7.5, "final_acceleration_g": 1.6},
    "real": {"launch_time_s": 0.41, "exit_speed_m_s": 21.86,
             "initial_acceleration_g": 6.5, "final_acceleration_g": 3.2},
}
PRINTED_TOLERANCE = {"launch_time_s": 0.005, "exit_speed_m_s": 0.1,
                     "initial_acceleration_g": 0.25, "final_acceleration_g": 0.25}


@pytest.mark.parametrize("model", ["fictive", "real"])
def test_paper_printed_values_loosely(results, model):
    result = results[(model, ALPHA_STATED_RAD)]
    for name, printed in PAPER_PRINTED[model].items():
        assert abs(getattr(result, name) - printed) <= PRINTED_TOLERANCE[name], (name, getattr(result, name), printed)


def test_erratum_fictive_launch_time_is_not_0_9_s(results):
    """The paper prints tF = 0.9 s for the fictive cord; its own eq. 16 gives 0.393 s."""
    t_f = results[("fictive", ALPHA_STATED_RAD)].launch_time_s
    assert abs(t_f - 0.393) < 5e-4
    assert t_f < 0.9 / 2


def test_erratum_stated_15_degrees_is_0_175_rad_for_speeds(results):
    """0.175 rad is 10.03°: the paper's 21.86 m/s matches 0.175 rad, not 15° (which gives 21.66 m/s)."""
    assert math.degrees(ALPHA_STATED_RAD) == pytest.approx(10.03, abs=0.005)
    at_stated = results[("real", ALPHA_STATED_RAD)].exit_speed_m_s
    at_15_deg = results[("real", ALPHA_15_DEG_RAD)].exit_speed_m_s
    assert abs(at_stated - 21.86) < abs(at_15_deg - 21.86)
    assert abs(at_15_deg - 21.86) > 0.15


def test_paper_energy_check_eq_20_to_23(results, paper_case):
    """Eq. 20-23 printed: E_K = 16178 J (from vF = 21.5 m/s), A_g = 888 J, A_μ = 331 J, 17250 J ~ 17397 J.

    The paper's 1 % discrepancy comes from mixing vF at 0.175 rad with works at 15°; at 15° the
    simulated balance closes exactly.
    """
    assert_allclose(0.5 * paper_case.mass_kg * 21.5**2, 16178.0, rtol=1e-4)
    energy = results[("fictive", ALPHA_15_DEG_RAD)].energy
    assert abs(energy.gravity_work_j - 888.0) < 1.0
    assert abs(energy.friction_work_j - 331.0) < 1.0
    supplied_j = energy.cord_work_j + energy.thrust_work_j
    assert_allclose(supplied_j, 17250.0, rtol=1e-9)
    printed_spent_j = 16178.0 + 888.0 + 331.0
    assert_allclose(printed_spent_j, 17397.0, rtol=0, atol=0.5)
    assert abs(printed_spent_j - supplied_j) / supplied_j < 0.01
