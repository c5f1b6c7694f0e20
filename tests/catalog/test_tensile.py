"""Tensile-test fitting against generated tests of a known curve pair (tests/catalog/tensile_data.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catalog.tensile import TensileDataError, cord_entry, fit_test, read_csv, read_samples, temperature_coefficient
from tests.catalog import tensile_data as data

GAUGE_M = 0.5
#: Largest error of a fitted branch over the tested range [N]: the noise is 3 N on each of ~600 points
#: a branch, so a knot is known to about 0.5 N; the rest is the cubics' shape error on a smooth curve.
BRANCH_TOLERANCE_N = 4.0


@pytest.fixture(scope="module")
def fitted():
    return fit_test(read_samples(data.samples(), gauge_length_m=GAUGE_M))


def test_cycles_and_directions_are_inferred_from_the_extension_rate():
    samples = read_samples(data.samples(with_columns=True), gauge_length_m=GAUGE_M)
    given = read_samples(data.samples(), gauge_length_m=GAUGE_M)
    assert given.inferred == ("direction", "cycle") and samples.inferred == ()
    assert given.cycles == [1, 2, 3, 4, 5]
    # Where the strain moves, the rate's sign gives the generator's labels; where it stands still (each cycle
    # starts at the strain the last one ended at) the sample keeps the direction before it.
    moving = np.concatenate([[True], np.diff(given.strain) != 0])
    assert np.array_equal(given.loading[moving], samples.loading[moving])
    assert np.array_equal(given.cycle[moving], samples.cycle[moving])
    assert np.count_nonzero(~moving) == 4


def test_both_branches_are_recovered(fitted):
    grid = np.linspace(*fitted.strain_range, 181)
    assert fitted.strain_range == pytest.approx((0.0, data.TOP_STRAIN))
    assert np.max(np.abs(fitted.loading.curve.force_n(grid) - data.loading_n(grid))) < BRANCH_TOLERANCE_N
    assert np.max(np.abs(fitted.unloading.curve.force_n(grid) - data.unloading_n(grid))) < BRANCH_TOLERANCE_N
    assert fitted.loading.curve.is_increasing() and fitted.unloading.curve.is_increasing()


def test_the_first_cycle_is_discarded_unless_kept(fitted):
    assert fitted.cycles_used == (2, 3, 4, 5) and fitted.cycles_in_test == 5
    kept = fit_test(read_samples(data.samples(), gauge_length_m=GAUGE_M), discard_first_cycle=False)
    assert kept.cycles_used == (1, 2, 3, 4, 5)
    grid = np.linspace(0.3, 0.9, 61)
    # With the Mullins cycle (35 % stiffer) in the pool, the loading fit sits well above the later cycles.
    assert np.max(kept.loading.curve.force_n(grid) - data.loading_n(grid)) > 30.0


def test_residuals_scatter_and_hysteresis_are_recovered(fitted):
    # Residual about the pooled fit: the noise and the cycles' offsets, sqrt(3² + mean offset²).
    offsets = np.array(data.CYCLE_OFFSETS_N[1:])
    expected_rms = math.sqrt(data.NOISE_N**2 + float(np.mean(offsets**2)))
    assert fitted.loading.rms_n == pytest.approx(expected_rms, rel=0.1)
    assert fitted.unloading.rms_n == pytest.approx(expected_rms, rel=0.1)
    assert fitted.cycle_scatter_n == pytest.approx(data.true_cycle_scatter_n(), rel=0.15)
    assert fitted.hysteresis_loss == pytest.approx(data.true_hysteresis_loss(), abs=0.003)


def test_one_cycle_has_no_scatter_and_the_fit_still_holds():
    one = fit_test(read_samples(data.samples(cycles=2), gauge_length_m=GAUGE_M))
    assert one.cycles_used == (2,) and one.cycle_scatter_n is None
    grid = np.linspace(0.05, 0.9, 86)      # near zero strain the −6 N offset is clipped at 0 N by the generator
    assert np.max(np.abs(one.loading.curve.force_n(grid) - data.loading_n(grid) - data.CYCLE_OFFSETS_N[1])) < BRANCH_TOLERANCE_N


@pytest.mark.parametrize("temperatures", [(20.0, 0.0), (20.0, 0.0, 40.0)])
def test_temperature_coefficient_is_recovered(temperatures):
    curves = [(t, fit_test(read_samples(data.samples(temperature_c=t, seed=i), gauge_length_m=GAUGE_M)).loading.curve)
              for i, t in enumerate(temperatures)]
    result = temperature_coefficient(curves)
    # The force is proportional to 1 + α(T − 20): the work ratio is too. The fits' noise moves it by < 0.3e-4 /K
    # per 20 K here; the tolerance allows ten times that.
    assert result.coefficient_per_k == pytest.approx(data.TRUE_COEFFICIENT_PER_K, abs=3e-4)
    assert result.reference_temperature_c == 20.0
    if len(temperatures) == 2:
        assert result.standard_error_per_k is None
    else:
        assert 0 < result.standard_error_per_k < 3e-4


def test_the_entry_is_measured_and_valid(fitted):
    spec = cord_entry(cord_id="acme-16-tested", name="Acme 16 tested", diameter_mm=16.0, fit=fitted,
                      temperature_c=20.0, source="tensile test T-1", mass_kg=0.046, length_m=0.2)
    cord = spec.to_cord()
    assert cord.data_quality == "measured" and cord.force_band is None
    assert spec.sources["loading"].status == "measured" and "T-1" in spec.sources["loading"].source
    assert cord.mass_kg_per_m == pytest.approx(0.23)
    assert (cord.min_elongation, cord.max_elongation) == (0.2, 0.8)
    assert cord.unloading is not None
    assert cord.unloading.force_n(0.5) < cord.loading.force_n(0.5)


def test_csv_with_extension_in_mm_gives_the_same_fit(fitted):
    samples = read_csv(data.csv_text(data.samples(), GAUGE_M), gauge_length_m=GAUGE_M)
    again = fit_test(samples)
    assert again.hysteresis_loss == pytest.approx(fitted.hysteresis_loss, abs=1e-4)


# -- bad data ----------------------------------------------------------------------------------------------
def _error(rows=None, text=None) -> TensileDataError:
    with pytest.raises(TensileDataError) as info:
        if text is not None:
            fit_test(read_csv(text, gauge_length_m=GAUGE_M))
        else:
            fit_test(read_samples(rows, gauge_length_m=GAUGE_M))
    return info.value


def test_non_monotone_extension_within_a_direction_names_the_row():
    rows = data.samples(with_columns=True)
    rows[40]["strain"] = rows[38]["strain"]            # loading of cycle 1 steps back
    error = _error(rows)
    assert (error.row, error.column) == (41, "strain") and "loading of cycle 1" in str(error)


def test_negative_force_nan_and_unknown_column_name_row_and_column():
    rows = data.samples()
    rows[7]["force_n"] = -3.0
    assert (_error(rows).row, _error(rows).column) == (8, "force_n")
    rows = data.samples()
    rows[9]["force_n"] = float("nan")
    assert (_error(rows).row, _error(rows).column) == (10, "force_n")
    text = data.csv_text(data.samples(), GAUGE_M).replace("extension_mm,force_n", "extension_mm,force_kn")
    assert _error(text=text).column == "force_kn"
    text = data.csv_text(data.samples(), GAUGE_M).replace("\n", "\n", 1)
    lines = text.splitlines()
    lines[5] = "1.0,nan"
    assert (_error(text="\n".join(lines)).row, _error(text="\n".join(lines)).column) == (5, "force_n")


def test_too_few_points_and_units_against_the_gauge_length():
    rows = data.samples(cycles=2, points=6)
    error = _error(rows)
    assert error.column == "force_n" and "at least" in str(error)
    # Extension written in metres under an mm header: strain 0.0009 at most, not a shock-cord test.
    lines = ["extension_mm,force_n"] + [f"{r['strain'] * GAUGE_M:.6f},{r['force_n']:.3f}" for r in data.samples()]
    error = _error(text="\n".join(lines))
    assert error.column == "extension_mm" and "gauge length" in str(error)
