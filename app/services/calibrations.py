"""Calibrations: fit the launcher model to test shots, store it, and use it in simulations and designs."""

from __future__ import annotations

import io
from typing import Any

from catalog.cord import Cord
from catalog.loader import Catalog, UnknownCordError
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread
from sqlalchemy.orm import Session

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem, launch_problem, not_found
from app.models import CalibrationRecord, new_id, utc_now
from app.schemas.calibrations import CalibrationRequest
from app.schemas.designs import DesignRequest
from app.schemas.inputs import CatalogCordRef, Cradle
from app.schemas.simulations import SimulationRequest
from app.services import calibration_jobs, solver_inputs
from app.services.solver_pool import SolverPool
from solver.calibration import CalibrationProblem, Launcher, MeasurementNoise, Shot, TimeSeries
from solver.domain import LaunchError

API_PREFIX = "/api/v1/calibrations"


# -- fitting ---------------------------------------------------------------------------------------------
def _resolve_cord(request: CalibrationRequest, catalog: Catalog) -> Cord:
    choice = request.launcher.cord
    if isinstance(choice, CatalogCordRef):
        try:
            return catalog.get(choice.id)
        except UnknownCordError as exc:
            raise solver_inputs.unknown_cord(exc, ["launcher", "cord", "id"]) from None
    return solver_inputs.inline_cord(choice)


def prepare(request: CalibrationRequest, catalog: Catalog) -> tuple[Cord, CalibrationProblem]:
    """The cord and the solver's problem (422 problems naming the field for what cannot be)."""
    cord = _resolve_cord(request, catalog)
    launcher = request.launcher
    try:
        shots = []
        for i, shot in enumerate(request.shots):
            try:
                force_scale = cord.force_scale(shot.temperature_c)
            except ValueError as exc:
                raise LaunchError("invalid_input", f"shots.{i}.temperature_c: {exc}",
                                  field=f"shots.{i}.temperature_c") from None
            shots.append(Shot(
                uav_mass_kg=shot.uav_mass_kg, roller_displacement_m=shot.roller_displacement_m,
                force_scale=force_scale, exit_speed_m_s=shot.exit_speed_m_s,
                travel=TimeSeries(tuple(shot.travel.time_s), tuple(shot.travel.travel_m)) if shot.travel else None,
                acceleration=(TimeSeries(tuple(shot.acceleration.time_s), tuple(shot.acceleration.acceleration_m_s2))
                              if shot.acceleration else None)))
        problem = CalibrationProblem(
            launcher=Launcher(rail=solver_inputs.rail(launcher.rail), curve=cord.launch_curve(), count=launcher.count,
                              cord_length_m=launcher.cord_length_m, cord_mass_kg_per_m=cord.mass_kg_per_m or 0.0,
                              strain_limit=cord.strain_limit, cradle_mass_kg=request.cradle.mass_kg,
                              include_cord_mass=launcher.include_cord_mass,
                              air_density_kg_m3=request.air_density_kg_m3),
            shots=tuple(shots), estimate=tuple(request.estimate),
            prior={"friction_coefficient": request.cradle.friction_coefficient, "force_factor": 1.0,
                   "drag_area_m2": request.drag_area_m2},
            noise=MeasurementNoise(**request.noise.model_dump()))
    except LaunchError as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None
    return cord, problem


async def solve(pool: SolverPool, problem: CalibrationProblem, timeout_s: float) -> dict[str, Any]:
    try:
        return await pool.run(calibration_jobs.run_calibration, problem, timeout_s=timeout_s)
    except LaunchError as exc:
        raise launch_problem(exc.reason, exc.message, exc.details) from None


def store(session: Session, request: CalibrationRequest, cord: Cord, solved: dict[str, Any]) -> dict[str, Any]:
    calibration_id, created_at = new_id(), utc_now()
    filled = request.model_dump(mode="json")
    response = {"id": calibration_id, "kind": "calibration", "name": request.name,
                "created_at": created_at.isoformat(), **solved["answer"], "cord_id": cord.id, "request": filled,
                "links": {"self": f"{API_PREFIX}/{calibration_id}", "plot": f"{API_PREFIX}/{calibration_id}/plot.svg"}}
    with write_transaction(session):
        session.add(CalibrationRecord(id=calibration_id, created_at=created_at, name=request.name, cord_id=cord.id,
                                      request=filled, response=response, plot=solved["plot"]))
    return response


