"""API request blocks → the solver's dataclasses (degrees → radians, cords resolved).

Construction validates: the solver's dataclasses raise
:class:`~solver.domain.LaunchError` (``invalid_input``, naming the field)
for anything the schemas let through, and that becomes a 422 problem.
"""

from __future__ import annotations

import math

from catalog.cord import DEFAULT_MAX_ELONGATION, DEFAULT_MIN_ELONGATION, Cord
from catalog.curves import ForceCurve
from catalog.loader import Catalog, UnknownCordError

from app.core.errors import Problem
from app.schemas.designs import DesignRequest
from app.schemas.inputs import CatalogCordRef, CordChoice, Cradle, Environment, LinearCord, RailGeometry, Uav
from app.schemas.simulations import Configuration, SimulationRequest
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.field.compliance import RequirementsSheet
from solver.sizing.problem import DesignProblem, Objective, Requirements

INLINE_CORD_ID = "inline"


def thrust(uav: Uav) -> Thrust:
    if uav.thrust is None:
        return Thrust()
    if uav.thrust.kind == "constant":
        return Thrust(static_n=uav.thrust.thrust_n)
    return Thrust(static_n=uav.thrust.static_thrust_n, zero_thrust_speed_m_s=uav.thrust.zero_thrust_speed_m_s)


def vehicle(uav: Uav, cradle: Cradle, environment: Environment) -> Vehicle:
    return Vehicle(
        uav_mass_kg=uav.mass_kg, cradle_mass_kg=cradle.mass_kg, friction_coefficient=cradle.friction_coefficient,
        thrust=thrust(uav), wing_area_m2=uav.wing_area_m2, drag_coefficient=uav.drag_coefficient,
        lift_coefficient=uav.lift_coefficient, air_density_kg_m3=environment.air_density_kg_m3,
    )


def rail(geometry: RailGeometry) -> Rail:
    return Rail(stroke_m=geometry.stroke_m, elevation_rad=math.radians(geometry.elevation_deg),
                cord_path_length_m=geometry.cord_path_length_m, roller_travel_m=geometry.roller_travel_m)


def unknown_cord(exc: UnknownCordError, location: list[str | int]) -> Problem:
    field = ".".join(str(p) for p in location)
    return Problem(422, exc.message, slug="unknown-cord", title="Unknown cord",
                   errors=[{"location": ["body", *location], "field": field, "reason": exc.message,
                            "type": "unknown_cord", "input": exc.cord_id}])


def catalog_cords(catalog: Catalog, cord_ids: list[str], location: list[str | int]) -> tuple[Cord, ...]:
    """The catalogue's cords with these ids; an unknown id is a 422 naming its position."""
    cords = []
    for index, cord_id in enumerate(cord_ids):
        try:
            cords.append(catalog.get(cord_id))
        except UnknownCordError as exc:
            raise unknown_cord(exc, [*location, index]) from None
    return tuple(cords)


def inline_cord(choice: CordChoice) -> Cord:
    """A cord given in the request body (strain range of a linear cord: 0 … 1)."""
    if isinstance(choice, LinearCord):
        loading = ForceCurve.linear(choice.force_at_zero_n, choice.force_per_unit_strain_n, 0.0, 1.0)
        return Cord(id=INLINE_CORD_ID, name="inline linear cord", loading=loading,
                    mass_kg_per_m=choice.mass_kg_per_m)
    loading = ForceCurve.from_points(choice.elongation, choice.force_n)
    unloading = (ForceCurve.from_points(choice.elongation, choice.unloading_force_n)
                 if choice.unloading_force_n is not None else None)
    lo, hi = loading.strain_min, loading.strain_max
    return Cord(id=INLINE_CORD_ID, name="inline tabulated cord", loading=loading, unloading=unloading,
                mass_kg_per_m=choice.mass_kg_per_m,
                min_elongation=max(DEFAULT_MIN_ELONGATION, lo), max_elongation=min(DEFAULT_MAX_ELONGATION, hi))


def resolve_cord(choice: CordChoice, catalog: Catalog) -> Cord:
    if isinstance(choice, CatalogCordRef):
        try:
            return catalog.get(choice.id)
        except UnknownCordError as exc:
            raise unknown_cord(exc, ["configuration", "cord", "id"]) from None
    return inline_cord(choice)


def cord_set(cord: Cord, configuration: Configuration, temperature_c: float | None) -> CordSet:
    try:
        force_scale = cord.force_scale(temperature_c, configuration.derating)
    except ValueError as exc:
        raise LaunchError("invalid_input", str(exc), field="environment.temperature_c") from None
    return CordSet(
        curve=cord.launch_curve(), count=configuration.count, length_m=configuration.cord_length_m,
        mass_kg_per_m=cord.mass_kg_per_m or 0.0, force_scale=force_scale, strain_limit=cord.strain_limit,
        loading_curve=cord.loading,
    )


def launch(request: SimulationRequest, cord: Cord) -> Launch:
    configuration = request.configuration
    return Launch(
        vehicle=vehicle(request.uav, request.cradle, request.environment),
        rail=rail(request.rail),
        cords=cord_set(cord, configuration, request.environment.temperature_c),
        roller_displacement_m=configuration.roller_displacement_m,
        include_cord_mass=configuration.include_cord_mass,
    )


def design_problem(request: DesignRequest, cords: tuple[Cord, ...], time_limit_s: float) -> DesignProblem:
    req, search = request.requirements, request.search
    return DesignProblem(
        vehicle=vehicle(request.uav, request.cradle, request.environment),
        rail=rail(request.rail),
        stall_speed_m_s=request.uav.stall_speed_m_s,
        cords=cords,
        requirements=Requirements(speed_margin=req.speed_margin, max_acceleration_g=req.max_acceleration_g,
                                  min_elongation=req.min_elongation, max_elongation=req.max_elongation),
        # The Pareto search weighs every objective; the problem's own is the gentlest launch, which it lists first.
        objective=(Objective.MIN_PEAK_ACCELERATION if search.objective == "pareto"
                   else Objective(search.objective.value)),
        max_cords=search.max_cords,
        cord_length_m=search.cord_length_m,
        alternatives=search.alternatives,
        include_cord_mass=search.include_cord_mass,
        temperature_c=request.environment.temperature_c,
        derating=search.derating,
        time_limit_s=time_limit_s,
    )


def requirements_sheet(request: DesignRequest) -> RequirementsSheet | None:
    """The request's requirements sheet for the solver, or None when it has none."""
    sheet = request.requirements_sheet
    if sheet is None:
        return None
    return RequirementsSheet(**{name: tuple(value) if isinstance(value, list) else value
                                for name, value in sheet.model_dump().items()})
