"""The catalogue's file format: one cord per TOML file, strictly validated.

A catalogue entry is a :class:`CordSpec`: the figures of one cord type
(its force–strain curve, working window, limits, mass, temperature
coefficient) and, for every figure, where it comes from
(:class:`SourceSpec`: ``status`` published / second-hand / derived /
user-supplied, ``source`` and a ``note`` saying how it was derived).
The format is documented in ``docs/catalog.md``; a minimal entry::

    id = "acme-16"
    name = "Acme 16 mm shock cord"
    diameter_mm = 16.0

    [loading]
    strain = [0.2, 0.5, 0.8]
    force_n = [420.0, 650.0, 880.0]

    [sources.diameter_mm]
    status = "published"
    source = "Acme datasheet AC-16, 2024"

    [sources.loading]
    status = "published"
    source = "Acme datasheet AC-16, 2024, fig. 2"

Validation is strict: unknown fields are refused, curves must be sorted and
rising, the working window must lie inside the curve's data (curves are never
extrapolated), the unloading branch must lie below the loading branch, and
every figure given needs a source. :meth:`CordSpec.from_dict` reports every
problem at once in a :class:`CordSpecError` whose message names the cord and
the field, and says what to change. :meth:`CordSpec.to_cord` turns a checked
spec into the runtime :class:`catalog.cord.Cord` the solver uses.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Discriminator, Tag, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from catalog.cord import DEFAULT_MAX_ELONGATION, DEFAULT_MIN_ELONGATION, DEFAULT_STRAIN_LIMIT, Cord
from catalog.curves import RANGE_TOLERANCE, ForceCurve
from catalog.quality import data_quality

__all__ = [
    "STATUSES",
    "FIGURES",
    "PAPER",
    "DEFAULT_SOURCES",
    "MAX_TEMPERATURE_COEFFICIENT_PER_K",
    "SourceSpec",
    "PointsCurveSpec",
    "LinearCurveSpec",
    "CurveSpec",
    "CordSpec",
    "CordSpecError",
]

#: Where a figure comes from. ``published``: printed by its maker, a standard
#: or a paper; ``second-hand``: quoted by someone else, not checked against the
#: original; ``derived``: computed here from other figures (the note says how);
#: ``user-supplied``: given by a user of the service without a stated source; ``measured``: fitted
#: here to a tensile test of the cord (the source names the test).
STATUSES = ("published", "second-hand", "derived", "user-supplied", "measured")
Status = Literal["published", "second-hand", "derived", "user-supplied", "measured"]

#: The figures of a cord: each one given needs an entry in ``sources``.
FIGURES = (
    "diameter_mm",
    "loading",
    "unloading",
    "min_elongation",
    "max_elongation",
    "strain_limit",
    "rated_load_n",
    "breaking_load_n",
    "test_load_n",
    "mass_kg_per_m",
    "temperature_coefficient_per_k",
    "reference_temperature_c",
)

#: The reference paper, cited by the defaults and the built-in entries.
PAPER = ("Novaković & Medar 2013, 'Analysis of a UAV Bungee Cord Launching Device', "
         "Scientific Technical Review 63(3)")

#: Sources of the working-window defaults, filled in when a cord leaves them out.
DEFAULT_SOURCES: dict[str, dict[str, str]] = {
    "min_elongation": {
        "status": "published",
        "source": PAPER + ", 'Dynamic System Description'",
        "note": "default: cord makers recommend working between 20 % and 80 % elongation",
    },
    "max_elongation": {
        "status": "published",
        "source": PAPER + ", 'Dynamic System Description'",
        "note": "default: cord makers recommend working between 20 % and 80 % elongation",
    },
    "strain_limit": {
        "status": "published",
        "source": PAPER + ", 'Dynamic System Description'",
        "note": "default: cord makers do not allow elongation above 100 % of the un-stretched length",
    },
}

#: Largest plausible relative stiffness change per kelvin [1/K]; rubber's
#: entropic stiffening is about 0.0034 /K at room temperature.
MAX_TEMPERATURE_COEFFICIENT_PER_K = 0.05

#: Absolute zero [°C].
_ABSOLUTE_ZERO_C = -273.15
_ID_PATTERN = re.compile(r"[a-z0-9]+(?:-[a-z0-9]+)*")
_MAX_ID_LENGTH = 64
_CONFIG = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
_LINEAR_KEYS = ("force_at_zero_n", "force_per_unit_strain_n", "strain_min", "strain_max")
#: Samples of the common strain range when comparing the two branches.
_BRANCH_SAMPLES = 401


# --------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------
def _dotted(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


_MARKER = re.compile(r"«([^»]+)»")


class CordSpecError(ValueError):
    """A catalogue entry failed validation.

    The message names the cord, where it came from (``origin``, e.g. a file)
    and every bad field with what to change.

    Attributes
    ----------
    cord_id : str or None
        The entry's ``id`` as given (None if it had none).
    origin : str or None
        Where the entry came from, e.g. a file name.
    errors : list of dict
        One ``{"loc": tuple, "field": str, "msg": str}`` per problem; ``loc``
        is the path of the field inside the entry (suitable for an RFC 9457
        ``errors`` list), ``field`` its dotted form.
    """

    def __init__(self, cord_id: str | None, problems: list[tuple[tuple, str]],
                 origin: str | None = None, *, relabel: Callable[[tuple], tuple] | None = None):
        self.cord_id = cord_id
        self.origin = origin
        self._problems = [(tuple(loc), msg) for loc, msg in problems]
        self._relabel = relabel or (lambda loc: loc)
        super().__init__(self._render())

    @property
    def errors(self) -> list[dict[str, Any]]:
        out = []
        for loc, msg in self._problems:
            new = self._relabel(loc)
            out.append({"loc": new, "field": _dotted(new), "msg": self._text(msg)})
        return out

    def _text(self, msg: str) -> str:
        def label(match: re.Match) -> str:
            return _dotted(self._relabel(tuple(match.group(1).split("."))))
        return _MARKER.sub(label, msg)

    def _render(self) -> str:
        who = f"cord '{self.cord_id}'" if self.cord_id else "cord without a valid id"
        where = f" ({self.origin})" if self.origin else ""
        parts = [f"{e['field'] or '(entry)'}: {e['msg']}" for e in self.errors]
        if len(parts) == 1:
            return f"{who}{where}: {parts[0]}"
        return f"{who}{where}: {len(parts)} problems: " + "; ".join(parts)

    def relabelled(self, relabel: Callable[[tuple], tuple], origin: str | None = None) -> "CordSpecError":
        """The same error with field paths renamed (e.g. to an HTTP body's field names)."""
        return CordSpecError(self.cord_id, self._problems, origin or self.origin, relabel=relabel)

    @classmethod
    def from_validation_error(cls, exc: ValidationError, cord_id: str | None,
                              origin: str | None = None) -> "CordSpecError":
        """Translate pydantic's errors into field paths and plain messages."""
        problems: list[tuple[tuple, str]] = []
        for err in exc.errors(include_url=False):
            if err["type"] == "cord_data":
                problems.extend((tuple(p["loc"]), p["msg"]) for p in err["ctx"]["issues"])
                continue
            loc, model = _strip_tags(tuple(err["loc"]))
            problems.append((loc, _pydantic_message(err, loc, model)))
        return cls(cord_id, problems, origin)


def _strip_tags(loc: tuple) -> tuple[tuple, type[BaseModel] | None]:
    """Drop the union tag pydantic puts in curve paths; say which model the path ends in."""
    model: type[BaseModel] | None = CordSpec
    out: list = []
    i = 0
    while i < len(loc):
        part = loc[i]
        out.append(part)
        if part in ("loading", "unloading") and len(out) == 1:
            model = None
            if i + 1 < len(loc) and loc[i + 1] in ("points", "linear"):
                model = PointsCurveSpec if loc[i + 1] == "points" else LinearCurveSpec
                i += 1
        elif out[0] == "sources" and len(out) == 2:
            model = SourceSpec
        i += 1
    return tuple(out), model


def _pydantic_message(err: dict, loc: tuple, model: type[BaseModel] | None) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        known = ", ".join(model.model_fields) if model is not None else ""
        return (f"unknown field: remove it or fix its spelling (allowed here: {known})" if known
                else "unknown field: remove it or fix its spelling")
    if kind == "missing":
        return "is required but missing: add it"
    if kind in ("float_type", "int_type"):
        return f"must be a number, got {err['input']!r}"
    if kind == "finite_number":
        return "must be a finite number (not nan or inf)"
    if kind == "literal_error" and loc[-1:] == ("status",):
        return f"{err['input']!r} is not a status: use one of {', '.join(STATUSES)}"
    return err["msg"][0].lower() + err["msg"][1:]


# --------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------
class SourceSpec(BaseModel):
    """Where one figure comes from.

    Attributes
    ----------
    status : {'published', 'second-hand', 'derived', 'user-supplied'}
        How direct the figure is (see :data:`STATUSES`).
    source : str
        The publication, datasheet or catalogue entry, precisely enough to find it.
    note : str
        How the figure was derived or converted (required when ``derived``).
    """

    model_config = _CONFIG

    status: Status
    source: str
    note: str = ""


class PointsCurveSpec(BaseModel):
    """A tabulated curve of ONE cord, joined by monotone cubics (PCHIP).

    Attributes
    ----------
    kind : 'points'
    strain : list of float or None
        Strains [-] (elongation / un-stretched length), strictly increasing.
        An unloading curve may leave it out to share the loading strains.
    force_n : list of float
        Force of one cord [N] at each strain, strictly increasing.
    """

    model_config = _CONFIG

    kind: Literal["points"] = "points"
    strain: list[float] | None = None
    force_n: list[float]


class LinearCurveSpec(BaseModel):
    """A straight line ``F = force_at_zero_n + force_per_unit_strain_n · ε`` over a stated range.

    Attributes
    ----------
    kind : 'linear'
    force_at_zero_n : float
        Intercept of the line at zero strain [N] (may be negative; the force
        over ``[strain_min, strain_max]`` may not).
    force_per_unit_strain_n : float
        Slope [N per unit strain], > 0.
    strain_min, strain_max : float
        The strain range [-] the line holds over; it is not extrapolated.
    """

    model_config = _CONFIG

    kind: Literal["linear"] = "linear"
    force_at_zero_n: float
    force_per_unit_strain_n: float
    strain_min: float
    strain_max: float


def _curve_kind(value: Any) -> str | None:
    if isinstance(value, Mapping):
        if "kind" in value:
            return value["kind"] if isinstance(value["kind"], str) else None
        return "linear" if any(k in value for k in _LINEAR_KEYS) else "points"
    return getattr(value, "kind", None)


#: A loading or unloading curve: ``kind`` may be left out and is then inferred.
CurveSpec = Annotated[
    Union[Annotated[PointsCurveSpec, Tag("points")], Annotated[LinearCurveSpec, Tag("linear")]],
    Discriminator(
        _curve_kind,
        custom_error_type="curve_kind",
        custom_error_message=("a curve is kind = 'points' (strain, force_n) or kind = 'linear' "
                              "(force_at_zero_n, force_per_unit_strain_n, strain_min, strain_max)"),
    ),
]


class CordSpec(BaseModel):
    """One catalogue entry: the figures of one cord type and their sources.

    Attributes
    ----------
    id : str
        Slug: lower-case letters, digits and single hyphens (``acme-16``).
    name : str
        Human-readable name.
    manufacturer : str
        Maker, or ``""`` for derived entries that describe no product.
    diameter_mm : float
        Nominal diameter [mm].
    loading : PointsCurveSpec or LinearCurveSpec
        Force of one cord [N] against strain [-] while being stretched.
    unloading : PointsCurveSpec or LinearCurveSpec, optional
        The branch while relaxing (the launch runs on it); at or below ``loading``.
    min_elongation, max_elongation : float
        Working window [-]; defaults 0.20 and 0.80 (the paper). Must lie in the curves' data.
    strain_limit : float
        Absolute strain limit [-], at most 1.0 (default 1.0, the paper).
    rated_load_n, breaking_load_n : float, optional
        Working and breaking load of one cord [N].
    test_load_n : float, optional
        A proof/test load of one cord [N] at an unstated stretch: information
        only, never used as a rating.
    mass_kg_per_m : float, optional
        Mass of one metre of un-stretched cord [kg/m].
    temperature_coefficient_per_k : float, optional
        Relative change of force per kelvin [1/K] about ``reference_temperature_c``.
    reference_temperature_c : float, optional
        Temperature the curve holds at [°C]; required with a coefficient.
    sources : dict of str to SourceSpec
        One entry per figure given (see :data:`FIGURES`). Window defaults get
        theirs filled in (:data:`DEFAULT_SOURCES`).
    notes : list of str
        Free remarks (e.g. hysteresis not modelled).
    """

    model_config = _CONFIG

    id: str
    name: str
    manufacturer: str = ""
    diameter_mm: float
    loading: CurveSpec
    unloading: CurveSpec | None = None
    min_elongation: float = DEFAULT_MIN_ELONGATION
    max_elongation: float = DEFAULT_MAX_ELONGATION
    strain_limit: float = DEFAULT_STRAIN_LIMIT
    rated_load_n: float | None = None
    breaking_load_n: float | None = None
    test_load_n: float | None = None
    mass_kg_per_m: float | None = None
    temperature_coefficient_per_k: float | None = None
    reference_temperature_c: float | None = None
    sources: dict[str, SourceSpec] = {}
    notes: list[str] = []

    @model_validator(mode="after")
    def _check(self) -> "CordSpec":
        for name, default in DEFAULT_SOURCES.items():
            if name not in self.model_fields_set and name not in self.sources:
                self.sources[name] = SourceSpec(**default)
        issues = _semantic_issues(self)
        if issues:
            summary = "; ".join(f"{_dotted(loc)}: {msg}" for loc, msg in issues)
            raise PydanticCustomError(
                "cord_data", "cord '{cord_id}': {summary}",
                {"cord_id": self.id, "summary": summary.replace("«", "").replace("»", ""),
                 "issues": [{"loc": list(loc), "msg": msg} for loc, msg in issues]},
            )
        return self

    # -- construction -----------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, origin: str | None = None) -> "CordSpec":
        """Validate one entry given as a mapping (a parsed TOML file or JSON object).

        Parameters
        ----------
        data : mapping
            The entry's fields, in the file format (``loading``, ``sources`` ...).
        origin : str, optional
            Where it came from, for the error message (a file name).

        Returns
        -------
        CordSpec

        Raises
        ------
        CordSpecError
            Listing every problem with the cord id, the field and what to change.
        """
        raw_id = data.get("id") if isinstance(data, Mapping) else None
        raw_id = raw_id if isinstance(raw_id, str) and raw_id else None
        if not isinstance(data, Mapping):
            raise CordSpecError(None, [((), f"an entry must be a table of fields, got {type(data).__name__}")],
                                origin)
        try:
            return cls.model_validate(dict(data))
        except ValidationError as exc:
            raise CordSpecError.from_validation_error(exc, raw_id, origin) from None

    @classmethod
    def from_cord(cls, cord: Cord, *, default_source: SourceSpec | None = None) -> "CordSpec":
        """The entry that :meth:`to_cord` turns back into ``cord``.

        Parameters
        ----------
        cord : catalog.cord.Cord
            Its curves must be PCHIP curves through their break points (what
            :meth:`ForceCurve.from_points` and :meth:`ForceCurve.linear` build).
        default_source : SourceSpec, optional
            Source for figures the cord's ``sources`` leave out; without it
            such a cord is refused.

        Raises
        ------
        CordSpecError
            If the cord lacks sources or its data break the rules.
        ValueError
            If a curve is not representable as points.
        """
        data: dict[str, Any] = {
            "id": cord.id, "name": cord.name, "manufacturer": cord.manufacturer,
            "diameter_mm": cord.diameter_mm, "loading": _points_from_curve(cord.id, "loading", cord.loading),
            "min_elongation": cord.min_elongation, "max_elongation": cord.max_elongation,
            "strain_limit": cord.strain_limit, "rated_load_n": cord.rated_load_n,
            "breaking_load_n": cord.breaking_load_n, "mass_kg_per_m": cord.mass_kg_per_m,
            "temperature_coefficient_per_k": cord.temperature_coefficient_per_k,
        }
        if cord.unloading is not None:
            data["unloading"] = _points_from_curve(cord.id, "unloading", cord.unloading)
        if cord.temperature_coefficient_per_k is not None:
            data["reference_temperature_c"] = cord.reference_temperature_c
        data = {k: v for k, v in data.items() if v is not None}
        sources = {k: dict(v) for k, v in cord.sources.items() if k in data}
        for name in FIGURES:
            if name in data and name not in sources and default_source is not None:
                sources[name] = default_source.model_dump()
        data["sources"] = sources
        return cls.from_dict(data, origin="a runtime Cord")

    # -- use ----------------------------------------------------------------
    def loading_curve(self) -> ForceCurve:
        """The loading branch as a :class:`ForceCurve` [N of one cord against strain]."""
        return _build_curve(self.loading, None)

    def unloading_curve(self) -> ForceCurve | None:
        """The unloading branch as a :class:`ForceCurve`, or None if not given."""
        if self.unloading is None:
            return None
        return _build_curve(self.unloading, _shared_strain(self.loading))

    def figures(self) -> list[str]:
        """Names of the figures this entry gives (each has a source)."""
        return [name for name in FIGURES if getattr(self, name) is not None]

    def to_cord(self, *, builtin: bool = False) -> Cord:
        """The runtime :class:`catalog.cord.Cord` the solver consumes.

        Parameters
        ----------
        builtin : bool
            Mark the cord as part of the built-in catalogue.
        """
        return Cord(
            id=self.id,
            loading=self.loading_curve(),
            name=self.name,
            manufacturer=self.manufacturer,
            diameter_mm=self.diameter_mm,
            unloading=self.unloading_curve(),
            min_elongation=self.min_elongation,
            max_elongation=self.max_elongation,
            strain_limit=self.strain_limit,
            rated_load_n=self.rated_load_n,
            breaking_load_n=self.breaking_load_n,
            mass_kg_per_m=self.mass_kg_per_m,
            temperature_coefficient_per_k=self.temperature_coefficient_per_k,
            reference_temperature_c=(self.reference_temperature_c
                                     if self.reference_temperature_c is not None else 20.0),
            builtin=builtin,
            sources={name: src.model_dump() for name, src in self.sources.items()},
            notes=tuple(self.notes),
            data_quality=self.data_quality()[0],
        )

    def data_quality(self) -> tuple[str, str]:
        """``(quality, why)``: published, measured or estimated, from the loading curve's source."""
        return data_quality(self.sources)

    def to_dict(self) -> dict[str, Any]:
        """Plain data in the file format (``from_dict(spec.to_dict())`` gives the spec back)."""
        return self.model_dump(exclude_none=True)


# --------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------
def _shared_strain(loading: PointsCurveSpec | LinearCurveSpec) -> list[float] | None:
    return loading.strain if isinstance(loading, PointsCurveSpec) else None


def _build_curve(curve: PointsCurveSpec | LinearCurveSpec, shared_strain: list[float] | None) -> ForceCurve:
    if isinstance(curve, LinearCurveSpec):
        return ForceCurve.linear(curve.force_at_zero_n, curve.force_per_unit_strain_n,
                                 curve.strain_min, curve.strain_max)
    strain = curve.strain if curve.strain is not None else shared_strain
    return ForceCurve.from_points(strain, curve.force_n)


def _points_from_curve(cord_id: str, branch: str, curve: ForceCurve) -> dict[str, Any]:
    strain = [float(x) for x in curve.breakpoints]
    force = [float(f) for f in curve.force_n(curve.breakpoints)]
    rebuilt = ForceCurve.from_points(strain, force)
    if not np.allclose(rebuilt.coefficients, curve.coefficients, rtol=1e-10, atol=1e-9):
        raise ValueError(f"cord {cord_id}: the {branch} curve is not the monotone cubic through its "
                         "break points, so it cannot be written as a catalogue entry; build it with "
                         "ForceCurve.from_points or ForceCurve.linear")
    return {"kind": "points", "strain": strain, "force_n": force}


def _semantic_issues(spec: CordSpec) -> list[tuple[tuple, str]]:
    """Every rule a well-typed entry can still break, as (field path, what to change)."""
    issues: list[tuple[tuple, str]] = []

    def bad(loc: tuple, msg: str) -> None:
        issues.append((loc, msg))

    if len(spec.id) > _MAX_ID_LENGTH or not _ID_PATTERN.fullmatch(spec.id):
        bad(("id",), f"{spec.id!r} is not a slug: use lower-case letters, digits and single hyphens "
                     f"(at most {_MAX_ID_LENGTH} characters), e.g. 'acme-16'")
    if not spec.name.strip():
        bad(("name",), "is empty: give a human-readable name, e.g. 'Acme 16 mm shock cord'")

    positives = {
        "diameter_mm": "the nominal diameter in mm",
        "rated_load_n": "the working load of one cord in N",
        "breaking_load_n": "the breaking load of one cord in N",
        "test_load_n": "the test load of one cord in N",
        "mass_kg_per_m": "the mass of one metre of un-stretched cord in kg/m",
    }
    for name, what in positives.items():
        value = getattr(spec, name)
        if value is not None and not value > 0:
            word = "negative" if value < 0 else "zero"
            optional = "" if name == "diameter_mm" else ", or leave it out if unknown"
            bad((name,), f"{value:g} is {word}: give {what} (> 0){optional}")
    if (spec.rated_load_n is not None and spec.breaking_load_n is not None
            and spec.rated_load_n > 0 and spec.rated_load_n > spec.breaking_load_n):
        bad(("rated_load_n",), f"{spec.rated_load_n:g} N exceeds «breaking_load_n» {spec.breaking_load_n:g} N: "
                               "a working load must lie below the breaking load")

    loading = _check_curve(("loading",), spec.loading, None, bad)
    unloading = None
    if spec.unloading is not None:
        unloading = _check_curve(("unloading",), spec.unloading, _shared_strain(spec.loading), bad)

    _check_window(spec, loading, unloading, bad)
    if loading is not None and unloading is not None:
        _check_branches(loading, unloading, bad)
    _check_temperature(spec, bad)
    _check_sources(spec, bad)
    return issues


def _check_curve(prefix: tuple, curve: PointsCurveSpec | LinearCurveSpec,
                 shared_strain: list[float] | None, bad: Callable[[tuple, str], None]) -> ForceCurve | None:
    """Check one branch; return its ForceCurve when it is sound, else None."""
    name = prefix[0]
    if isinstance(curve, LinearCurveSpec):
        ok = True
        if not curve.force_per_unit_strain_n > 0:
            bad(prefix + ("force_per_unit_strain_n",),
                f"{curve.force_per_unit_strain_n:g} N is not positive: the force must rise with strain")
            ok = False
        if curve.strain_min < 0:
            bad(prefix + ("strain_min",), f"{curve.strain_min:g} is negative: strain (elongation / "
                                          "un-stretched length) starts at 0")
            ok = False
        if not curve.strain_min < curve.strain_max:
            bad(prefix + ("strain_max",), f"{curve.strain_max:g} is not above «{name}.strain_min» "
                                          f"{curve.strain_min:g}: state the range the line holds over")
            ok = False
        f_low = curve.force_at_zero_n + curve.force_per_unit_strain_n * curve.strain_min
        if f_low < 0:
            bad(prefix + ("force_at_zero_n",), f"gives {f_low:g} N at strain_min {curve.strain_min:g}: a "
                                               "cord's force must be >= 0 over the stated range")
            ok = False
        if not ok:
            return None
        return ForceCurve.linear(curve.force_at_zero_n, curve.force_per_unit_strain_n,
                                 curve.strain_min, curve.strain_max)

    force = curve.force_n
    if curve.strain is not None:
        strain, strain_label = curve.strain, f"«{name}.strain»"
    elif shared_strain is not None:
        strain, strain_label = shared_strain, "«loading.strain» (shared, as «unloading.strain» is left out)"
    else:
        msg = ("is missing: give the strains [-] (elongation / un-stretched length) of the tabulated forces"
               if name == "loading" else
               "is missing and the loading curve is linear, so there are no strains to share: give it")
        bad(prefix + ("strain",), msg)
        return None

    ok = True
    if len(force) != len(strain):
        bad(prefix + ("force_n",), f"has {len(force)} values but {strain_label} has {len(strain)}: "
                                   "give one force per strain")
        ok = False
    if len(strain) < 2:
        bad(prefix + ("strain",) if curve.strain is not None else prefix + ("force_n",),
            f"has {len(strain)} point(s): a curve needs at least two")
        return None

    for i, eps in enumerate(strain):
        if eps < 0:
            bad(prefix + ("strain",), f"strain[{i}] = {eps:g} is negative: strain (elongation / "
                                      "un-stretched length) starts at 0")
            ok = False
            break
    strain_sorted = True
    for i in range(1, len(strain)):
        if strain[i] == strain[i - 1]:
            bad(prefix + ("strain",), f"duplicate strain {strain[i]:g} at positions {i - 1} and {i}: "
                                      "give each strain once")
            ok = strain_sorted = False
            break
        if strain[i] < strain[i - 1]:
            bad(prefix + ("strain",), f"not sorted: {strain[i]:g} at position {i} follows {strain[i - 1]:g}; "
                                      "list the strains in increasing order (with their forces)")
            ok = strain_sorted = False
            break
    for i, f in enumerate(force):
        if f < 0:
            bad(prefix + ("force_n",), f"force_n[{i}] = {f:g} N is negative: give the tensile force of "
                                       "one cord in N (>= 0)")
            ok = False
            break
    if strain_sorted and len(force) == len(strain):
        for i in range(1, len(force)):
            if not force[i] > force[i - 1]:
                bad(prefix + ("force_n",), f"force must rise strictly with strain: {force[i]:g} N at strain "
                                           f"{strain[i]:g} is not above {force[i - 1]:g} N at strain "
                                           f"{strain[i - 1]:g}; check the order and that it is the force "
                                           "of ONE cord")
                ok = False
                break
    if not ok:
        return None
    return ForceCurve.from_points(strain, force)


def _check_window(spec: CordSpec, loading: ForceCurve | None, unloading: ForceCurve | None,
                  bad: Callable[[tuple, str], None]) -> None:
    lo, hi, limit = spec.min_elongation, spec.max_elongation, spec.strain_limit
    if lo < 0:
        bad(("min_elongation",), f"{lo:g} is negative: a working-window strain is >= 0")
    if not 0 < limit <= 1.0:
        bad(("strain_limit",), f"{limit:g} is outside (0, 1]: cord makers allow at most 100 % elongation "
                               "(the paper); use a value <= 1.0")
    if not lo < hi:
        bad(("min_elongation",), f"{lo:g} is not below «max_elongation» {hi:g}: the working window needs "
                                 "min_elongation < max_elongation")
    elif 0 < limit <= 1.0 and hi > limit:
        bad(("max_elongation",), f"{hi:g} is above «strain_limit» {limit:g}: lower it to <= {limit:g}")
    for label, curve in (("loading", loading), ("unloading", unloading)):
        if curve is None:
            continue
        if 0 <= lo < curve.strain_min - RANGE_TOLERANCE:
            bad(("min_elongation",), f"{lo:g} is below the {label} curve's data, which start at strain "
                                     f"{curve.strain_min:g}: raise it to >= {curve.strain_min:g} or give "
                                     f"data down to {lo:g} (curves are not extrapolated)")
        if hi > curve.strain_max + RANGE_TOLERANCE:
            bad(("max_elongation",), f"{hi:g} is above the {label} curve's data, which end at strain "
                                     f"{curve.strain_max:g}: lower it to <= {curve.strain_max:g} or give "
                                     f"data up to {hi:g} (curves are not extrapolated)")


def _check_branches(loading: ForceCurve, unloading: ForceCurve, bad: Callable[[tuple, str], None]) -> None:
    """The unloading branch must not exceed the loading one anywhere on their common strains."""
    lo = max(loading.strain_min, unloading.strain_min)
    hi = min(loading.strain_max, unloading.strain_max)
    if not hi > lo + RANGE_TOLERANCE:
        bad(("unloading",), f"shares no strain range with the loading curve (loading "
                            f"[{loading.strain_min:g}, {loading.strain_max:g}], unloading "
                            f"[{unloading.strain_min:g}, {unloading.strain_max:g}]): give both over "
                            "the working window")
        return
    grid = np.concatenate([np.linspace(lo, hi, _BRANCH_SAMPLES), loading.breakpoints, unloading.breakpoints])
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    f_load = loading.force_n(grid)
    f_unload = unloading.force_n(grid)
    excess = f_unload - f_load - 1e-9 * np.maximum(1.0, np.abs(f_load))
    worst = int(np.argmax(excess))
    if excess[worst] > 0:
        bad(("unloading", "force_n"), f"lies above the loading curve: {f_unload[worst]:.6g} N against "
                                      f"{f_load[worst]:.6g} N at strain {grid[worst]:.4g}; the unloading "
                                      "(launch) branch must not exceed the loading branch: check the two "
                                      "curves are not swapped")


def _check_temperature(spec: CordSpec, bad: Callable[[tuple, str], None]) -> None:
    coefficient = spec.temperature_coefficient_per_k
    if coefficient is not None:
        if abs(coefficient) > MAX_TEMPERATURE_COEFFICIENT_PER_K:
            bad(("temperature_coefficient_per_k",),
                f"{coefficient:g} per K is implausible (limit ±{MAX_TEMPERATURE_COEFFICIENT_PER_K:g}): give the "
                "relative change of force per kelvin, e.g. 0.0034 for +3.4 % per 10 K, not a percentage")
        if spec.reference_temperature_c is None:
            bad(("reference_temperature_c",), "is missing: a temperature coefficient applies about the "
                                              "temperature the curve was measured at; give it in °C")
    if spec.reference_temperature_c is not None and not spec.reference_temperature_c > _ABSOLUTE_ZERO_C:
        bad(("reference_temperature_c",), f"{spec.reference_temperature_c:g} °C is below absolute zero: "
                                          "give the curve's temperature in °C")


def _check_sources(spec: CordSpec, bad: Callable[[tuple, str], None]) -> None:
    present = spec.figures()
    for name in present:
        if name not in spec.sources:
            bad(("sources", name), f"is missing: «{name}» is given, so say where it comes from: add "
                                   f"«sources.{name}» with status (published | second-hand | derived | "
                                   "user-supplied) and source (e.g. the maker's datasheet)")
    for name, src in spec.sources.items():
        if name not in FIGURES:
            bad(("sources", name), f"names no figure: sources are keyed by {', '.join(FIGURES)}")
            continue
        if name not in present:
            bad(("sources", name), f"is for «{name}», which this cord does not give: remove it or give the figure")
            continue
        if not src.source.strip():
            bad(("sources", name, "source"), "is empty: say where the figure comes from")
        if src.status == "derived" and not src.note.strip():
            bad(("sources", name, "note"), "is empty: a derived figure must say how it was derived")