def get(session: Session, calibration_id: str) -> CalibrationRecord:
    with read_transaction(session):
        record = session.get(CalibrationRecord, calibration_id)
    if record is None:
        raise not_found("calibration", calibration_id)
    return record


# -- using a calibration ---------------------------------------------------------------------------------
def _unusable(detail: str, location: tuple[str, ...] = ("calibration_id",)) -> Problem:
    field = ".".join(location)
    return Problem(422, f"{field}: {detail}", slug="invalid-input", title="Invalid input",
                   errors=[{"location": ["body", *location], "field": field, "reason": detail,
                            "type": "invalid_calibration"}])


def for_request(session: Session, calibration_id: str | None) -> dict[str, Any] | None:
    """The stored answer a request's ``calibration_id`` names (422 when it names none or one that is unusable)."""
    if calibration_id is None:
        return None
    with read_transaction(session):
        record = session.get(CalibrationRecord, calibration_id)
    if record is None:
        raise _unusable(f"no calibration with id {calibration_id!r}")
    answer = record.response
    if not answer["success"] or not answer["identifiable"]:
        raise _unusable(f"calibration {calibration_id} did not determine its parameters ({answer['message']}); "
                        "calibrate again with the extra shots it suggests")
    return answer


def fitted(calibration: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The calibration's friction coefficient and force factor, where it estimated them."""
    return {name: p for name, p in calibration["parameters"].items()
            if name in ("friction_coefficient", "force_factor") and p["estimated"]}


def _note(calibration: dict[str, Any], replaced: dict[str, str]) -> str:
    values = []
    for name, p in fitted(calibration).items():
        se = f" ± {p['standard_error']:.2g}" if p["standard_error"] is not None else ""
        values.append(f"{name} {p['value']:.5g}{se} ({replaced[name]})")
    return (f"calibration {calibration['id']} ({len(calibration['shots'])} test shots, cord "
            f"{calibration['cord_id']}) used: " + ", ".join(values))


def _same_cord(calibration: dict[str, Any], cord: Cord, choice: Any, location: tuple[str, ...]) -> None:
    calibrated = calibration["request"]["launcher"]["cord"]
    if cord.id != calibration["cord_id"] or (cord.id == solver_inputs.INLINE_CORD_ID
                                             and choice.model_dump(mode="json") != calibrated):
        raise _unusable(f"calibration {calibration['id']} was fitted with cord {calibration['cord_id']}; its force "
                        "factor holds for that cord only", location)


def _fitted_inputs(cradle: Cradle, derating: float, calibration: dict[str, Any]) -> tuple[Cradle, float]:
    """The cradle with the fitted friction coefficient, and the derating times the fitted force factor."""
    values = fitted(calibration)
    if "friction_coefficient" in values:
        cradle = cradle.model_copy(update={"friction_coefficient": values["friction_coefficient"]["value"]})
    if "force_factor" in values:
        derating *= values["force_factor"]["value"]
    return cradle, derating


def _replaced(cradle_friction: float, derating: float) -> dict[str, str]:
    return {"friction_coefficient": f"replacing cradle.friction_coefficient {cradle_friction:g}",
            "force_factor": f"multiplying the derating {derating:g}"}


def applied_note(calibration: dict[str, Any], request: SimulationRequest) -> str:
    """What a simulation's warnings say about the calibration it used."""
    return _note(calibration, _replaced(request.cradle.friction_coefficient, request.configuration.derating))


def apply_to_simulation(request: SimulationRequest, cord: Cord, calibration: dict[str, Any]) -> SimulationRequest:
    """The request with the fitted μ and k in place of the cradle's friction and the derating."""
    configuration = request.configuration
    _same_cord(calibration, cord, configuration.cord, ("configuration", "cord"))
    cradle, derating = _fitted_inputs(request.cradle, configuration.derating, calibration)
    return request.model_copy(update={"cradle": cradle,
                                      "configuration": configuration.model_copy(update={"derating": derating})})


def apply_to_design(request: DesignRequest, calibration: dict[str, Any]) -> tuple[DesignRequest, str]:
    """The design request with the fitted μ and k, searching the calibrated cord only, and the note."""
    cord_id = calibration["cord_id"]
    if cord_id == solver_inputs.INLINE_CORD_ID:
        raise _unusable(f"calibration {calibration['id']} was fitted with an inline cord; a design chooses "
                        "catalogue cords: calibrate with the catalogue cord's id")
    search = request.search
    if search.cord_ids is not None and search.cord_ids != [cord_id]:
        raise _unusable(f"calibration {calibration['id']} fits the force of cord {cord_id} only: give "
                        f"search.cord_ids [{cord_id!r}] or omit it", ("search", "cord_ids"))
    cradle, derating = _fitted_inputs(request.cradle, search.derating, calibration)
    applied = request.model_copy(update={"cradle": cradle, "search": search.model_copy(
        update={"cord_ids": [cord_id], "derating": derating})})
    return applied, _note(calibration, _replaced(request.cradle.friction_coefficient, search.derating))


async def check_design(pool: SolverPool, problem, outcome: dict[str, Any], calibration: dict[str, Any],
                       base_derating: float, timeout_s: float) -> dict[str, Any] | None:
    """The best design at the fitted values ± 2 standard errors (None when there is no design)."""
    design = outcome.get("design")
    if design is None:
        return None
    cord = next(c for c in problem.cords if c.id == design["cord_id"])
    try:
        base_scale = cord.force_scale(problem.temperature_c, base_derating)
    except ValueError as exc:
        raise launch_problem("invalid_input", str(exc), {"field": "environment.temperature_c"}) from None
    requirements = problem.requirements
    return await pool.run(calibration_jobs.run_calibration_check, problem.vehicle, problem.rail, cord, design,
                          base_scale, problem.include_cord_mass, outcome["required_speed_m_s"],
                          requirements.max_acceleration_g, fitted(calibration), timeout_s=timeout_s)


# -- the plot --------------------------------------------------------------------------------------------
def plot_svg(record: CalibrationRecord) -> bytes:
    """Measured against predicted: exit speeds per shot, and each time series with the model's curve."""
    shots = record.plot["shots"]
    series = [(i, s, kind) for i, s in enumerate(shots) for kind in ("travel", "acceleration") if kind in s]
    figure = Figure(figsize=(8, 4.2 + 2.6 * min(len(series), 6)), layout="constrained")
    axes = figure.subplots(1 + min(len(series), 6), 1, squeeze=False)[:, 0]
    speed = axes[0]
    index = list(range(len(shots)))
    speed.plot(index, [s["predicted_exit_speed_m_s"] for s in shots], "s", mfc="none", color="tab:blue",
               label="predicted (fitted model)")
    measured = [(i, s["measured_exit_speed_m_s"]) for i, s in enumerate(shots) if s["measured_exit_speed_m_s"]]
    if measured:
        speed.plot(*zip(*measured), "o", color="tab:red", label="measured")
    speed.set_xticks(index, [f"{i}: {s['uav_mass_kg']:g} kg\nroller {s['roller_displacement_m']:g} m"
                             for i, s in enumerate(shots)], fontsize="small")
    speed.set_ylabel("exit speed [m/s]")
    speed.grid(True, alpha=0.3)
    speed.legend(fontsize="small")
    title = record.name or f"calibration {record.id[:8]}"
    parameters = record.response["parameters"]
    speed.set_title(f"{title}: " + ", ".join(f"{n} {p['value']:.4g}" for n, p in parameters.items()))
    for axis, (i, shot, kind) in zip(axes[1:], series):
        column = "travel_m" if kind == "travel" else "acceleration_m_s2"
        axis.plot(shot["predicted"]["time_s"], shot["predicted"][column], color="tab:blue", label="predicted")
        axis.plot(shot[kind]["time_s"], shot[kind][column], "o", color="tab:red", ms=3, label="measured")
        axis.set_xlabel("time since release [s]")
        axis.set_ylabel("travel [m]" if kind == "travel" else "acceleration [m/s²]")
        axis.set_title(f"shot {i}: {kind}", fontsize="small")
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize="small")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
