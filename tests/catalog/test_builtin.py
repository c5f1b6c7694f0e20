"""The built-in catalogue against the reference paper and cord-data.md.

Published figures (Novaković & Medar 2013, Scientific Technical Review 63(3)):
eq. 25, one Ø18 cord: F [daN] = 0.98·ε[%] + 33 over 20–80 %, i.e.
F [N] = 330 + 980·ε; eq. 26 for b = 8 m: F = 122.4·Δx + 330 N
(122.4 N/m × 8 m = 979.2 N per unit strain, eq. 25's 980 rounded);
eq. 28–29: 4 cords store 4 × 4098 = 16 392 J between Δx = 1.5 and 6.5 m
(the paper prints the upper bound as 6; physics brief, errata).
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import casadi as ca
import numpy as np
import pytest
from numpy.testing import assert_allclose

from catalog import (
    FIGURES,
    STATUSES,
    Catalog,
    CurveRangeError,
    ForceCurve,
    ReadOnlyCatalogError,
    builtin_catalog,
    builtin_specs,
)
from catalog.curves import piecewise_cubic_symbolic

# eq. 25 in SI: 33 daN = 330 N; 0.98 daN per % = 9.8 N per % = 980 N per unit strain.
EQ25_FORCE_AT_ZERO_N = 33 * 10.0
EQ25_FORCE_PER_UNIT_STRAIN_N = 0.98 * 10.0 * 100.0
# eq. 26: q_r^1 = 122.4 N/m for b = 8 m.
EQ26_FORCE_PER_UNIT_STRAIN_N = 122.4 * 8.0
PAPER_CORD_LENGTH_M = 8.0
PAPER_CORD_COUNT = 4

BUILTIN_IDS = [spec.id for spec in builtin_specs()]
DERIVED = [spec for spec in builtin_specs() if spec.id.endswith("-derived")]


def _spec(cord_id: str):
    return next(s for s in builtin_specs() if s.id == cord_id)


# -- the published Ø18 entry ----------------------------------------------------
def test_sandow_18_gives_the_published_forces():
    cord = builtin_catalog().get("sandow-18")
    assert_allclose(cord.loading.force_n([0.20, 0.50, 0.80]), [526.0, 820.0, 1114.0], rtol=1e-12)
    assert cord.diameter_mm == 18.0
    assert cord.builtin is True
    assert cord.sources["loading"]["status"] == "published"
    assert "eq. 25" in cord.sources["loading"]["source"]


def test_sandow_18_is_the_eq_25_line_between_its_points():
    cord = builtin_catalog().get("sandow-18")
    eps = np.linspace(0.2, 0.8, 61)
    assert_allclose(cord.loading.force_n(eps), EQ25_FORCE_AT_ZERO_N + EQ25_FORCE_PER_UNIT_STRAIN_N * eps,
                    rtol=1e-12)


def test_four_8_m_cords_on_the_paper_line_store_16392_j():
    """eq. 28–29 with the corrected bounds Δx = 1.5 … 6.5 m."""
    line = ForceCurve.linear(330.0, EQ26_FORCE_PER_UNIT_STRAIN_N)
    b, n = PAPER_CORD_LENGTH_M, PAPER_CORD_COUNT
    per_cord = b * line.work_per_unit_length_n(1.5 / b, 6.5 / b)
    assert_allclose(per_cord, 4098.0, rtol=1e-12)
    assert_allclose(n * b * line.work_per_unit_length_n(1.5 / b, 6.5 / b), 16392.0, rtol=1e-12)
    # The bound printed in eq. 28 (6 m) does not give 4098 J: the erratum.
    assert abs(b * line.work_per_unit_length_n(1.5 / b, 6.0 / b) - 4098.0) > 500.0


def test_builtin_sandow_18_energy_over_its_window_matches_the_analytic_integral():
    cord = builtin_catalog().get("sandow-18")
    lo, hi = cord.window()
    assert (lo, hi) == (0.2, 0.8)
    b, n = PAPER_CORD_LENGTH_M, PAPER_CORD_COUNT
    # ∫ (F0 + k·ε) dε from lo to hi, by hand.
    analytic = n * b * (EQ25_FORCE_AT_ZERO_N * (hi - lo) + EQ25_FORCE_PER_UNIT_STRAIN_N * (hi**2 - lo**2) / 2)
    assert_allclose(analytic, 15744.0, rtol=1e-12)
    assert_allclose(n * b * cord.loading.work_per_unit_length_n(lo, hi), analytic, rtol=1e-12)
    # cord-data.md: "Ø18 energy between 20 % and 80 % for an 8 m cord ≈ 3.9 kJ".
    assert round(b * cord.loading.work_per_unit_length_n(lo, hi) / 1000.0, 1) == 3.9
    # eq. 26's rounded slope (979.2 instead of 980) changes it by under 0.1 %.
    eq26 = n * b * (330.0 * (hi - lo) + EQ26_FORCE_PER_UNIT_STRAIN_N * (hi**2 - lo**2) / 2)
    assert_allclose(n * b * cord.loading.work_per_unit_length_n(lo, hi), eq26, rtol=1e-3)


def test_builtin_refuses_the_papers_18_75_percent_end_strain():
    """The paper's design runs 18.75 %…81.25 %: outside the data, which are not extrapolated."""
    cord = builtin_catalog().get("sandow-18")
    with pytest.raises(CurveRangeError):
        cord.loading.force_n(1.5 / 8.0)
    with pytest.raises(CurveRangeError):
        cord.loading.work_per_unit_length_n(0.2, 6.5 / 8.0)


