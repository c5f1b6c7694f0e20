"""Tensile tests: fit one, store it whole, and make (or refine) the cord's measured catalogue entry.

The fitting is the catalogue's (:mod:`catalog.tensile`); this module checks
ids against the catalogue, keeps the test and the entry in one transaction,
and, when the cord has tests at two or more temperatures, fits its
temperature coefficient over all of them.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np
from catalog.curves import ForceCurve
from catalog.loader import Catalog
from catalog.schema import CordSpec, CordSpecError
from catalog.tensile import TensileDataError, cord_entry, fit_test, read_csv, read_samples, temperature_coefficient
from matplotlib.figure import Figure
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem, not_found
from app.models import CordTest, UserCord, new_id, utc_now
from app.schemas.cord_tests import CordTestRequest
from app.services import cords
from app.services.cords import MEASURED_ORIGIN

API_PREFIX = "/api/v1/cord-tests"


def invalid_test(exc: TensileDataError, location: list[str | int]) -> Problem:
    """A 422 naming the row and the column (``location``: where the samples sit in the request)."""
    where = list(location)
    if exc.row is not None:
        where.append(exc.row - 1 if location and location[0] == "body" else exc.row)
    if exc.column:
        where.append(exc.column)
    entry = {"location": where, "field": ".".join(str(p) for p in where[1:]) or "body", "reason": str(exc),
             "type": "invalid_test", "column": exc.column, "row": exc.row}
    return Problem(422, f"the tensile test cannot be fitted: {exc}", slug="invalid-test",
                   title="The tensile test is not valid", errors=[entry])


def _source(test_id: str, request: CordTestRequest) -> str:
    return (f"tensile test {test_id} (POST /api/v1/cord-tests, {utc_now().date().isoformat()}), gauge length "
            f"{request.specimen.gauge_length_m:g} m at {request.specimen.temperature_c:g} °C")


def _knots(fit) -> dict[str, Any]:
    return {"strain": list(fit.loading.knot_strain), "loading_force_n": list(fit.loading.knot_force_n),
            "unloading_force_n": list(fit.unloading.knot_force_n)}


def _loading_curve(stored_fit: dict[str, Any]) -> ForceCurve:
    knots = stored_fit["knots"]
    return ForceCurve.from_points(knots["strain"], knots["loading_force_n"])


def add_test(session: Session, base: Catalog, request: CordTestRequest, *, rows: list[dict[str, Any]] | None = None,
             csv_text: str | None = None) -> dict[str, Any]:
    """Fit a test, store it and the entry it makes; the answer of POST /api/v1/cord-tests.

    Either ``rows`` (the JSON samples) or ``csv_text`` (a rig's file) is given.
    """
    location: list[str | int] = ["file"] if csv_text is not None else ["body", "samples"]
    try:
        if csv_text is not None:
            samples = read_csv(csv_text, gauge_length_m=request.specimen.gauge_length_m)
        else:
            samples = read_samples(rows or [], gauge_length_m=request.specimen.gauge_length_m)
        fit = fit_test(samples, discard_first_cycle=request.discard_first_cycle)
    except TensileDataError as exc:
        raise invalid_test(exc, location) from None
    except ValueError as exc:              # data that pass every check but still defeat the fit (all one value...)
        raise invalid_test(TensileDataError(f"cannot be fitted: {exc}", column="force_n"), location) from None

    cord_id = request.cord.id
    if cord_id in base:
        raise _conflict(cord_id, base.origin(cord_id))
    test_id, created_at = new_id(), utc_now()
    source = _source(test_id, request)
    with read_transaction(session):
        earlier = list(session.scalars(select(CordTest).where(CordTest.cord_id == cord_id)
                                       .order_by(CordTest.created_at, CordTest.id)))
        existing = session.get(UserCord, cord_id)
    if existing is not None and not earlier:
        raise _conflict(cord_id, "added with POST /api/v1/cords")
    try:
        spec, temperature = _entry(request, fit, source, earlier, existing)
    except TensileDataError as exc:
        raise invalid_test(exc, location) from None
    except CordSpecError as exc:
        raise Problem(422, f"the fitted entry is not a valid cord: {exc}", slug="invalid-test",
                      title="The tensile test is not valid",
                      errors=[{"location": ["body", "cord", *e["loc"]], "field": "cord." + e["field"],
                               "reason": e["msg"], "type": "invalid_cord"} for e in exc.errors]) from None

    stored_fit = {**fit.summary(), "knots": _knots(fit)}
    document = {"cord": request.cord.model_dump(), "specimen": request.specimen.model_dump(),
                "discard_first_cycle": request.discard_first_cycle,
                "samples": rows if rows is not None else _csv_rows(csv_text)}
    links = {"self": f"{API_PREFIX}/{test_id}", "plot": f"{API_PREFIX}/{test_id}/plot.svg",
             "cord": f"/api/v1/cords/{cord_id}"}
    try:
        with write_transaction(session):
            row = session.get(UserCord, cord_id)
            if row is None:
                session.add(UserCord(id=cord_id, spec=spec.to_dict()))
            else:
                row.spec = spec.to_dict()
            response = {"id": test_id, "kind": "cord_test", "created_at": created_at.isoformat(), "cord_id": cord_id,
                        "fit": stored_fit, "temperature_fit": temperature, "request": document, "links": links}
            session.add(CordTest(id=test_id, cord_id=cord_id, created_at=created_at,
                                 temperature_c=request.specimen.temperature_c, request=document, raw_text=csv_text,
                                 fit=stored_fit, response=response))
    except IntegrityError:                  # a concurrent first test of the same id won
        raise _conflict(cord_id, MEASURED_ORIGIN) from None
    return answer(session, base, response)


def _entry(request: CordTestRequest, fit, source: str, earlier: list[CordTest],
           existing: UserCord | None) -> tuple[CordSpec, dict[str, Any] | None]:
    """The entry after this test: the first test's curves, and a temperature coefficient once two
    temperatures are known. A later test must describe the same cord (name and diameter)."""
    if not earlier or existing is None:
        spec = cord_entry(cord_id=request.cord.id, name=request.cord.name, diameter_mm=request.cord.diameter_mm,
                          manufacturer=request.cord.manufacturer, fit=fit, temperature_c=request.specimen.temperature_c,
                          source=source, mass_kg=request.specimen.mass_kg, length_m=request.specimen.length_m)
        return spec, None
    first = earlier[0].request["cord"]
    for key in ("name", "diameter_mm"):
        if first[key] != getattr(request.cord, key):
            raise TensileDataError(f"cord {request.cord.id!r} was tested before with {key} {first[key]!r}; this "
                                   f"test says {getattr(request.cord, key)!r}: a test of the same id must describe "
                                   "the same cord (or use another id)", column=f"cord.{key}")
    curves = [(t.temperature_c, _loading_curve(t.fit)) for t in earlier]
    curves.append((request.specimen.temperature_c, fit.loading.curve))
    data = dict(existing.spec)
    data["sources"] = dict(data.get("sources", {}))
    data["notes"] = [*data.get("notes", []), f"Also tested at {request.specimen.temperature_c:g} °C ({source}): "
                                             f"hysteresis loss {100 * fit.hysteresis_loss:.1f} %."]
    temperature = None
    if len({round(t, 6) for t, _ in curves}) >= 2:
        temperature = temperature_coefficient(curves)
        data["temperature_coefficient_per_k"] = temperature.coefficient_per_k
        data["sources"]["temperature_coefficient_per_k"] = {
            "status": "measured", "source": f"{len(curves)} tensile tests of this cord, the latest {source}",
            "note": temperature.note()}
    spec = CordSpec.from_dict(data, origin=source)
    return spec, (None if temperature is None else {
        "coefficient_per_k": temperature.coefficient_per_k,
        "reference_temperature_c": temperature.reference_temperature_c,
        "temperatures_c": list(temperature.temperatures_c), "force_ratios": list(temperature.force_ratios),
        "standard_error_per_k": temperature.standard_error_per_k, "rms_residual": temperature.rms_residual,
        "note": temperature.note()})


def _conflict(cord_id: str, where: str) -> Problem:
    return Problem(409, f"cord id {cord_id!r} is already in the catalogue ({where}) and was not made from tensile "
                        "tests: choose another id", slug="conflict", title="Cord id already taken", cord_id=cord_id)


def _csv_rows(text: str | None) -> list[dict[str, str]]:
    import csv

    reader = csv.DictReader(io.StringIO((text or "").lstrip("\ufeff")))
    return [{k.strip(): v.strip() for k, v in row.items()} for row in reader if any((v or "").strip() for v in row.values())]


def answer(session: Session, base: Catalog, stored: dict[str, Any]) -> dict[str, Any]:
    """A stored test with its cord entry as the catalogue shows it now."""
    return {**stored, "cord": cords.entry(session, base, stored["cord_id"], pending=False)}


def get_test(session: Session, test_id: str) -> CordTest:
    with read_transaction(session):
        row = session.get(CordTest, test_id)
    if row is None:
        raise not_found("cord test", test_id)
    return row


def plot_svg(row: CordTest) -> bytes:
    """The raw samples and both fitted branches (the cycles left out in grey)."""
    request, fit = row.request, row.fit
    gauge = request["specimen"]["gauge_length_m"]
    samples = row.request["samples"]
    if row.raw_text is not None:
        parsed = read_csv(row.raw_text, gauge_length_m=gauge)
    else:
        parsed = read_samples(samples, gauge_length_m=gauge)
    used = np.isin(parsed.cycle, fit["cycles_used"])
    figure = Figure(figsize=(8, 4.8), layout="constrained")
    axis = figure.add_subplot()
    axis.plot(parsed.strain[~used], parsed.force_n[~used], ".", ms=2, color="0.7", label="samples not fitted")
    axis.plot(parsed.strain[used & parsed.loading], parsed.force_n[used & parsed.loading], ".", ms=2,
              color="tab:orange", alpha=0.5, label="loading samples")
    axis.plot(parsed.strain[used & ~parsed.loading], parsed.force_n[used & ~parsed.loading], ".", ms=2,
              color="tab:cyan", alpha=0.5, label="unloading samples")
    knots = fit["knots"]
    grid = np.linspace(knots["strain"][0], knots["strain"][-1], 300)
    for key, colour, label in (("loading_force_n", "tab:red", "loading fit"),
                               ("unloading_force_n", "tab:blue", "unloading fit")):
        curve = ForceCurve.from_points(knots["strain"], knots[key])
        axis.plot(grid, curve.force_n(grid), "-", lw=2, color=colour,
                  label=f"{label} (rms {fit[key.replace('_force_n', '_rms_n')]:.3g} N)")
        axis.plot(knots["strain"], knots[key], "o", ms=4, color=colour)
    axis.set_xlabel("strain (elongation / gauge length) [-]")
    axis.set_ylabel("force [N]")
    axis.set_title(f"{row.cord_id}: tensile test at {row.temperature_c:g} °C, hysteresis loss "
                   f"{100 * fit['hysteresis_loss']:.1f} %")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper left", fontsize=8)
    out = io.BytesIO()
    figure.savefig(out, format="svg")
    return out.getvalue()
