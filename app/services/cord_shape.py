"""The HTTP shape of a cord: the flat body of ``POST /api/v1/cords`` and what ``GET /api/v1/cords/{id}`` shows.

The catalogue's file format (:mod:`catalog.schema`) names its curves
``loading`` / ``unloading`` with ``strain`` and ``force_n``; the HTTP form is
flat (``elongation``, ``force_n``, ``unloading_elongation``,
``unloading_force_n`` ...). :func:`cord_spec_from_api_dict` validates a body
into a :class:`~catalog.schema.CordSpec`, naming bad fields in the body's
names; :func:`cord_spec_to_api_dict` and :func:`cord_api_dict` write an entry
back in that form.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from catalog.bounded_cache import BoundedCache
from catalog.loader import Catalog
from catalog.quality import ESTIMATE_FORCE_BAND_SOURCE, force_band
from catalog.schema import (
    FIGURES,
    CordSpec,
    CordSpecError,
    LinearCurveSpec,
    PointsCurveSpec,
)

#: Source recorded for figures of a cord posted without ``sources``.
API_SOURCE = "submitted to POST /api/v1/cords without a stated source"

#: Fields of the flat HTTP form (the contract's plus optional extras).
API_FIELDS = (
    "id", "name", "manufacturer", "diameter_mm",
    "elongation", "force_n", "unloading_elongation", "unloading_force_n",
    "mass_kg_per_m", "min_elongation", "max_elongation", "strain_limit",
    "rated_load_n", "breaking_load_n", "test_load_n",
    "temperature_coefficient_per_k", "reference_temperature_c",
    "notes", "sources",
)
_SCALARS = ("id", "name", "manufacturer", "diameter_mm", "mass_kg_per_m", "min_elongation",
            "max_elongation", "strain_limit", "rated_load_n", "breaking_load_n", "test_load_n",
            "temperature_coefficient_per_k", "reference_temperature_c", "notes")
#: Figure names of the file format that the HTTP form names differently.
_FIGURE_TO_API = {"loading": "force_n", "unloading": "unloading_force_n"}
_API_TO_FIGURE = {"force_n": "loading", "elongation": "loading",
                  "unloading_force_n": "unloading", "unloading_elongation": "unloading"}


def _api_location(loc: tuple) -> tuple:
    """A field path of the file format, renamed to the HTTP form's fields."""
    if not loc:
        return loc
    head, rest = loc[0], loc[1:]
    if head in ("loading", "unloading"):
        prefix = "" if head == "loading" else "unloading_"
        if rest[:1] == ("strain",):
            return (f"{prefix}elongation",) + rest[1:]
        if rest[:1] == ("force_n",):
            return (f"{prefix}force_n",) + rest[1:]
        return (f"{prefix}force_n",) + rest
    if head == "sources" and rest and rest[0] in _FIGURE_TO_API:
        return ("sources", _FIGURE_TO_API[rest[0]]) + rest[1:]
    return loc


def cord_spec_from_api_dict(body: Mapping[str, Any], *, default_source: str = API_SOURCE) -> CordSpec:
    """Validate a ``POST /api/v1/cords`` body into a :class:`CordSpec`.

    Parameters
    ----------
    body : mapping
        ``id``, ``name``, ``diameter_mm``, ``elongation`` [-] and ``force_n``
        [N, one cord, loading] are required; optional: ``unloading_force_n``
        [N] (at ``elongation``, or at its own ``unloading_elongation``),
        ``mass_kg_per_m``, ``min_elongation``, ``max_elongation``,
        ``strain_limit``, ``rated_load_n``, ``breaking_load_n``,
        ``test_load_n``, ``manufacturer``, ``temperature_coefficient_per_k``
        [1/K], ``reference_temperature_c`` [°C], ``notes`` and ``sources``
        (``{field: {"status", "source", "note"}}``, keyed by these field
        names). ``null`` means "not given".
    default_source : str
        Recorded, with status ``user-supplied``, for every figure given
        without a source.

    Returns
    -------
    CordSpec

    Raises
    ------
    CordSpecError
        With ``errors[i]["loc"]`` in the body's field names (``elongation``,
        ``force_n``, ``unloading_force_n`` ...), ready for a 422 problem.
    """
    if not isinstance(body, Mapping):
        raise CordSpecError(None, [((), f"a cord must be a JSON object, got {type(body).__name__}")])
    raw_id = body.get("id") if isinstance(body.get("id"), str) and body.get("id") else None
    problems: list[tuple[tuple, str]] = []
    for key in body:
        if key == "builtin":
            problems.append(((key,), "is set by the service, not by a client: remove it"))
        elif key not in API_FIELDS:
            problems.append(((key,), f"unknown field: remove it or fix its spelling "
                                     f"(allowed: {', '.join(API_FIELDS)})"))

    data: dict[str, Any] = {k: body[k] for k in _SCALARS if body.get(k) is not None}
    loading: dict[str, Any] = {"kind": "points"}
    if body.get("elongation") is not None:
        loading["strain"] = body["elongation"]
    if body.get("force_n") is not None:
        loading["force_n"] = body["force_n"]
    data["loading"] = loading
    if body.get("unloading_force_n") is not None:
        unloading: dict[str, Any] = {"kind": "points", "force_n": body["unloading_force_n"]}
        if body.get("unloading_elongation") is not None:
            unloading["strain"] = body["unloading_elongation"]
        data["unloading"] = unloading
    elif body.get("unloading_elongation") is not None:
        problems.append((("unloading_elongation",), "is given without unloading_force_n: give both or neither"))

    sources_in = body.get("sources")
    sources: dict[str, Any] = {}
    if sources_in is not None:
        if not isinstance(sources_in, Mapping):
            problems.append((("sources",), "must be an object {field: {status, source, note}}"))
        else:
            for key, value in sources_in.items():
                sources[_API_TO_FIGURE.get(key, key)] = value
    present = [name for name in FIGURES if name in data]
    for name in present:
        sources.setdefault(name, {"status": "user-supplied", "source": default_source})
    data["sources"] = sources

    if problems:
        raise CordSpecError(raw_id, problems)
    try:
        return CordSpec.from_dict(data)
    except CordSpecError as exc:
        raise exc.relabelled(_api_location) from None


