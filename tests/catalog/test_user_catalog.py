"""User cords from CATAPULT_USER_CORDS, the Catalog class, temperature correction and derating."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from catalog.cord import Cord
from catalog.curves import ForceCurve
from catalog.loader import (
    USER_CORDS_ENV,
    Catalog,
    CatalogFileError,
    DuplicateCordError,
    UnknownCordError,
    builtin_catalog,
    load_catalog,
    load_user_cords,
    read_cord_file,
)
from catalog.schema import CordSpec, CordSpecError, SourceSpec

TWO_CORDS_TOML = textwrap.dedent("""\
    # Two cords from a supplier's datasheet.
    [[cord]]
    id = "acme-16"
    name = "Acme 16 mm shock cord"
    manufacturer = "Acme"
    diameter_mm = 16.0
    mass_kg_per_m = 0.23
    temperature_coefficient_per_k = 0.0034
    reference_temperature_c = 20.0

    [cord.loading]
    strain = [0.2, 0.5, 0.8]
    force_n = [420.0, 650.0, 880.0]

    [cord.unloading]
    force_n = [380.0, 600.0, 860.0]

    [cord.sources.diameter_mm]
    status = "published"
    source = "Acme datasheet AC-16, 2024"

    [cord.sources.loading]
    status = "published"
    source = "Acme datasheet AC-16, 2024, fig. 2"

    [cord.sources.unloading]
    status = "published"
    source = "Acme datasheet AC-16, 2024, fig. 2"

    [cord.sources.mass_kg_per_m]
    status = "published"
    source = "Acme datasheet AC-16, 2024"

    [cord.sources.temperature_coefficient_per_k]
    status = "derived"
    source = "ideal rubber elasticity"
    note = "force proportional to absolute temperature: 1 / 293 K"

    [cord.sources.reference_temperature_c]
    status = "published"
    source = "Acme datasheet AC-16, 2024: curves measured at 20 °C"

    [[cord]]
    id = "acme-line-12"
    name = "Acme 12 mm, linear fit"
    diameter_mm = 12.0

    [cord.loading]
    kind = "linear"
    force_at_zero_n = 190.0
    force_per_unit_strain_n = 560.0
    strain_min = 0.1
    strain_max = 0.9

    [cord.sources.diameter_mm]
    status = "published"
    source = "Acme datasheet AC-12"

    [cord.sources.loading]
    status = "derived"
    source = "Acme datasheet AC-12, table 1"
    note = "least-squares line through the table's 10-90 % points"
