"""Design-space sweeps as pure functions: axes → design requests, and stored answers → result rows.

Nothing here touches the database, the web or the solver, so the command
line can expand a sweep and tabulate its answers in-process, exactly as the
API does. An axis is ``{"path": "uav.mass_kg", "values": [...]}`` or
``{"path": ..., "start": ..., "stop": ..., "step": ...}`` (``stop``
included); the grid is the product of the axes, the first axis varying
slowest.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import math
import types
from typing import Any, Iterable, Sequence, Union, get_args, get_origin

from pydantic import BaseModel

from app.schemas.designs import DesignRequest

#: Most points one sweep may hold.
MAX_SWEEP_POINTS = 10_000
#: Most axes one sweep may have.
MAX_AXES = 6
#: Significant digits a range's values are rounded to (5 + 3 × 0.1 is 5.3, not 5.300000000000001).
RANGE_DIGITS = 12


class AxisError(ValueError):
    """An axis the sweep cannot use: ``axis`` is its index, ``field`` the part of it that is wrong."""

    def __init__(self, axis: int, field: str, reason: str, limit: dict[str, Any] | None = None):
        super().__init__(f"axes.{axis}.{field}: {reason}")
        self.axis = axis
        self.field = field
        self.reason = reason
        self.limit = limit


# -- paths ------------------------------------------------------------------------------------------------------
def _models_of(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models an annotation admits (through ``Annotated``, unions and ``X | None``)."""
    origin = get_origin(annotation)
    if origin is not None and getattr(origin, "__name__", "") == "Annotated":
        return _models_of(get_args(annotation)[0])
    if origin in (Union, types.UnionType):
        return [m for arg in get_args(annotation) for m in _models_of(arg)]
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return []


def _is_list(annotation: Any) -> bool:
    origin = get_origin(annotation)
    if origin in (Union, types.UnionType):
        return any(_is_list(arg) for arg in get_args(annotation))
    return origin is list


def check_path(path: str, model: type[BaseModel] = DesignRequest) -> None:
    """Raise ValueError unless ``path`` (dotted) names a single-valued field of a design request."""
    parts = path.split(".")
    if not path or any(not part for part in parts):
        raise ValueError(f"{path!r} is not a dotted field path such as 'uav.mass_kg'")
    models = [model]
    for depth, part in enumerate(parts):
        fields = [m.model_fields[part] for m in models if part in m.model_fields]
        where = ".".join(parts[:depth]) or "the design request"
        if not fields:
            known = sorted({name for m in models for name in m.model_fields})
            raise ValueError(f"{where} has no field {part!r} (it has {', '.join(known)})")
        inner = [m for f in fields for m in _models_of(f.annotation)]
        last = depth == len(parts) - 1
        if last and inner:
            raise ValueError(f"{path} is a block, not a number: name one of its fields, e.g. "
                             f"{path}.{next(iter(inner[0].model_fields))}")
        if last and any(_is_list(f.annotation) for f in fields):
            raise ValueError(f"{path} is a list; a sweep axis varies one value")
        if not last and not inner:
            raise ValueError(f"{'.'.join(parts[:depth + 1])} is a value, it has no field {parts[depth + 1]!r}")
        models = inner


# -- axes -------------------------------------------------------------------------------------------------------
def _rounded(value: float) -> float:
    if value == 0 or not math.isfinite(value):
        return value
    return round(value, RANGE_DIGITS - 1 - int(math.floor(math.log10(abs(value)))))


