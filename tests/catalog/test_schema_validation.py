"""Every kind of bad catalogue data is refused with a message naming the cord and the field."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from pydantic import ValidationError

from catalog.curves import ForceCurve
from catalog.loader import builtin_catalog
from catalog.schema import DEFAULT_SOURCES, CordSpec, CordSpecError, LinearCurveSpec, PointsCurveSpec

CORD_ID = "bad-cord"


def src(status: str = "published", source: str = "Acme datasheet AC-16, 2024", note: str = "") -> dict:
    return {"status": status, "source": source, "note": note}


def valid() -> dict:
    """A sound entry in the file format; each case below breaks one thing."""
    return {
        "id": CORD_ID,
        "name": "Acme 16 mm shock cord",
        "manufacturer": "Acme",
        "diameter_mm": 16.0,
        "loading": {"strain": [0.2, 0.5, 0.8], "force_n": [420.0, 650.0, 880.0]},
        "mass_kg_per_m": 0.23,
        "sources": {"diameter_mm": src(), "loading": src(), "mass_kg_per_m": src()},
    }


def with_source(d: dict, *names: str) -> None:
    for name in names:
        d["sources"][name] = src()


def _set(path: str, value):
    def mutate(d: dict) -> None:
        *parents, leaf = path.split(".")
        target = d
        for p in parents:
            target = target.setdefault(p, {})
        target[leaf] = value
        top = path.split(".")[0]
        if top in ("min_elongation", "max_elongation", "strain_limit", "rated_load_n", "breaking_load_n",
                   "temperature_coefficient_per_k", "reference_temperature_c", "unloading") \
                and top not in d["sources"]:
            with_source(d, top)
    return mutate


def _do(*steps):
    def mutate(d: dict) -> None:
        for step in steps:
            step(d)
    return mutate


def _delete(path: str):
    def mutate(d: dict) -> None:
        *parents, leaf = path.split(".")
        target = d
        for p in parents:
            target = target[p]
        del target[leaf]
    return mutate


BAD = [
    # curve points
    ("unsorted strain", _set("loading.strain", [0.5, 0.2, 0.8]), "loading.strain", "not sorted"),
    ("duplicate strain", _set("loading.strain", [0.2, 0.5, 0.5]), "loading.strain", "duplicate"),
    ("force decreasing", _set("loading.force_n", [420.0, 650.0, 600.0]), "loading.force_n", "rise strictly"),
    ("force flat", _set("loading.force_n", [420.0, 650.0, 650.0]), "loading.force_n", "rise strictly"),
    ("negative strain", _set("loading.strain", [-0.1, 0.5, 0.8]), "loading.strain", "negative"),
    ("negative force", _set("loading.force_n", [-1.0, 650.0, 880.0]), "loading.force_n", "negative"),
    ("lengths differ", _set("loading.force_n", [420.0, 650.0]), "loading.force_n", "has 2 values"),
    ("one point", _do(_set("loading.strain", [0.2]), _set("loading.force_n", [420.0])),
     "loading.strain", "at least two"),
    ("strain missing", _delete("loading.strain"), "loading.strain", "missing"),
    ("loading missing", _delete("loading"), "loading", "required"),
    ("curve kind unknown", _set("loading.kind", "spline"), "loading", "kind"),
    # linear definition
    ("linear slope not positive",
     _set("loading", {"force_at_zero_n": 330.0, "force_per_unit_strain_n": -5.0, "strain_min": 0.2,
                      "strain_max": 0.8}), "loading.force_per_unit_strain_n", "not positive"),
    ("linear range inverted",
     _set("loading", {"force_at_zero_n": 330.0, "force_per_unit_strain_n": 980.0, "strain_min": 0.8,
                      "strain_max": 0.2}), "loading.strain_max", "not above"),
    ("linear force negative in range",
     _set("loading", {"force_at_zero_n": -500.0, "force_per_unit_strain_n": 1000.0, "strain_min": 0.2,
                      "strain_max": 0.8}), "loading.force_at_zero_n", ">= 0"),
    ("linear field missing", _set("loading", {"kind": "linear", "force_at_zero_n": 330.0,
                                              "force_per_unit_strain_n": 980.0, "strain_min": 0.2}),
     "loading.strain_max", "required"),
    # unloading branch
    ("unloading lengths differ", _set("unloading", {"force_n": [400.0, 600.0]}), "unloading.force_n",
     "has 2 values"),
    ("unloading above loading at a point", _set("unloading", {"force_n": [430.0, 600.0, 870.0]}),
     "unloading.force_n", "above the loading curve"),
    ("unloading above loading between points",
     _set("unloading", {"strain": [0.2, 0.35, 0.8], "force_n": [400.0, 600.0, 870.0]}),
     "unloading.force_n", "above the loading curve"),
    ("unloading line above loading",
     _set("unloading", {"force_at_zero_n": 300.0, "force_per_unit_strain_n": 800.0, "strain_min": 0.2,
                        "strain_max": 0.8}), "unloading.force_n", "above the loading curve"),
    ("unloading not increasing", _set("unloading", {"force_n": [400.0, 640.0, 630.0]}), "unloading.force_n",
     "rise strictly"),
    ("unloading strain missing with linear loading",
     _do(_set("loading", {"force_at_zero_n": 330.0, "force_per_unit_strain_n": 980.0, "strain_min": 0.2,
                          "strain_max": 0.8}), _set("unloading", {"force_n": [400.0, 600.0, 870.0]})),
     "unloading.strain", "missing"),
    # working window and limit
    ("window below data", _set("min_elongation", 0.1), "min_elongation", "below the loading curve"),
    ("window above data", _set("max_elongation", 0.9), "max_elongation", "above the loading curve"),
    ("window outside unloading data",
     _set("unloading", {"strain": [0.3, 0.8], "force_n": [400.0, 870.0]}), "min_elongation",
     "unloading curve"),
    ("min equals max", _do(_set("min_elongation", 0.5), _set("max_elongation", 0.5)), "min_elongation",
     "not below"),
    ("min above max", _do(_set("min_elongation", 0.7), _set("max_elongation", 0.3)), "min_elongation",
     "not below"),
    ("negative min elongation", _set("min_elongation", -0.1), "min_elongation", "negative"),
    ("strain limit above 1", _set("strain_limit", 1.2), "strain_limit", "at most 100 %"),
    ("max above strain limit", _set("strain_limit", 0.7), "max_elongation", "strain_limit"),
    # other figures
    ("negative mass", _set("mass_kg_per_m", -0.2), "mass_kg_per_m", "negative"),
    ("zero diameter", _set("diameter_mm", 0.0), "diameter_mm", "zero"),
    ("negative rated load", _set("rated_load_n", -100.0), "rated_load_n", "negative"),
    ("rated above breaking", _do(_set("rated_load_n", 2000.0), _set("breaking_load_n", 1500.0)),
     "rated_load_n", "breaking_load_n"),
    ("number as text", _set("diameter_mm", "16"), "diameter_mm", "must be a number"),
    ("bool as number", _set("mass_kg_per_m", True), "mass_kg_per_m", "must be a number"),
    ("nan", _set("mass_kg_per_m", math.nan), "mass_kg_per_m", "finite"),
    ("infinite force", _set("loading.force_n", [420.0, 650.0, math.inf]), "loading.force_n[2]", "finite"),
    ("temperature coefficient in percent", _do(_set("temperature_coefficient_per_k", 0.34),
                                               _set("reference_temperature_c", 20.0)),
     "temperature_coefficient_per_k", "implausible"),
    ("temperature coefficient without reference", _set("temperature_coefficient_per_k", 0.0034),
     "reference_temperature_c", "missing"),
    ("reference below absolute zero", _set("reference_temperature_c", -300.0), "reference_temperature_c",
     "absolute zero"),
    # identity
    ("id not a slug", _set("id", "Acme 16"), "id", "not a slug"),
    ("name empty", _set("name", "  "), "name", "empty"),
    ("name missing", _delete("name"), "name", "required"),
    # unknown fields
    ("unknown top-level field", _set("colour", "red"), "colour", "unknown field"),
    ("unknown curve field", _set("loading.spline", True), "loading.spline", "unknown field"),
    ("unknown source field", _set("sources.loading.url", "https://example.com"), "sources.loading.url",
     "unknown field"),
    # sources
    ("figure without source", _delete("sources.mass_kg_per_m"), "sources.mass_kg_per_m", "missing"),
    ("source for absent figure", _set("sources.rated_load_n", src()), "sources.rated_load_n",
     "does not give"),
    ("source for no figure", _set("sources.colour", src()), "sources.colour", "names no figure"),
    ("unknown status", _set("sources.loading.status", "guessed"), "sources.loading.status", "not a status"),
    ("derived without note", _set("sources.mass_kg_per_m", src("derived")), "sources.mass_kg_per_m.note",
     "how it was derived"),
    ("empty source", _set("sources.loading.source", " "), "sources.loading.source", "empty"),
    ("explicit window without source", _do(lambda d: d.update(max_elongation=0.7)), "sources.max_elongation",
     "missing"),
]


@pytest.mark.parametrize("mutate, field, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_data_is_refused_naming_cord_and_field(mutate, field, words):
    data = valid()
    mutate(data)
    with pytest.raises(CordSpecError) as info:
        CordSpec.from_dict(data, origin="acme.toml")
    err = info.value
    message = str(err)
    cord_named = f"cord '{data['id']}'" if isinstance(data.get("id"), str) else "cord"
    assert message.startswith(cord_named), message
    assert "(acme.toml)" in message
    assert field in [e["field"] for e in err.errors], err.errors
    assert f"{field}: " in message
    text = next(e["msg"] for e in err.errors if e["field"] == field)
    assert words in text, text
    assert "«" not in message and "»" not in message
    assert isinstance(err, ValueError)


def test_valid_entry_passes_and_fills_window_defaults():
    spec = CordSpec.from_dict(valid())
    assert (spec.min_elongation, spec.max_elongation, spec.strain_limit) == (0.2, 0.8, 1.0)
    for name in ("min_elongation", "max_elongation", "strain_limit"):
        assert spec.sources[name].model_dump() == DEFAULT_SOURCES[name]
    assert spec.figures() == ["diameter_mm", "loading", "min_elongation", "max_elongation", "strain_limit",
                              "mass_kg_per_m"]


def test_all_problems_are_reported_at_once():
    data = valid()
    data["loading"]["strain"] = [0.5, 0.2, 0.8]
    data["mass_kg_per_m"] = -1.0
    data["sources"]["rated_load_n"] = src()
    with pytest.raises(CordSpecError) as info:
        CordSpec.from_dict(data)
    fields = {e["field"] for e in info.value.errors}
    assert {"loading.strain", "mass_kg_per_m", "sources.rated_load_n"} <= fields
    assert "3 problems" in str(info.value)


def test_model_validate_alone_also_names_the_cord():
    data = valid()
    data["loading"]["force_n"] = [420.0, 410.0, 880.0]
    with pytest.raises(ValidationError, match=f"cord '{CORD_ID}': loading.force_n"):
        CordSpec.model_validate(data)


def test_entry_that_is_not_a_table_is_refused():
    with pytest.raises(CordSpecError, match="table of fields"):
        CordSpec.from_dict(["not", "a", "cord"])  # type: ignore[arg-type]


def test_linear_definition_builds_the_linear_curve():
    data = valid()
    data["loading"] = {"force_at_zero_n": 330.0, "force_per_unit_strain_n": 980.0,
                       "strain_min": 0.2, "strain_max": 0.8}
    spec = CordSpec.from_dict(data)
    assert isinstance(spec.loading, LinearCurveSpec)
    cord = spec.to_cord()
    expected = ForceCurve.linear(330.0, 980.0, 0.2, 0.8)
    eps = np.linspace(0.2, 0.8, 13)
    assert_allclose(cord.loading.force_n(eps), expected.force_n(eps), rtol=1e-14)
    assert (cord.loading.strain_min, cord.loading.strain_max) == (0.2, 0.8)


def test_unloading_may_share_the_loading_strains():
    data = valid()
    data["unloading"] = {"force_n": [380.0, 600.0, 880.0]}   # meets the loading branch at 80 %
    data["sources"]["unloading"] = src()
    spec = CordSpec.from_dict(data)
    assert isinstance(spec.unloading, PointsCurveSpec) and spec.unloading.strain is None
    cord = spec.to_cord()
    assert cord.launch_branch == "unloading"
    assert_allclose(cord.unloading.force_n([0.2, 0.5, 0.8]), [380.0, 600.0, 880.0])
    assert_allclose(cord.launch_curve().force_n(0.5), 600.0)


def test_to_cord_carries_every_field_and_source():
    data = valid()
    data.update(rated_load_n=900.0, breaking_load_n=4000.0, temperature_coefficient_per_k=0.0034,
                reference_temperature_c=23.0, strain_limit=0.95)
    with_source(data, "rated_load_n", "breaking_load_n", "temperature_coefficient_per_k",
                "reference_temperature_c", "strain_limit")
    cord = CordSpec.from_dict(data).to_cord(builtin=False)
    assert (cord.id, cord.name, cord.manufacturer, cord.diameter_mm) == (CORD_ID, "Acme 16 mm shock cord",
                                                                         "Acme", 16.0)
    assert (cord.rated_load_n, cord.breaking_load_n, cord.mass_kg_per_m) == (900.0, 4000.0, 0.23)
    assert (cord.temperature_coefficient_per_k, cord.reference_temperature_c) == (0.0034, 23.0)
    assert cord.strain_limit == 0.95 and cord.builtin is False
    assert cord.sources["rated_load_n"] == src()
    assert set(cord.sources) == set(CordSpec.from_dict(data).figures())


def test_file_format_round_trip():
    data = valid()
    data["unloading"] = {"strain": [0.2, 0.8], "force_n": [400.0, 870.0]}
    data["sources"]["unloading"] = src("derived", note="digitised from fig. 2")
    spec = CordSpec.from_dict(data)
    assert CordSpec.from_dict(spec.to_dict()) == spec


def test_from_cord_inverts_to_cord():
    cord = builtin_catalog().get("sandow-18")
    spec = CordSpec.from_cord(cord)
    assert spec.loading.strain == [0.2, 0.5, 0.8]
    assert_allclose(spec.loading.force_n, [526.0, 820.0, 1114.0], rtol=1e-12)
    assert spec.sources["loading"].status == "published"


def test_from_cord_refuses_a_curve_it_cannot_write():
    curve = ForceCurve(np.array([0.2, 0.8]), np.array([[500.0, 100.0, 2000.0, 0.0]]))
    cord = builtin_catalog().get("sandow-18")
    from dataclasses import replace
    with pytest.raises(ValueError, match="cannot be written"):
        CordSpec.from_cord(replace(cord, loading=curve))


def test_defaults_do_not_leak_between_entries():
    a = CordSpec.from_dict(valid())
    b = CordSpec.from_dict(valid())
    assert a.sources is not b.sources and a.notes is not b.notes
    a.sources.pop("mass_kg_per_m")
    assert "mass_kg_per_m" in b.sources
    assert copy.deepcopy(valid()) == valid()