""")


def _cord_dict(cord_id: str) -> dict:
    return {
        "id": cord_id, "name": f"{cord_id} cord", "diameter_mm": 10.0,
        "loading": {"strain": [0.2, 0.8], "force_n": [160.0, 340.0]},
        "sources": {"diameter_mm": {"status": "user-supplied", "source": "bench test"},
                    "loading": {"status": "user-supplied", "source": "bench test"}},
    }


@pytest.fixture
def toml_file(tmp_path):
    path = tmp_path / "my-cords.toml"
    path.write_text(TWO_CORDS_TOML, encoding="utf-8")
    return path


@pytest.fixture(autouse=True)
def _no_user_cords(monkeypatch):
    monkeypatch.delenv(USER_CORDS_ENV, raising=False)


# -- the environment variable ------------------------------------------------------
def test_user_toml_named_by_the_environment_variable_loads(monkeypatch, toml_file):
    monkeypatch.setenv(USER_CORDS_ENV, str(toml_file))
    catalog = load_catalog()
    assert catalog.ids[: len(builtin_catalog())] == builtin_catalog().ids
    assert catalog.ids[-2:] == ("acme-16", "acme-line-12")
    acme = catalog.get("acme-16")
    assert acme.builtin is False and acme.launch_branch == "unloading"
    assert_allclose(acme.loading.force_n([0.2, 0.5, 0.8]), [420.0, 650.0, 880.0])
    assert_allclose(acme.unloading.force_n(0.5), 600.0)
    line = catalog.get("acme-line-12")
    assert_allclose(line.loading.force_n(0.5), 190.0 + 560.0 * 0.5)
    assert (line.loading.strain_min, line.loading.strain_max) == (0.1, 0.9)
    assert str(toml_file) in catalog.origin("acme-16")
    assert "acme-16" not in builtin_catalog()      # the shared catalogue is untouched


def test_user_json_list_loads(monkeypatch, tmp_path):
    path = tmp_path / "cords.json"
    path.write_text(json.dumps([_cord_dict("bench-a"), _cord_dict("bench-b")]), encoding="utf-8")
    monkeypatch.setenv(USER_CORDS_ENV, str(path))
    specs = load_user_cords()
    assert [s.id for s in specs] == ["bench-a", "bench-b"]
    assert load_catalog().get("bench-b").mass_kg_per_m is None


def test_json_object_with_cord_list_and_single_cord_files(tmp_path):
    wrapped = tmp_path / "wrapped.json"
    wrapped.write_text(json.dumps({"cord": [_cord_dict("bench-a")]}), encoding="utf-8")
    assert [s.id for s in read_cord_file(wrapped)] == ["bench-a"]
    single = tmp_path / "single.json"
    single.write_text(json.dumps(_cord_dict("bench-c")), encoding="utf-8")
    assert [s.id for s in read_cord_file(single)] == ["bench-c"]
    single_toml = tmp_path / "single.toml"
    single_toml.write_text(textwrap.dedent("""\
        id = "bench-d"
        name = "bench"
        diameter_mm = 10.0
        loading = {strain = [0.2, 0.8], force_n = [160.0, 340.0]}
        sources.diameter_mm = {status = "user-supplied", source = "bench test"}
        sources.loading = {status = "user-supplied", source = "bench test"}
    """), encoding="utf-8")
    assert [s.id for s in read_cord_file(single_toml)] == ["bench-d"]


def test_no_variable_means_only_builtins(monkeypatch):
    assert load_user_cords() == []
    monkeypatch.setenv(USER_CORDS_ENV, "   ")
    assert load_user_cords() == []
    assert load_catalog().ids == builtin_catalog().ids
    assert not load_catalog().read_only


def test_variable_naming_a_missing_file_says_so(monkeypatch, tmp_path):
    monkeypatch.setenv(USER_CORDS_ENV, str(tmp_path / "nope.toml"))
    with pytest.raises(CatalogFileError, match=USER_CORDS_ENV):
        load_catalog()


def test_explicit_path_overrides_and_use_env_false_ignores_the_variable(monkeypatch, toml_file, tmp_path):
    other = tmp_path / "other.json"
    other.write_text(json.dumps([_cord_dict("bench-a")]), encoding="utf-8")
    monkeypatch.setenv(USER_CORDS_ENV, str(toml_file))
    assert "bench-a" in load_catalog(other) and "acme-16" not in load_catalog(other)
    assert load_catalog(use_env=False).ids == builtin_catalog().ids


# -- duplicates ---------------------------------------------------------------------
def test_user_cord_reusing_a_builtin_id_is_refused(monkeypatch, tmp_path):
    path = tmp_path / "clash.json"
    path.write_text(json.dumps([_cord_dict("sandow-18")]), encoding="utf-8")
    monkeypatch.setenv(USER_CORDS_ENV, str(path))
    with pytest.raises(DuplicateCordError) as info:
        load_catalog()
    assert info.value.cord_id == "sandow-18"
    assert "sandow-18" in str(info.value) and "built-in" in str(info.value) and str(path) in str(info.value)


def test_duplicate_id_within_a_file_is_refused(tmp_path):
    path = tmp_path / "twice.json"
    path.write_text(json.dumps([_cord_dict("bench-a"), _cord_dict("bench-b"), _cord_dict("bench-a")]),
                    encoding="utf-8")
    with pytest.raises(DuplicateCordError, match=r"'bench-a'.*cord #3.*cord #1"):
        read_cord_file(path)


def test_catalog_add_conflict_leaves_the_catalog_unchanged():
    catalog = Catalog([CordSpec.from_dict(_cord_dict("bench-a"))])
    with pytest.raises(DuplicateCordError, match="bench-a"):
        catalog.add(CordSpec.from_dict(_cord_dict("bench-a")))
    assert catalog.ids == ("bench-a",)
    assert isinstance(DuplicateCordError("x", "y"), ValueError)


# -- bad files ------------------------------------------------------------------------
def test_bad_cord_in_a_user_file_names_file_cord_and_field(monkeypatch, tmp_path):
    bad = _cord_dict("bench-bad")
    bad["loading"]["force_n"] = [340.0, 160.0]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps([_cord_dict("bench-a"), bad]), encoding="utf-8")
    monkeypatch.setenv(USER_CORDS_ENV, str(path))
    with pytest.raises(CordSpecError) as info:
        load_catalog()
    message = str(info.value)
    assert message.startswith("cord 'bench-bad'")
    assert str(path) in message and "cord #2" in message and "loading.force_n" in message


@pytest.mark.parametrize("filename, text, words", [
    ("broken.toml", "[[cord]\nid = 1", "not valid TOML"),
    ("broken.json", "[{", "not valid JSON"),
    ("cords.yaml", "- id: x", "name it *.toml or *.json"),
    ("extra.toml", "title = 'mine'\n[[cord]]\nid = 'x'", "unknown top-level key(s) title"),
    ("empty.toml", "", "no cords found"),
    ("notlist.json", json.dumps({"cord": {"id": "x"}}), "must be a list"),
])
def test_malformed_files_are_refused(tmp_path, filename, text, words):
    path = tmp_path / filename
    path.write_text(text, encoding="utf-8")
    with pytest.raises(CatalogFileError) as info:
        read_cord_file(path)
    assert words in str(info.value) and str(path) in str(info.value)


# -- the Catalog class -------------------------------------------------------------------
def test_get_unknown_id_lists_the_known_ids():
    catalog = load_catalog(use_env=False)
    with pytest.raises(KeyError) as info:
        catalog.get("sandow-19")
    err = info.value
    assert isinstance(err, UnknownCordError)
    assert str(err).startswith("no cord with id 'sandow-19'")
    assert "sandow-18" in str(err) and "shock-cord-20mm-derived" in str(err)
    assert err.known_ids == catalog.ids


def test_catalog_add_all_ids_and_specs():
    catalog = Catalog()
    assert len(catalog) == 0 and catalog.all() == [] and catalog.ids == ()
    added = catalog.add(CordSpec.from_dict(_cord_dict("bench-a")))
    assert isinstance(added, Cord) and catalog.get("bench-a") is added
    runtime = Cord("bench-b", ForceCurve.from_points([0.2, 0.8], [100.0, 200.0]), name="bench b",
                   diameter_mm=8.0)
    catalog.add(runtime)
    assert catalog.ids == ("bench-a", "bench-b")
    assert [c.id for c in catalog.all()] == ["bench-a", "bench-b"] == [c.id for c in catalog]
    assert "bench-b" in catalog and "bench-z" not in catalog
    assert catalog.spec("bench-a").id == "bench-a"
    # A runtime Cord without sources cannot be shown with sources ...
    with pytest.raises(CordSpecError, match="sources.loading"):
        catalog.spec("bench-b")
    # ... unless a default source is said.
    spec = CordSpec.from_cord(runtime, default_source=SourceSpec(status="user-supplied", source="test"))
    assert spec.loading.force_n == [100.0, 200.0]
    with pytest.raises(TypeError, match="Cord or a CordSpec"):
        catalog.add({"id": "bench-c"})  # type: ignore[arg-type]


# -- temperature correction and ageing derating (Cord.force_scale) ----------------------
def test_temperature_correction_scales_the_force(toml_file):
    """F(T) = F_catalogue · (1 + α·(T − T_ref)); α = 0.0034 /K is rubber's ideal +3.4 % per 10 K."""
    cord = load_catalog(toml_file).get("acme-16")
    assert_allclose(cord.force_scale(20.0), 1.0)
    assert_allclose(cord.force_scale(30.0), 1.034)
    assert_allclose(cord.force_scale(-10.0), 1.0 - 0.0034 * 30.0)
    assert cord.force_scale(None) == 1.0
    assert cord.temperature_note(30.0) is None
    hot = cord.launch_curve().scaled(cord.force_scale(30.0))
    assert_allclose(hot.force_n(0.5), 600.0 * 1.034)
    # Energy scales the same way.
    assert_allclose(hot.work_per_unit_length_n(0.2, 0.8),
                    1.034 * cord.launch_curve().work_per_unit_length_n(0.2, 0.8))


