"""What the pages show, shaped from a stored case: labels and units beside the stored figures, nothing computed anew
except sums of stored terms (the energy balance totals), which are labelled as such."""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any

from catalog.cord import Cord
from catalog.loader import Catalog

from app.web.forms import CORD_IDS, FIELDS, GROUPS, OBJECTIVE_LABELS, THRUST_FIELDS, THRUST_KIND, lookup
from app.core.errors import Problem
from app.services.drawn_plots import content_key
from app.web.plots import OperatingSpan, cord_force_svg

CONSTRAINT_LABELS = {
    "exit_speed": "Exit speed ≥ required speed",
    "peak_acceleration": "Peak acceleration ≤ limit",
    "end_elongation": "Elongation at the rail end ≥ window minimum",
    "start_elongation": "Elongation at the locked start ≤ window maximum",
    "roller_travel": "Roller setting ≤ roller travel",
    "rated_load": "Largest cord force ≤ rated load",
}

#: Energy balance: (field, label, side). Supplied = spent (+ residual).
ENERGY_TERMS = (
    ("cord_work_j", "Cord work (released over the stroke)", "supplied"),
    ("thrust_work_j", "Thrust work", "supplied"),
    ("gravity_work_j", "Work against gravity (m·g·L·sin α)", "spent"),
    ("friction_work_j", "Work against friction", "spent"),
    ("drag_work_j", "Work against drag", "spent"),
    ("kinetic_energy_j", "Kinetic energy of UAV and cradle at the rail end", "spent"),
    ("cord_kinetic_energy_j", "Kinetic energy of the moving cords", "spent"),
)

#: Unit suffixes of field names, longest first (``stroke_needed_at_acceleration_limit_m`` → m).
UNIT_SUFFIXES = (("_kg_per_m", "kg/m"), ("_m_s", "m/s"), ("_m2", "m²"), ("_mm", "mm"), ("_ms", "ms"),
                 ("_kg", "kg"), ("_deg", "deg"), ("_m", "m"), ("_g", "g"), ("_n", "N"), ("_j", "J"), ("_s", "s"))


def named_quantity(key: str) -> tuple[str, str]:
    """``fastest_allowed_exit_speed_m_s`` → (``fastest allowed exit speed``, ``m/s``)."""
    for suffix, unit in UNIT_SUFFIXES:
        if key.endswith(suffix):
            return key.removesuffix(suffix).replace("_", " "), unit
    return key.replace("_", " "), ""


@dataclass(frozen=True)
class InputRow:
    label: str
    value: str
    unit: str | None
    blank: bool = False                 # no value: ``value`` says what that means


def input_rows(request: dict[str, Any]) -> list[tuple[str, list[InputRow]]]:
    """The stored request (defaults filled) under the form's groups and labels; unused thrust fields left out."""
    kind = lookup(request, THRUST_KIND)
    unused = {p for k, paths in THRUST_FIELDS.items() if k != kind for p in paths}
    groups = []
    for title, fields in GROUPS:
        rows = [InputRow(f.label, _shown(f, value), f.unit, value is None)
                for f in fields if f.path not in unused for value in [lookup(request, f.path)]]
        groups.append((title, rows))
    return groups


def _shown(field, value: Any) -> str:
    if value is None:
        return field.blank or "—"
    if field.path == CORD_IDS:
        return ", ".join(value)
    if field.options:
        return dict(field.options).get(str(value).lower() if isinstance(value, bool) else str(value), str(value))
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def energy_rows(energy: dict[str, Any]) -> dict[str, Any]:
    rows = [{"key": key, "label": label, "side": side, "value": energy.get(key, 0.0)}
            for key, label, side in ENERGY_TERMS if key in energy]
    supplied = sum(r["value"] for r in rows if r["side"] == "supplied")
    spent = sum(r["value"] for r in rows if r["side"] == "spent")
    return {"rows": rows, "supplied": supplied, "spent": spent, "relative_residual": energy["relative_residual"]}


