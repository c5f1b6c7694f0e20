"""Design cases: size a catapult, store the case whole, read it back."""

from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass
from typing import Any, Callable

from catalog.cord import Cord
from catalog.loader import Catalog
from pydantic import TypeAdapter
from sqlalchemy import Text, bindparam, cast, delete, func, select
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from app.core import arrival, json_values
from app.core.auth import current_actor
from app.core.config import Settings
from app.core.db import (LoopReader, WriterBusy, insert_row, insert_row_now, json_documents, read_transaction,
                         write_transaction)
from app.core.errors import Problem, launch_problem, not_found
from app.models import BatchItem, DesignCase, FieldResult, new_id, utc_now
from app.schemas.base import as_served, served_form, served_instant
from app.schemas.designs import DesignRequest, DesignResponse
from app.services import calibrations, cord_quality, cords, jobs, keys, solver_inputs
from app.services.solver_pool import SolverPool
from solver.domain import LaunchError
from solver.field.compliance import RequirementsSheet
from solver.sizing.problem import DesignProblem

API_PREFIX = "/api/v1/designs"


#: Largest page of stored cases.
MAX_PAGE = 200
#: Largest offset accepted: SQL offsets are 64-bit integers, and no store holds this many cases.
MAX_OFFSET = 2**62

@dataclass(frozen=True)
class PreparedDesign:
    """A validated design request: the solver's problem, and the request with its defaults filled (:attr:`request`)."""

    problem: DesignProblem
    source: DesignRequest
    #: The cords searched, as the stored request names them.
    cord_ids: tuple[str, ...]
    #: The catalogue's cords as searched, and the ids sized on a conservative launch branch (none measured).
    cords: tuple[Cord, ...] = ()
    hysteresis_reduced: frozenset[str] = frozenset()
    #: The request's requirements sheet (None: size for the single values alone).
    sheet: RequirementsSheet | None = None

    @functools.cached_property
    def request(self) -> dict[str, Any]:
        """The request as stored and answered: every default filled, the cords searched named. Made when first
        asked, so that the design route makes it while the worker solves."""
        filled = self.source.model_dump(mode="json")
        filled["search"]["cord_ids"] = list(self.cord_ids)
        return filled


def prepare(request: DesignRequest, catalog: Catalog, time_limit_s: float,
            location: tuple[str | int, ...] = (), calibrated: bool = False) -> PreparedDesign:
    """Resolve the cords and build the solver problem (422 problems for what cannot be).

    ``calibrated``: the request's ``calibration_id`` has been applied (:func:`create_case` does it).
    """
    if request.calibration_id is not None and not calibrated:
        raise Problem(422, "calibration_id: a calibration is applied by POST /api/v1/designs (and simulations) only",
                      slug="invalid-input", title="Invalid input",
                      errors=[{"location": ["body", *location, "calibration_id"],
                               "field": ".".join(str(p) for p in (*location, "calibration_id")),
                               "reason": "not supported here: size each calibrated case with POST /api/v1/designs",
                               "type": "invalid_calibration"}])
    cord_ids = cord_quality.searchable_cord_ids(catalog, request.search, [*location, "search", "cord_ids"])
    if not cord_ids:
        raise Problem(422, "the catalogue holds no published or measured cords: add one with POST /api/v1/cords or "
                           "POST /api/v1/cord-tests, give search.cord_ids, or set search.allow_estimated_cords",
                      slug="unknown-cord", title="No cords to choose from")
    cords = solver_inputs.catalog_cords(catalog, cord_ids, [*location, "search", "cord_ids"])
    sized_cords, reduced = cord_quality.launch_cords(cords)
    problem = solver_inputs.design_problem(request, sized_cords, time_limit_s)
    return PreparedDesign(problem, request, tuple(cord_ids), cords, reduced, solver_inputs.requirements_sheet(request))


async def run_job(pool: SolverPool, job: Callable[..., Any], *args: Any, timeout_s: float,
                  meanwhile: Callable[[], object] | None = None) -> Any:
    """A :mod:`~app.services.jobs` function in the pool; the solver's rejection becomes a 422 problem.

    ``meanwhile``: work of the caller's that needs no answer, done while the worker solves (:meth:`SolverPool.run`).
    """
    try:
        return await pool.run(job, *args, timeout_s=timeout_s, meanwhile=meanwhile)
    except LaunchError as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None