def axis_values(axis: dict[str, Any], index: int = 0, max_points: int = MAX_SWEEP_POINTS) -> list[Any]:
    """An axis's values: its ``values``, or ``start``, ``start + step``, … up to ``stop`` included."""
    has_values = axis.get("values") is not None
    has_range = any(axis.get(key) is not None for key in ("start", "stop", "step"))
    if has_values == has_range:
        raise AxisError(index, "values", "give either values or start, stop and step (not both, not neither)")
    if has_values:
        values = list(axis["values"])
        if not values:
            raise AxisError(index, "values", "is empty: an axis needs at least one value", {"min_length": 1})
        if len(values) > max_points:
            raise AxisError(index, "values", f"has {len(values)} values, more than the {max_points} points "
                                             "a sweep may hold", {"max_length": max_points})
        return values
    missing = [key for key in ("start", "stop", "step") if axis.get(key) is None]
    if missing:
        raise AxisError(index, missing[0], "is missing: a range needs start, stop and step")
    start, stop, step = (float(axis[key]) for key in ("start", "stop", "step"))
    if not step > 0:
        raise AxisError(index, "step", f"must be > 0, got {step:g}", {"gt": 0})
    if stop < start:
        raise AxisError(index, "stop", f"must be >= start ({start:g}), got {stop:g}: the range is empty",
                        {"ge": start})
    # The relative slack keeps a stop that is a whole number of steps away despite rounding (15 … 26 step 1).
    count = int(math.floor((stop - start) / step * (1 + 1e-12) + 1e-9)) + 1
    if count > max_points:
        raise AxisError(index, "step", f"gives {count} values, more than the {max_points} points a sweep may "
                                       "hold: take a larger step", {"max_length": max_points})
    return [_rounded(start + i * step) for i in range(count)]


def grid_axes(axes: Sequence[dict[str, Any]], max_points: int = MAX_SWEEP_POINTS) -> list[dict[str, Any]]:
    """Check the axes and resolve each to ``{"path", "values"}`` (AxisError for the first bad one)."""
    if not axes:
        raise AxisError(0, "path", "a sweep needs at least one axis", {"min_length": 1})
    if len(axes) > MAX_AXES:
        raise AxisError(MAX_AXES, "path", f"a sweep has at most {MAX_AXES} axes, this one has {len(axes)}",
                        {"max_length": MAX_AXES})
    resolved, seen = [], {}
    for index, axis in enumerate(axes):
        path = axis.get("path") or ""
        try:
            check_path(path)
        except ValueError as exc:
            raise AxisError(index, "path", str(exc)) from None
        if path in seen:
            raise AxisError(index, "path", f"{path} is already axis {seen[path]}: give each field one axis")
        seen[path] = index
        resolved.append({"path": path, "values": axis_values(axis, index, max_points)})
    total = math.prod(len(axis["values"]) for axis in resolved)
    if total > max_points:
        sizes = " × ".join(str(len(axis["values"])) for axis in resolved)
        raise AxisError(len(resolved) - 1, "values", f"the grid has {sizes} = {total} points, more than the "
                                                     f"{max_points} a sweep may hold", {"max_length": max_points})
    return resolved


def set_path(request: dict[str, Any], path: str, value: Any) -> None:
    """Set a dotted field in a request document, creating the blocks on the way (defaults apply to the rest)."""
    *parents, leaf = path.split(".")
    node = request
    for part in parents:
        child = node.get(part)
        if not isinstance(child, dict):
            child = node[part] = {}
        node = child
    node[leaf] = value


def get_path(document: dict[str, Any] | None, path: str) -> Any:
    node: Any = document
    for part in path.split("."):
        if not isinstance(node, dict):
            return None
        node = node.get(part)
    return node


def grid_points(axes: Sequence[dict[str, Any]]) -> list[tuple[Any, ...]]:
    """Every combination of the resolved axes' values, the first axis varying slowest."""
    return list(itertools.product(*(axis["values"] for axis in axes)))


def expand_axes(base: dict[str, Any], axes: Sequence[dict[str, Any]],
                max_points: int = MAX_SWEEP_POINTS) -> list[dict[str, Any]]:
    """One design request document per grid point: ``base`` with each axis's field set to the point's value.

    ``base`` is a design request as POST /api/v1/designs takes it; the point's
    name is the base's name (or "sweep") with the axis values. The requests
    are not validated here: each is a :class:`~app.schemas.designs.DesignRequest`
    document to validate like any other.
    """
    resolved = grid_axes(axes, max_points)
    label = base.get("name") or "sweep"
    requests = []
    for point in grid_points(resolved):
        request = copy.deepcopy(base)
        for axis, value in zip(resolved, point):
            set_path(request, axis["path"], value)
        request["name"] = (f"{label}: " + ", ".join(f"{a['path']}={v}" for a, v in zip(resolved, point)))[:200]
        requests.append(request)
    return requests


