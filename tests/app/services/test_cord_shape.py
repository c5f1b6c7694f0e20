"""The HTTP shape of a cord: bodies validated into catalogue entries, entries written back, errors named by field."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from app.services.cord_shape import cord_api_dict, cord_spec_from_api_dict, cord_spec_to_api_dict
from catalog.loader import Catalog, builtin_catalog, load_catalog
from catalog.schema import CordSpec, CordSpecError
from tests.catalog.test_schema_validation import src, valid
from tests.catalog.test_user_catalog import TWO_CORDS_TOML


@pytest.fixture
def toml_file(tmp_path):
    path = tmp_path / "my-cords.toml"
    path.write_text(TWO_CORDS_TOML, encoding="utf-8")
    return path


def test_the_cord_shape_is_the_web_layers():
    import catalog
    from app.services import cord_shape, cords

    for name in ("cord_spec_from_api_dict", "cord_spec_to_api_dict", "cord_api_dict"):
        assert hasattr(cord_shape, name), name
        assert not hasattr(catalog, name), name
    assert cords.cord_spec_from_api_dict is cord_shape.cord_spec_from_api_dict


# -- the HTTP form ------------------------------------------------------------------
CONTRACT_BODY = {"id": "acme-16", "name": "Acme 16 mm shock cord", "diameter_mm": 16,
                 "elongation": [0.2, 0.5, 0.8], "force_n": [420, 650, 880],
                 "mass_kg_per_m": 0.23, "min_elongation": 0.2, "max_elongation": 0.8,
                 "rated_load_n": 1500}


def test_api_body_of_the_contract_is_accepted():
    spec = cord_spec_from_api_dict(CONTRACT_BODY)
    assert spec.id == "acme-16"
    assert spec.loading.strain == [0.2, 0.5, 0.8] and spec.loading.force_n == [420.0, 650.0, 880.0]
    for name in ("diameter_mm", "loading", "mass_kg_per_m", "min_elongation", "max_elongation", "rated_load_n"):
        assert spec.sources[name].status == "user-supplied", name
    assert spec.sources["strain_limit"].status == "published"   # the default's source
    assert spec.to_cord().rated_load_n == 1500.0


def test_api_body_with_unloading_and_sources():
    body = dict(CONTRACT_BODY, unloading_force_n=[380, 600, 860],
                sources={"force_n": src(), "unloading_force_n": src("derived", note="10 % below loading")})
    spec = cord_spec_from_api_dict(body)
    assert spec.sources["loading"].status == "published"
    assert spec.sources["unloading"].status == "derived"
    assert spec.to_cord().launch_branch == "unloading"


@pytest.mark.parametrize("change, field, words", [
    ({"elongation": [0.5, 0.2, 0.8]}, "elongation", "not sorted"),
    ({"force_n": [420, 650]}, "force_n", "has 2 values but elongation has 3"),
    ({"unloading_force_n": [430, 600, 870]}, "unloading_force_n", "above the loading curve"),
    ({"unloading_force_n": [400, 600]}, "unloading_force_n", "but elongation"),
    ({"unloading_elongation": [0.2, 0.8]}, "unloading_elongation", "without unloading_force_n"),
    ({"elongation": None}, "elongation", "missing"),
    ({"force_n": None}, "force_n", "required"),
    ({"colour": "red"}, "colour", "unknown field"),
    ({"builtin": True}, "builtin", "set by the service"),
    ({"max_elongation": 0.9}, "max_elongation", "above the loading curve"),
    ({"sources": {"force_n": {"status": "guessed", "source": "x"}}}, "sources.force_n.status", "not a status"),
    ({"mass_kg_per_m": -1}, "mass_kg_per_m", "negative"),
])
def test_api_errors_use_the_body_field_names(change, field, words):
    body = dict(CONTRACT_BODY, **change)
    with pytest.raises(CordSpecError) as info:
        cord_spec_from_api_dict(body)
    err = info.value
    assert str(err).startswith("cord 'acme-16'")
    match = [e for e in err.errors if e["field"] == field]
    assert match, err.errors
    assert words in match[0]["msg"], match[0]["msg"]
    assert all(not e["field"].startswith(("loading", "unloading.")) for e in err.errors)


def test_api_dict_round_trip():
    body = dict(CONTRACT_BODY, unloading_force_n=[380, 600, 860], manufacturer="Acme")
    spec = cord_spec_from_api_dict(body)
    out = cord_spec_to_api_dict(spec)
    for key, value in body.items():
        assert out[key] == value, key
    assert out["unloading_elongation"] is None
    assert set(out["sources"]) >= {"force_n", "unloading_force_n", "diameter_mm"}
    assert cord_spec_from_api_dict(out) == spec


def test_api_dict_of_a_linear_entry_gives_its_end_points():
    data = valid()
    data["loading"] = {"force_at_zero_n": 330.0, "force_per_unit_strain_n": 980.0,
                       "strain_min": 0.2, "strain_max": 0.8}
    out = cord_spec_to_api_dict(CordSpec.from_dict(data))
    assert out["elongation"] == [0.2, 0.8]
    assert_allclose(out["force_n"], [526.0, 1114.0], rtol=1e-12)
    again = cord_spec_from_api_dict(out).to_cord()
    assert_allclose(again.loading.force_n(0.5), 820.0, rtol=1e-12)


def test_builtin_api_dict_shows_the_contract_fields_and_sources():
    body = cord_api_dict(builtin_catalog(), "sandow-18")
    for key in ("id", "name", "diameter_mm", "elongation", "force_n", "unloading_force_n",
                "mass_kg_per_m", "min_elongation", "max_elongation", "rated_load_n", "sources"):
        assert key in body
    assert body["elongation"] == [0.2, 0.5, 0.8]
    assert body["force_n"] == [526.0, 820.0, 1114.0]
    assert body["unloading_force_n"] is None and body["rated_load_n"] is None
    assert body["builtin"] is True
    assert body["sources"]["force_n"]["status"] == "published"
    assert body["sources"]["mass_kg_per_m"]["status"] == "derived"


def test_api_dict_of_a_user_cord(toml_file):
    catalog = load_catalog(toml_file)
    body = cord_api_dict(catalog, "acme-16")
    assert body["builtin"] is False
    assert body["unloading_force_n"] == [380.0, 600.0, 860.0] and body["unloading_elongation"] is None
    assert body["sources"]["unloading_force_n"]["status"] == "published"
    assert body["temperature_coefficient_per_k"] == 0.0034


def test_an_entrys_http_form_is_made_once_per_spec_and_each_caller_gets_its_own_copy():
    """The form is kept per spec: a second listing answers the same figures in a dict of its own, and another
    spec under the same id (a cord deleted and added again with other figures) shows its own."""
    first = cord_spec_from_api_dict(CONTRACT_BODY)
    again = cord_spec_from_api_dict({**CONTRACT_BODY, "force_n": [400, 640, 900]})
    one, other = Catalog([first]), Catalog([again])
    answered = cord_api_dict(one, "acme-16")
    answered["origin"] = "changed by its caller"
    second = cord_api_dict(one, "acme-16")
    assert "origin" not in second and second == cord_api_dict(one, "acme-16")
    assert second["force_n"] == [420, 650, 880]
    assert cord_api_dict(other, "acme-16")["force_n"] == [400, 640, 900]
    assert cord_api_dict(builtin_catalog(), "sandow-18")["builtin"] is True