def job_for(prepared: PreparedDesign) -> tuple[Callable[..., dict[str, Any]], tuple[Any, ...]]:
    """The job that sizes ``prepared``, with its arguments: the robust sizing for a requirements sheet, the Pareto
    search for search.objective pareto, the sizing otherwise. Each returns ``{"outcome": ..., "trajectory": ...}``."""
    cords, reduced = prepared.cords, prepared.hysteresis_reduced
    if prepared.sheet is not None:
        return jobs.run_sheet_design, (prepared.problem, prepared.sheet, cords, reduced)
    job = jobs.run_pareto if prepared.source.search.objective == "pareto" else jobs.run_design
    return job, (prepared.problem, cords, reduced)


async def solve(pool: SolverPool, prepared: PreparedDesign, timeout_s: float) -> dict[str, Any]:
    """Run the sizing in the pool (:func:`job_for`); the stored request (:attr:`PreparedDesign.request`) is made
    meanwhile."""
    job, args = job_for(prepared)
    return await run_job(pool, job, *args, timeout_s=timeout_s, meanwhile=lambda: prepared.request)


def links(design_id: str, has_design: bool = True) -> dict[str, str]:
    """Where the case and its tools are; a case without a design (infeasible) has only itself to show."""
    base = f"{API_PREFIX}/{design_id}"
    if not has_design:
        return {"self": base}
    return {"self": base, "trajectory": f"{base}/trajectory", "plot": f"{base}/plot.svg",
            "setting_chart": f"{base}/setting-chart", "sensitivities": f"{base}/sensitivities",
            "engine_out": f"{base}/engine-out"}


async def create_case(session: Session, request: DesignRequest, catalog: Catalog, pool: SolverPool,
                      settings: Settings) -> dict[str, Any]:
    """Solve a design request and store the case whole: the API's POST and the browser form both do this."""
    arrival.mark("route-start")          # the body is parsed and validated, the dependencies solved
    # Without a calibration there is nothing to read: no hop to a thread (each costs a wake-up on a busy machine).
    calibration = None if request.calibration_id is None else await run_in_threadpool(
        calibrations.for_request, session, request.calibration_id)
    base_derating = request.search.derating
    if calibration is not None:
        request, note = calibrations.apply_to_design(request, calibration)
    prepared = prepare(request, catalog, settings.solver_time_limit_s, calibrated=calibration is not None)
    solved = await solve(pool, prepared, settings.solver_deadline_s)
    if calibration is not None:
        outcome = solved["outcome"]
        outcome["warnings"].append(note)
        outcome["calibration_check"] = await calibrations.check_design(
            pool, prepared.problem, outcome, calibration, base_derating, settings.solver_deadline_s)
    storing_s = time.monotonic()
    values = new_case_values(prepared.request, solved, catalog)
    try:
        return store_now(session, values)
    except WriterBusy:
        return await run_in_threadpool(store, session, DesignCase(**values))
    finally:
        arrival.note("store", time.monotonic() - storing_s)


#: The form the stored answers of design cases are served in (:func:`app.schemas.base.served_form`).
SERVED_FORM = served_form(DesignResponse)


def new_case(request: dict[str, Any], solved: dict[str, Any], catalog: Catalog | None = None) -> DesignCase:
    """The row of a solved case; its ``response`` is the document the API answers, stored as answered.

    ``catalog``: the catalogue it was sized from, to name the origin of each cord the answer uses.
    """
    return DesignCase(**new_case_values(request, solved, catalog))


def new_case_values(request: dict[str, Any], solved: dict[str, Any], catalog: Catalog | None = None
                    ) -> dict[str, Any]:
    """:func:`new_case`'s columns as a dict, for a write that needs no ORM object (:func:`create_case`'s)."""
    design_id, created_at, actor = new_id(), utc_now(), current_actor()
    outcome = solved["outcome"]
    response = {"id": design_id, "kind": "design", "name": request.get("name"),
                "created_at": served_instant(created_at), "created_by": actor, **outcome, "request": request,
                "links": links(design_id, outcome.get("design") is not None and solved.get("trajectory") is not None)}
    if catalog is not None:
        response["cord_origins"] = cord_origins(outcome, catalog)
    if outcome.get("design") is not None:
        response["links"]["cord"] = f"{API_PREFIX}/{design_id}/cord.svg"
    if outcome.get("pareto_front"):
        response["links"]["pareto"] = f"{API_PREFIX}/{design_id}/pareto.svg"
    return {"id": design_id, "created_at": created_at, "name": request.get("name"), "status": outcome["status"],
            "request": request, "response": as_served(DesignResponse, response), "served_form": SERVED_FORM,
            "trajectory": solved["trajectory"], "created_by": actor}