# -- every built-in -----------------------------------------------------------------
@pytest.mark.parametrize("cord_id", BUILTIN_IDS)
@pytest.mark.parametrize("extra_slots", [0, 3])
def test_numeric_and_symbolic_curves_agree(cord_id, extra_slots):
    curve = builtin_catalog().get(cord_id).launch_curve()
    slots = curve.segment_count + extra_slots
    eps = ca.SX.sym("eps")
    params = ca.SX.sym("p", len(curve.parameter_vector(slots)))
    f = ca.Function("f", [eps, params], [piecewise_cubic_symbolic(eps, params, slots)])
    grid = np.unique(np.concatenate([np.linspace(curve.strain_min, curve.strain_max, 121), curve.breakpoints]))
    p = curve.parameter_vector(slots)
    symbolic = np.array([float(f(e, p)) for e in grid])
    assert_allclose(symbolic, curve.force_n(grid), rtol=0, atol=1e-9)


@pytest.mark.parametrize("cord_id", BUILTIN_IDS)
def test_builtin_data_span_the_papers_fit_range_only(cord_id):
    cord = builtin_catalog().get(cord_id)
    assert (cord.loading.strain_min, cord.loading.strain_max) == (0.2, 0.8)
    assert cord.window() == (0.2, 0.8)
    assert cord.strain_limit == 1.0
    assert cord.loading.is_increasing()
    for outside in (0.19, 0.81):
        with pytest.raises(CurveRangeError):
            cord.loading.force_n(outside)


@pytest.mark.parametrize("cord_id", BUILTIN_IDS)
def test_builtins_invent_nothing(cord_id):
    """No unloading curve, temperature coefficient or rating is published for any of them."""
    spec = _spec(cord_id)
    cord = builtin_catalog().get(cord_id)
    assert spec.unloading is None and cord.unloading is None
    assert cord.temperature_coefficient_per_k is None and spec.reference_temperature_c is None
    assert cord.rated_load_n is None and cord.breaking_load_n is None


@pytest.mark.parametrize("cord_id", BUILTIN_IDS)
def test_every_builtin_figure_has_a_source_and_status(cord_id):
    spec = _spec(cord_id)
    cord = builtin_catalog().get(cord_id)
    figures = spec.figures()
    assert {"diameter_mm", "loading", "min_elongation", "max_elongation", "strain_limit",
            "mass_kg_per_m"} <= set(figures)
    assert set(spec.sources) == set(figures)
    for name in figures:
        source = spec.sources[name]
        assert source.status in STATUSES and source.status != "user-supplied", name
        assert source.source.strip(), name
        if source.status == "derived":
            assert source.note.strip(), f"{cord_id}: derived {name} must say how"
    assert set(cord.sources) == set(figures)
    # And the files say so explicitly (no filled-in defaults).
    text = resources.files("catalog.data").joinpath(f"{cord_id}.toml").read_text(encoding="utf-8")
    assert set(tomllib.loads(text)["sources"]) == set(figures)
    assert all(name in FIGURES for name in figures)


# -- derived entries ------------------------------------------------------------------
@pytest.mark.parametrize("spec", DERIVED, ids=lambda s: s.id)
def test_area_scaling_matches_the_18_mm_line_at_its_points(spec):
    base = builtin_catalog().get("sandow-18").loading
    cord = builtin_catalog().get(spec.id)
    factor = (spec.diameter_mm / 18.0) ** 2
    strain = np.asarray(spec.loading.strain)
    assert_allclose(strain, [0.2, 0.5, 0.8])
    # Stored rounded to 0.1 N.
    assert_allclose(spec.loading.force_n, factor * base.force_n(strain), rtol=0, atol=0.05 + 1e-9)
    assert_allclose(cord.loading.force_n([0.35, 0.65]), factor * base.force_n([0.35, 0.65]), rtol=0, atol=0.1)
    assert spec.sources["loading"].status == "derived"
    assert "(d / 18 mm)²" in spec.sources["loading"].note