def objective_label(objective: str) -> str:
    return next((label for o, label in OBJECTIVE_LABELS.items() if o.value == objective), objective)


def case_cord(catalog: Catalog, case: dict[str, Any]) -> Cord | None:
    """The chosen design's cord from today's catalogue (``None``: no design, or the cord has gone)."""
    design = case.get("design")
    if not design or design["cord_id"] not in catalog:
        return None
    return catalog.get(design["cord_id"])


def operating_span(case: dict[str, Any], cord: Cord) -> OperatingSpan:
    """The stored figures the force–elongation plot marks; the window from the elongation constraints."""
    design, performance, request = case["design"], case["performance"], case["request"]
    limits = {m["name"]: m["limit"] for m in case["margins"]}
    window = cord.window(request["requirements"]["min_elongation"], request["requirements"]["max_elongation"])
    count = design["count"]
    return OperatingSpan(
        count=count, start_elongation=performance["start_elongation"], end_elongation=performance["end_elongation"],
        start_force_n=performance["max_cord_force_n"], end_force_n=design["preload_force_n"] / count,
        window=(limits.get("end_elongation", window[0]), limits.get("start_elongation", window[1])),
        force_scale=cord.force_scale(request["environment"].get("temperature_c"), request["search"]["derating"]))


def case_cord_drawing(catalog: Catalog, case: dict[str, Any]) -> tuple[Hashable, Callable[[], bytes]]:
    """The force–elongation plot of a stored case's cord (its page and ``/api/v1/designs/{id}/cord.svg``): the key
    it is kept under in :class:`~app.services.drawn_plots.DrawnPlots` (the case, and the cord's entry as
    ``catalog`` has it), and how to draw it. 404 for a case without a design, or whose cord has gone."""
    cord = case_cord(catalog, case)
    if cord is None:
        raise Problem(404, f"design case {case['id']} has no design, or its cord is no longer in the catalogue",
                      slug="not-found")

    def draw() -> bytes:
        design = case["design"]
        title = f"{cord.name or cord.id}: {design['count']} cords of b = {design['cord_length_m']:.2f} m"
        return cord_force_svg(cord, operating_span(case, cord), title)

    return ("cord.svg", case["id"], content_key(cord)), draw


def case_title(case: dict[str, Any]) -> str:
    return case.get("name") or f"design {case['id'][:8]}"


def summary(case: dict[str, Any]) -> str:
    """One line for the list page: the design, or why there is none."""
    design, diagnosis = case.get("design"), case.get("diagnosis")
    if not design:
        binding = ", ".join(diagnosis["binding"]).replace("_", " ") if diagnosis else ""
        return f"no design: cannot meet {binding}" if binding else case.get("message", "")
    return f"{design['count']} × {design['cord_id']}, b = {design['cord_length_m']:.2f} m"


def _number(value: Any, spec: str) -> str:
    """``value`` formatted; ``—`` for none; a negative zero (or one that rounds to zero) shown as zero."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    text = format(value, spec)
    return text[1:] if text.startswith("-") and float(text.replace(",", "").rstrip(" %")) == 0 else text


def fixed(value: Any, digits: int = 2) -> str:
    """A number with ``digits`` decimals, thousands set apart by a thin space."""
    return _number(value, f",.{digits}f").replace(",", "\u2009")


def sig(value: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits (small margins stay readable: 1.879e-07)."""
    return _number(value, f".{digits}g")


def percent(value: Any, digits: int = 1) -> str:
    return _number(None if value is None else 100 * value, f".{digits}f") + ("" if value is None else " %")


FILTERS = {"fixed": fixed, "sig": sig, "percent": percent}
CONTEXT = {"CONSTRAINT_LABELS": CONSTRAINT_LABELS, "FIELDS": FIELDS, "named_quantity": named_quantity,
           "objective_label": objective_label, "case_title": case_title, "summary": summary}