def cord_origins(outcome: dict[str, Any], catalog: Catalog) -> dict[str, str]:
    """Each cord the answer names (best design, alternatives, free-length alternative) and where it comes from."""
    candidates = [outcome, *outcome.get("alternatives", []), outcome.get("free_length_alternative") or {}]
    used = {c["design"]["cord_id"] for c in candidates if c.get("design")}
    return {cord_id: cords.provenance(catalog, cord_id) for cord_id in sorted(used) if cord_id in catalog}


def store(session: Session, case: DesignCase) -> dict[str, Any]:
    """Insert a new case (a design, a robust design...) and answer its response document."""
    with write_transaction(session, json_documents(case)):
        insert_row(session, case)
    return case.response


def store_now(session: Session, values: dict[str, Any]) -> dict[str, Any]:
    """:func:`store` on the event loop, of a design case's :func:`new_case_values`: :class:`~app.core.db.WriterBusy`,
    nothing written, rather than wait for another writer (:func:`~app.core.db.insert_row_now`)."""
    insert_row_now(session, DesignCase.__table__, values)
    return values["response"]


def _page_of(session: Session, columns: list[Any], limit: int, offset: int, batch_id: str | None,
             status: str | None) -> tuple[list[Any], dict[str, Any]]:
    """(the page's rows of ``columns``, newest first; the page's other members): the stored cases, only those of
    one batch (or sweep) and/or of one status when asked."""
    conditions = [DesignCase.deleted_at.is_(None)]
    if batch_id is not None:
        conditions.append(DesignCase.id.in_(select(BatchItem.design_id).where(BatchItem.batch_id == batch_id)))
    if status is not None:
        conditions.append(DesignCase.status == status)
    with read_transaction(session):
        total = session.scalar(select(func.count()).select_from(DesignCase).where(*conditions))
        rows = session.execute(select(*columns).where(*conditions)
                               .order_by(DesignCase.created_at.desc(), DesignCase.id.desc())
                               .limit(limit).offset(offset)).all()
    following = offset + limit
    filters = "".join(f"&{name}={value}" for name, value in (("batch_id", batch_id), ("status", status)) if value)
    return rows, {"total": total, "limit": limit, "offset": offset,
                  "next": f"{API_PREFIX}?limit={limit}&offset={following}{filters}" if following < total else None}


def list_cases(session: Session, limit: int, offset: int, batch_id: str | None = None,
               status: str | None = None) -> dict[str, Any]:
    """A page of stored cases (:func:`_page_of`), their answers as documents (the web pages')."""
    rows, page = _page_of(session, [DesignCase.response], limit, offset, batch_id, status)
    return {"items": [row[0] for row in rows], **page}


def served_page(session: Session, limit: int, offset: int, batch_id: str | None = None,
                status: str | None = None) -> str:
    """:func:`list_cases` as the API serves it: its JSON, each answer's as stored (:func:`served_answer`)."""
    rows, page = _page_of(session, [cast(DesignCase.response, Text), DesignCase.served_form], limit, offset,
                          batch_id, status)
    items = ",".join(served_answer(stored, form) for stored, form in rows)
    return f'{{"items":[{items}],{json_values.dumps(page)[1:]}'


#: A stored case's answer as stored, its served form, and whether it is deleted.
_SERVED_CASE = (select(cast(DesignCase.response, Text), DesignCase.served_form, DesignCase.deleted_at)
                .where(DesignCase.id == bindparam("design_id")))
#: The same statement as SQLite runs it, for :class:`app.core.db.LoopReader` (its one parameter: the case's id).
_SERVED_CASE_SQL = LoopReader.sql(_SERVED_CASE)


def served_case(session: Session, design_id: str) -> str:
    """The JSON of a stored case's answer as the API serves it (:func:`served_answer`); 404 if there is none."""
    with read_transaction(session):
        row = session.execute(_SERVED_CASE, {"design_id": design_id}).first()
    return _served_row(design_id, row)