def test_ageing_derating_multiplies_with_temperature(toml_file):
    cord = load_catalog(toml_file).get("acme-16")
    assert_allclose(cord.force_scale(30.0, derating=0.85), 0.85 * 1.034)
    assert_allclose(cord.force_scale(derating=0.9), 0.9)
    for bad in (0.0, -0.1, 1.6):
        with pytest.raises(ValueError, match="acme-16: derating"):
            cord.force_scale(derating=bad)


def test_temperature_with_a_non_positive_result_is_refused(tmp_path):
    data = _cord_dict("cold-cord")
    data.update(temperature_coefficient_per_k=0.02, reference_temperature_c=20.0)
    data["sources"]["temperature_coefficient_per_k"] = {"status": "user-supplied", "source": "test"}
    data["sources"]["reference_temperature_c"] = {"status": "user-supplied", "source": "test"}
    cord = CordSpec.from_dict(data).to_cord()
    with pytest.raises(ValueError, match="cold-cord: temperature -40"):
        cord.force_scale(-40.0)


def test_builtins_have_no_temperature_coefficient_and_say_so():
    cord = builtin_catalog().get("sandow-18")
    assert cord.force_scale(-10.0) == 1.0
    assert_allclose(cord.force_scale(-10.0, derating=0.8), 0.8)
    note = cord.temperature_note(-10.0)
    assert note is not None and "sandow-18" in note and "no stiffness temperature coefficient" in note


