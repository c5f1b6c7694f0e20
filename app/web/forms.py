"""The design request as a form: one list of fields for the form, its errors and the report's input table.

A field is named by its dotted path in :class:`~app.schemas.designs.DesignRequest`
(``rail.stroke_m``); the form's inputs carry that name, so a validation error
(``field`` of a problem entry) lands next to its input. Unit, help text and
default come from the schema; the form is prefilled with the paper's case
(:data:`~app.schemas.examples.DESIGN_EXAMPLE`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from app.schemas.designs import DesignRequest, Requirements, Search
from app.schemas.examples import DESIGN_EXAMPLE
from app.schemas.inputs import ConstantThrust, Cradle, DesignUav, Environment, LinearThrust, RailGeometry
from solver.sizing.problem import Objective

CORD_IDS = "search.cord_ids"
CORD_SCOPE = "cord_scope"           # "all" (the whole catalogue) or "chosen" (search.cord_ids); not a schema field
THRUST_KIND = "uav.thrust.kind"
#: The fields each thrust model takes (the others are dropped from the request).
THRUST_FIELDS = {"none": (), "constant": ("uav.thrust.thrust_n",),
                 "linear": ("uav.thrust.static_thrust_n", "uav.thrust.zero_thrust_speed_m_s")}

OBJECTIVE_LABELS = {Objective.MIN_PEAK_ACCELERATION: "least peak acceleration",
                    Objective.MIN_CORD_COUNT: "fewest cords",
                    Objective.MIN_STORED_ENERGY: "least stored energy",
                    Objective.MIN_CORD_MASS: "least cord mass"}


@dataclass(frozen=True)
class FormField:
    """One input: ``path`` in the request (also the input's name), described by ``model.<attr>``."""

    path: str
    label: str
    model: type[BaseModel]
    attr: str = ""
    kind: str = "number"                            # number | text | select | cords
    options: tuple[tuple[str, str], ...] = ()       # (value, label) of a select
    blank: str = ""                                 # what an empty input means ("" = required)

    @property
    def _info(self):
        return self.model.model_fields[self.attr or self.path.rsplit(".", 1)[-1]]

    @property
    def unit(self) -> str | None:
        unit = (self._info.json_schema_extra or {}).get("x-unit")
        return None if unit == "-" else unit

    @property
    def help(self) -> str:
        text = self._info.description or ""
        return text.removesuffix(f" [{self.unit}]") if self.unit else text.removesuffix(" [-]")

    @property
    def default(self) -> Any:
        default = self._info.default
        return None if default is PydanticUndefined else default

    @property
    def input_id(self) -> str:
        return "f-" + self.path.replace(".", "-")

    def parse(self, text: str) -> Any:
        """The JSON value the API would be sent: a number, a boolean or the text (the schema judges it)."""
        if self.kind == "number":
            return _number(text)
        if self.options == YES_NO:
            return {"true": True, "false": False}.get(text, text)
        return text


def _number(text: str) -> Any:
    for parse in (int, float):
        try:
            return parse(text)
        except ValueError:
            pass
    return text                 # not a number: left for the schema to refuse, at its field


YES_NO = (("true", "yes"), ("false", "no"))

GROUPS: tuple[tuple[str, tuple[FormField, ...]], ...] = (
    ("Case", (FormField("name", "Name", DesignRequest, kind="text", blank="no label"),)),
    ("UAV", (
        FormField("uav.mass_kg", "UAV mass", DesignUav),
        FormField("uav.stall_speed_m_s", "Stall speed", DesignUav),
        FormField(THRUST_KIND, "Thrust model", DesignUav, attr="thrust", kind="select",
                  options=(("none", "no thrust"), ("constant", "constant"), ("linear", "falling linearly with speed"))),
        FormField("uav.thrust.thrust_n", "Thrust (constant)", ConstantThrust),
        FormField("uav.thrust.static_thrust_n", "Static thrust (linear)", LinearThrust),
        FormField("uav.thrust.zero_thrust_speed_m_s", "Zero-thrust speed (linear)", LinearThrust),
    )),
    ("Aerodynamics and air", (
        FormField("uav.wing_area_m2", "Wing area", DesignUav),
        FormField("uav.drag_coefficient", "Drag coefficient Cx", DesignUav),
        FormField("uav.lift_coefficient", "Lift coefficient Cz", DesignUav),
        FormField("environment.air_density_kg_m3", "Air density", Environment),
        FormField("environment.temperature_c", "Temperature", Environment, blank="not given"),
    )),
    ("Cradle", (
        FormField("cradle.mass_kg", "Cradle mass", Cradle),
        FormField("cradle.friction_coefficient", "Friction coefficient μ", Cradle),
    )),
    ("Rail", (
        FormField("rail.stroke_m", "Stroke L", RailGeometry),
        FormField("rail.elevation_deg", "Elevation α", RailGeometry),
        FormField("rail.cord_path_length_m", "Cord path P0", RailGeometry),
        FormField("rail.roller_travel_m", "Roller travel", RailGeometry),
    )),
    ("Cords", (
        FormField(CORD_IDS, "Cords to choose from", Search, kind="cords", blank="whole catalogue (estimated cords only if allowed)"),
        FormField("search.cord_length_m", "Fixed cord length b", Search, blank="free (chosen by the optimiser)"),
        FormField("search.max_cords", "Most cords", Search),
        FormField("search.include_cord_mass", "Accelerate cord mass", Search, kind="select", options=YES_NO),
        FormField("search.derating", "Force derating", Search),
        FormField("search.allow_estimated_cords", "Search estimated cords", Search, kind="select", options=YES_NO),
    )),
    ("Objective", (
        FormField("search.objective", "Objective", Search, kind="select",
                  options=tuple((o.value, label) for o, label in OBJECTIVE_LABELS.items())),
        FormField("search.alternatives", "Alternatives", Search),
    )),
    ("Requirements", (
        FormField("requirements.speed_margin", "Speed margin over stall", Requirements),
        FormField("requirements.max_acceleration_g", "Acceleration limit", Requirements),
        FormField("requirements.min_elongation", "Least elongation (rail end)", Requirements),
        FormField("requirements.max_elongation", "Most elongation (locked start)", Requirements),
    )),
)
FIELDS = {f.path: f for _, fields in GROUPS for f in fields}


def lookup(document: Mapping[str, Any], path: str) -> Any:
    """The value at a dotted path of a (request) document; ``None`` where absent."""
    if path == THRUST_KIND:
        thrust = (document.get("uav") or {}).get("thrust")
        return thrust["kind"] if thrust else "none"
    value: Any = document
    for part in path.split("."):
        if not isinstance(value, Mapping) or part not in value:
            return None
        value = value[part]
    return value


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"{value:.12g}"
    return str(getattr(value, "value", value))           # an enum member: its value


def initial_values() -> dict[str, Any]:
    """The form prefilled with the paper's case; the schema's defaults elsewhere."""
    values = {}
    for path, field in FIELDS.items():
        given = lookup(DESIGN_EXAMPLE, path)
        values[path] = _text(given if given is not None else field.default)
    values[CORD_IDS] = list(lookup(DESIGN_EXAMPLE, CORD_IDS) or [])
    values[CORD_SCOPE] = "chosen" if values[CORD_IDS] else "all"
    return values


def submitted_values(form: Mapping[str, Any]) -> dict[str, Any]:
    """What the browser sent, as the form shows it again (``form``: Starlette's FormData)."""
    values = {path: str(form.get(path, "")).strip() for path in FIELDS}
    values[CORD_IDS] = [str(v) for v in form.getlist(CORD_IDS)]
    values[CORD_SCOPE] = "chosen" if form.get(CORD_SCOPE) == "chosen" else "all"
    return values


def request_body(values: Mapping[str, Any]) -> dict[str, Any]:
    """The form's values as a ``POST /api/v1/designs`` body: empty inputs omitted (the schema's default or a
    "Field required" error), only the chosen thrust model's fields, cord ids only when chosen."""
    thrust_kind = values.get(THRUST_KIND) or "none"
    dropped = {THRUST_KIND, CORD_IDS} | {p for kind, paths in THRUST_FIELDS.items() if kind != thrust_kind
                                         for p in paths}
    body: dict[str, Any] = {}
    for path, field in FIELDS.items():
        if path not in dropped and values.get(path, "") != "":
            _put(body, path, field.parse(values[path]))
    if thrust_kind != "none":
        _put(body, THRUST_KIND, thrust_kind)
    if values.get(CORD_SCOPE) == "chosen":
        _put(body, CORD_IDS, list(values.get(CORD_IDS, [])))
    return body


def _put(body: dict[str, Any], path: str, value: Any) -> None:
    *parents, leaf = path.split(".")
    for part in parents:
        body = body.setdefault(part, {})
    body[leaf] = value


def errors_by_field(entries: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Problem ``errors`` entries by the form field they belong to (``""``: none of them)."""
    out: dict[str, list[str]] = {}
    for entry in entries:
        out.setdefault(_form_field(str(entry.get("field", ""))), []).append(str(entry.get("reason", "invalid")))
    return out


def _form_field(error_field: str) -> str:
    """``uav.thrust.constant.thrust_n`` → ``uav.thrust.thrust_n``; ``search.cord_ids.1`` → ``search.cord_ids``."""
    parts = [p for i, p in enumerate(error_field.split("."))
             if not (i > 0 and error_field.split(".")[i - 1] == "thrust" and p in THRUST_FIELDS)]
    while parts:
        path = ".".join(parts)
        for candidate in (path, f"{path}.kind"):
            if candidate in FIELDS:
                return candidate
        parts.pop()
    return ""