async def served_case_now(session: Session, design_id: str, reader: LoopReader | None) -> str:
    """:func:`served_case` from the event loop: read there by ``reader`` (an SQLite file), a thread's hop and
    back spared (with a session: 5.1 ms in the server, 3.1 ms without its validation, on the loop 1.2-1.4 ms); a read
    it cannot make now, or another database, goes to a thread."""
    rows = reader.rows(_SERVED_CASE_SQL, (design_id,)) if reader is not None else None
    if rows is None:
        return await run_in_threadpool(served_case, session, design_id)
    return _served_row(design_id, rows[0] if rows else None)


def _served_row(design_id: str, row: Any) -> str:
    if row is None or row[2] is not None:
        raise not_found("design case", design_id)
    return served_answer(row[0], row[1])


def served_answer(stored: str, form: str | None) -> str:
    """A stored answer's JSON as its response model serves it. Stored in the current form (:data:`SERVED_FORM`),
    it is sent as it is: decoding it, validating it and encoding it again took most of a read (a page of 20
    answers: 4.4 ms to decode and 7.5 ms to validate and encode, back to back, of 17 ms in the server). Stored
    in another form, or before the form was kept, it goes through the model, which fills in what an answer of an
    earlier version lacks."""
    if form == SERVED_FORM:
        return stored
    adapter = _response_adapter()
    return adapter.dump_json(adapter.validate_python(json.loads(stored)), by_alias=True).decode()


@functools.cache
def _response_adapter() -> TypeAdapter[DesignResponse]:
    return TypeAdapter(DesignResponse)


def get_case(session: Session, design_id: str) -> DesignCase:
    with read_transaction(session):
        case = session.get(DesignCase, design_id)
    if case is None or case.deleted_at is not None:
        raise not_found("design case", design_id)
    return case


#: What the field tools and the plots read of a case (:func:`case_now`), and whether it is deleted.
_CASE_NOW_SQL = LoopReader.sql(
    select(DesignCase.id, DesignCase.name, DesignCase.status, cast(DesignCase.request, Text),
           cast(DesignCase.response, Text), cast(DesignCase.trajectory, Text), DesignCase.deleted_at)
    .where(DesignCase.id == bindparam("design_id")))


async def case_now(session: Session, design_id: str, reader: LoopReader | None) -> DesignCase:
    """:func:`get_case` from the event loop, read there by ``reader`` (an SQLite file); a read it cannot make now,
    or another database, goes to a thread. 404 if there is no such case.

    Read on the loop, the case is a transient object holding its id, name, status, request, answer and trajectory
    only: what the field tools and the plots read of it."""
    rows = reader.rows(_CASE_NOW_SQL, (design_id,)) if reader is not None else None
    if rows is None:
        return await run_in_threadpool(get_case, session, design_id)
    if not rows or rows[0][-1] is not None:
        raise not_found("design case", design_id)
    case_id, name, status, request, response, trajectory = rows[0][:-1]
    return DesignCase(id=case_id, name=name, status=status, request=json.loads(request), response=json.loads(response),
                      trajectory=None if trajectory is None else json.loads(trajectory))


def delete_case(session: Session, design_id: str) -> None:
    """Soft delete: the case leaves every read; the row stays, and the audit log says who deleted it and when."""
    with write_transaction(session):
        case = session.get(DesignCase, design_id)
        if case is None or case.deleted_at is not None:
            raise not_found("design case", design_id)
        case.deleted_at, case.deleted_by = utc_now(), current_actor()
        # Field results are recomputable derivations, not records: they go with the case.
        session.execute(delete(FieldResult).where(FieldResult.design_id == design_id))
        keys.audit(session, "delete", "design", design_id, name=case.name, status=case.status)


def plot_title(case: DesignCase) -> str:
    """The trajectory plot's title: the case's name and its best design."""
    design = case.response["design"]
    return f"{case.name or 'design ' + case.id[:8]}: {design['count']} × {design['cord_id']}, " \
           f"b = {design['cord_length_m']:.2f} m"


def trajectory_of(case: DesignCase) -> dict[str, Any]:
    """The best design's time histories with the lines the plot draws."""
    if case.trajectory is None:
        raise Problem(404, f"design case {case.id} is {case.status}: there is no design, so no trajectory",
                      slug="no-trajectory", title="No trajectory")
    return {"design_id": case.id, "required_speed_m_s": case.response["required_speed_m_s"],
            "max_acceleration_g": case.request["requirements"]["max_acceleration_g"], **case.trajectory}