def cord_spec_to_api_dict(spec: CordSpec, *, builtin: bool | None = None) -> dict[str, Any]:
    """The HTTP form of an entry, as ``GET /api/v1/cords/{id}`` shows it.

    Every field of :data:`API_FIELDS` is present (``None`` where not given);
    ``sources`` is keyed by these field names (``force_n`` covers the loading
    curve, ``unloading_force_n`` the unloading one). A linear curve is given
    by its two end points, which describe the same line.
    ``cord_spec_from_api_dict(cord_spec_to_api_dict(spec))`` validates again.

    Parameters
    ----------
    spec : CordSpec
    builtin : bool, optional
        Adds a ``builtin`` field when given.
    """
    elongation, force = _api_points(spec.loading, spec.loading_curve())
    unloading_elongation = unloading_force = None
    if spec.unloading is not None:
        unloading_elongation, unloading_force = _api_points(spec.unloading, spec.unloading_curve())
        if isinstance(spec.unloading, PointsCurveSpec) and spec.unloading.strain is None:
            unloading_elongation = None
    out: dict[str, Any] = {
        "id": spec.id,
        "name": spec.name,
        "manufacturer": spec.manufacturer,
        "diameter_mm": spec.diameter_mm,
        "elongation": elongation,
        "force_n": force,
        "unloading_elongation": unloading_elongation,
        "unloading_force_n": unloading_force,
    }
    for key in ("mass_kg_per_m", "min_elongation", "max_elongation", "strain_limit", "rated_load_n",
                "breaking_load_n", "test_load_n", "temperature_coefficient_per_k", "reference_temperature_c"):
        out[key] = getattr(spec, key)
    out["notes"] = list(spec.notes)
    out["sources"] = {_FIGURE_TO_API.get(name, name): src.model_dump() for name, src in spec.sources.items()}
    if builtin is not None:
        out["builtin"] = builtin
    return out


def _api_points(curve_spec: PointsCurveSpec | LinearCurveSpec, curve) -> tuple[list[float], list[float]]:
    if isinstance(curve_spec, LinearCurveSpec):
        strain = [curve_spec.strain_min, curve_spec.strain_max]
        return strain, [float(f) for f in curve.force_n(strain)]
    return [float(x) for x in curve.breakpoints], list(curve_spec.force_n)


def cord_api_dict(catalog: Catalog, cord_id: str) -> dict[str, Any]:
    """A catalogue's cord as ``GET /api/v1/cords/{id}`` shows it (see :func:`cord_spec_to_api_dict`), with its
    data quality, why, and (estimated cords) the factors on its force that bracket the real cord's.

    Made once per entry and kept (:data:`_API_FORMS`); each call answers a copy of its own."""
    spec = catalog.spec(cord_id)
    builtin = catalog.get(cord_id).builtin
    key = (id(spec), builtin)
    held = _API_FORMS.get(key)
    if held is None or held[0] is not spec:
        held = (spec, _api_form(spec, builtin))
        _API_FORMS.put(key, held)
    return dict(held[1])


#: The HTTP form of each catalogue entry, by (spec, builtin), with the spec itself (so that its id names no other
#: while kept). A catalogue's specs are validated once and never changed; building each one's curves again for
#: every cord of every listing took most of a GET /api/v1/cords (13 ms for 24 cords).
_API_FORMS: BoundedCache[tuple[int, bool], tuple[CordSpec, dict[str, Any]]] = BoundedCache(4096)


def _api_form(spec: CordSpec, builtin: bool) -> dict[str, Any]:
    out = cord_spec_to_api_dict(spec, builtin=builtin)
    out["data_quality"], out["data_quality_source"] = spec.data_quality()
    band = force_band(out["data_quality"])
    out["force_uncertainty"] = None if band is None else {
        "low_factor": band[0], "high_factor": band[1], "source": ESTIMATE_FORCE_BAND_SOURCE}
    return out