def test_the_documented_example_loads(tmp_path):
    doc = (Path(__file__).resolve().parents[2] / "docs" / "catalog.md").read_text(encoding="utf-8")
    example = doc.split("```toml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "my-cords.toml"
    path.write_text(example, encoding="utf-8")
    (spec,) = read_cord_file(path)
    assert spec.id == "acme-16" and spec.min_elongation == 0.25
    assert set(spec.sources) == set(spec.figures())
    cord = spec.to_cord()
    assert cord.window() == (0.25, 0.8) and cord.launch_branch == "unloading"


# -- the package --------------------------------------------------------------------------
def test_package_reexports():
    import catalog

    for name in ("Cord", "ForceCurve", "Catalog", "builtin_catalog", "load_catalog", "CordSpec",
                 "CordSpecError", "DuplicateCordError", "UnknownCordError", "CurveRangeError"):
        assert hasattr(catalog, name), name
    assert catalog.builtin_catalog is builtin_catalog
    assert set(catalog.__all__) <= set(dir(catalog))


def test_catalog_imports_no_web_or_database_code():
    root = Path(__file__).resolve().parents[2]
    code = ("import sys, catalog; catalog.load_catalog(use_env=False); "
            "bad = [m for m in ('fastapi', 'starlette', 'sqlalchemy', 'alembic', 'psycopg', 'app') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