# -- result rows -------------------------------------------------------------------------------------------------
#: Key outputs of a design, as (column, where in the stored answer); names carry their units.
OUTPUT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("status", "status"), ("success", "success"), ("required_speed_m_s", "required_speed_m_s"),
    ("objective", "objective"), ("objective_value", "objective_value"),
    ("cord_id", "design.cord_id"), ("cord_count", "design.count"), ("cord_length_m", "design.cord_length_m"),
    ("roller_displacement_m", "design.roller_displacement_m"), ("preload_force_n", "design.preload_force_n"),
    ("exit_speed_m_s", "performance.exit_speed_m_s"), ("launch_time_s", "performance.launch_time_s"),
    ("peak_acceleration_g", "performance.peak_acceleration_g"),
    ("initial_acceleration_g", "performance.initial_acceleration_g"),
    ("start_elongation", "performance.start_elongation"), ("end_elongation", "performance.end_elongation"),
    ("max_cord_force_n", "performance.max_cord_force_n"), ("stored_energy_j", "performance.stored_energy_j"),
    ("cords_mass_kg", "performance.cords_mass_kg"), ("engine_out_exit_speed_m_s", "engine_out.exit_speed_m_s"),
)
#: Columns every row ends with: where the point stands, and why it failed or has no design.
TRAILING_COLUMNS = ("binding", "item_status", "error", "design_id")


def input_columns(request: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """Every scalar of a request document as (dotted name, value); lists of scalars joined by ';'."""
    out: list[tuple[str, Any]] = []
    for key, value in request.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.extend(input_columns(value, name + "."))
        elif isinstance(value, list):
            if all(not isinstance(v, (dict, list)) for v in value):
                out.append((name, ";".join(str(v) for v in value)))
            else:
                out.append((name, f"{len(value)} entries"))
        else:
            out.append((name, value))
    return out


def case_row(request: dict[str, Any], response: dict[str, Any] | None, item_status: str,
             error: dict[str, Any] | None = None, design_id: str | None = None,
             leading: Iterable[tuple[str, Any]] = (), skip_inputs: Iterable[str] = ()) -> dict[str, Any]:
    """One row of a results table: ``leading`` (axis values, position) first, then the inputs, then the outputs.

    ``response`` is the stored design answer (None when the case failed or
    has not run); ``error`` the problem document of a failed case.
    """
    skip = set(skip_inputs)
    row: dict[str, Any] = dict(leading)
    row.update((name, value) for name, value in input_columns(request) if name not in skip and name != "name")
    for column, where in OUTPUT_COLUMNS:
        row[column] = get_path(response, where)
    diagnosis = (response or {}).get("diagnosis") or {}
    row["binding"] = ";".join(diagnosis.get("binding") or []) or None
    row["item_status"] = item_status
    row["error"] = (error or {}).get("detail")
    row["design_id"] = design_id
    return row


def sweep_rows(axes: Sequence[dict[str, Any]],
               cases: Iterable[tuple[dict[str, Any], dict[str, Any] | None, str, dict[str, Any] | None, str | None]]
               ) -> list[dict[str, Any]]:
    """Result rows of a sweep: each axis value first (column = the axis path), then the case's inputs and outputs.

    ``cases`` yields (request, response, item status, error, design id) in grid order.
    """
    paths = [axis["path"] for axis in axes]
    return [case_row(request, response, status, error, design_id,
                     leading=[(path, get_path(request, path)) for path in paths], skip_inputs=paths)
            for request, response, status, error, design_id in cases]


def columns_of(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Every column of the rows, in the order they first appear (cases may differ in their optional inputs)."""
    return list(dict.fromkeys(name for row in rows for name in row))


def rows_csv(rows: Sequence[dict[str, Any]], columns: Sequence[str] | None = None) -> str:
    """The rows as CSV: one header line (column names carry their units), empty cells for absent values."""
    columns = list(columns or columns_of(rows))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow(["" if row.get(c) is None else _cell(row.get(c)) for c in columns])
    return out.getvalue()


def _cell(value: Any) -> Any:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return value