@pytest.mark.parametrize("spec", DERIVED, ids=lambda s: s.id)
def test_derived_mass_is_the_effective_density_estimate(spec):
    if spec.id == "mil-c-5651-1-4in-derived":
        assert spec.mass_kg_per_m == 0.0357
        assert spec.sources["mass_kg_per_m"].status == "second-hand"
        return
    estimate = 1130.0 * math.pi * (spec.diameter_mm / 1000.0) ** 2 / 4.0
    assert spec.mass_kg_per_m == float(f"{estimate:.2g}")
    assert spec.sources["mass_kg_per_m"].status == "derived"


def test_masses_match_cord_data_md():
    """cord-data.md: ≈ 0.089 / 0.13 / 0.29 / 0.36 kg/m for 10 / 12 / 18 / 20 mm (2 significant figures)."""
    masses = {cord.diameter_mm: cord.mass_kg_per_m for cord in builtin_catalog()}
    assert masses[10.0] == 0.089 and masses[12.0] == 0.13 and masses[18.0] == 0.29
    # 1130 × π × (0.02 m)² / 4 = 0.35499997 kg/m rounds to 0.35; cord-data.md rounds it up.
    assert_allclose(masses[20.0], 0.36, atol=0.01 + 1e-12)


def test_metric_and_mil_sizes_are_present():
    ids = builtin_catalog().ids
    for d in (8, 10, 12, 14, 16, 20, 22, 25):
        assert f"shock-cord-{d}mm-derived" in ids
    for size in ("1-4", "5-16", "3-8", "7-16", "1-2", "9-16", "5-8", "3-4", "13-16"):
        assert f"mil-c-5651-{size}in-derived" in ids
    assert_allclose(builtin_catalog().get("mil-c-5651-5-8in-derived").diameter_mm, 5 / 8 * 25.4)
    assert_allclose(builtin_catalog().get("mil-c-5651-13-16in-derived").diameter_mm, 13 / 16 * 25.4)


def test_mil_test_loads_are_second_hand_notes_not_ratings():
    expected_lbf = {"mil-c-5651-5-8in-derived": 750, "mil-c-5651-3-4in-derived": 950,
                    "mil-c-5651-13-16in-derived": 1160}
    for spec in builtin_specs():
        if spec.id in expected_lbf:
            assert_allclose(spec.test_load_n, expected_lbf[spec.id] * 4.4482216152605, atol=0.5)
            assert spec.sources["test_load_n"].status == "second-hand"
            assert "not a rated load" in spec.sources["test_load_n"].note
        else:
            assert spec.test_load_n is None
        assert spec.rated_load_n is None


def test_hysteresis_is_noted_from_20_mm():
    for spec in builtin_specs():
        text = " ".join(spec.notes)
        if spec.diameter_mm >= 20.0:
            assert "Assumption 13" in text and "overstates" in text, spec.id
        elif spec.diameter_mm > 18.0:
            assert "Assumption 13" in text, spec.id
        else:
            assert "overstates" not in text, spec.id


def test_builtin_files_are_named_after_their_ids_and_sorted_by_diameter():
    names = sorted(e.name for e in resources.files("catalog.data").iterdir()
                   if e.name.endswith(".toml"))
    assert names == sorted(f"{i}.toml" for i in BUILTIN_IDS)
    diameters = [spec.diameter_mm for spec in builtin_specs()]
    assert diameters == sorted(diameters)


def test_derived_files_are_what_the_generator_writes():
    from catalog.tools.generate_derived import DATA_DIR, render_all

    rendered = render_all()
    on_disk = {p.name for p in DATA_DIR.glob("*.toml")}
    assert on_disk == set(rendered) | {"sandow-18.toml"}
    for filename, text in rendered.items():
        assert (DATA_DIR / filename).read_text(encoding="utf-8") == text, f"re-run the generator: {filename}"


# -- the shared catalogue -------------------------------------------------------------
def test_builtin_catalog_is_cached_and_read_only():
    catalog = builtin_catalog()
    assert catalog is builtin_catalog()
    assert catalog.read_only
    assert "sandow-18" in catalog and len(catalog) == len(BUILTIN_IDS)
    with pytest.raises(ReadOnlyCatalogError, match="copy"):
        catalog.add(_spec("sandow-18"))
    mutable = catalog.copy()
    assert isinstance(mutable, Catalog) and not mutable.read_only
    assert mutable.ids == catalog.ids
