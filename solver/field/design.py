"""A built catapult as the field tools see it: cord type, count and length fixed, roller free.

:class:`FieldDesign` is the one input of the setting chart, the
sensitivities and the engine-out check. It is usually made from a sizing
answer with :meth:`FieldDesign.from_sizing`. Everything is SI; the cords'
force is scaled for temperature and ageing by
:meth:`catalog.cord.Cord.force_scale`.

Roller geometry (:mod:`solver.geometry`): a window ``[lo, hi]`` and the
roller travel ``d_max`` allow

    max(0, ((1 + lo)·b + L − P0)/2)  ≤  d  ≤  min(d_max, ((1 + hi)·b − P0)/2)
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field

from catalog.cord import Cord
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.limits import MAX_CORD_COUNT, MAX_DERATING, TEMPERATURE_RANGE_C
from solver.geometry import roller_ceiling_m, roller_floor_m
from solver.sizing.problem import DesignChoice, DesignProblem, Requirements


def invalid(field_name: str, message: str) -> LaunchError:
    """An ``invalid_input`` :class:`~solver.domain.LaunchError` (a ``ValueError``) naming the field."""
    return LaunchError("invalid_input", f"{field_name}: {message}", field=field_name)


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class RollerRange:
    """The rear-roller settings a cord length allows on a rail [m], and what limits them.

    Attributes
    ----------
    floor_m : float
        Least setting: the end elongation reaches the window's floor ``lo`` (or 0, roller at home) [m].
    ceiling_m : float
        Greatest setting: the roller travel or the window's top ``hi``, whichever comes first [m].
    ceiling_limit : str
        ``"roller_travel"`` or ``"start_elongation"``: what sets ``ceiling_m``.
    data_ceiling_m : float
        Greatest setting the cord's curve data (and its absolute strain limit) cover,
        ignoring the window and the travel [m]; beyond it nothing can be simulated.
    window : tuple of float
        ``(lo, hi)`` elongation window [-].
    """

    floor_m: float
    ceiling_m: float
    ceiling_limit: str
    data_ceiling_m: float
    window: tuple[float, float]

    @property
    def empty(self) -> bool:
        return self.floor_m > self.ceiling_m + 1e-12


@dataclass(frozen=True)
class FieldDesign:
    """A catapult as built: vehicle, rail, ``count`` cords of one type cut to ``cord_length_m``.

    Parameters
    ----------
    vehicle : Vehicle
        Nominal UAV and cradle; field tools replace ``uav_mass_kg`` (and the thrust) per case.
    rail : Rail
        Stroke, elevation, cord path at the locked start [m] and roller travel [m].
    cord : Cord
        The cord type (its ``temperature_coefficient_per_k`` drives temperature effects).
    count : int
        Number of cords [-].
    cord_length_m : float
        Un-stretched cord length ``b`` [m].
    stall_speed_m_s : float
        Stall speed of the UAV [m/s] (at ``stall_speed_reference_mass_kg`` when that is given).
    roller_displacement_m : float, default 0
        The design's rear-roller setting ``d`` [m] (sensitivities and engine-out use it).
    requirements : Requirements
        Speed margin, acceleration limit [g] and elongation window.
    temperature_c : float or None
        The design's temperature [°C]; None: the catalogue force unchanged (except ``derating``).
    derating : float, default 1
        Ageing factor on the cord force [-].
    include_cord_mass : bool, default True
        Use ``m_eff = m + m_cords/3`` (physics brief, section 2).
    stall_speed_reference_mass_kg : float or None
        If given, the stall speed scales as ``√(m_UAV / this)`` [kg] (lift = weight at stall);
        None: the same stall speed for every UAV mass.
    """

    vehicle: Vehicle
    rail: Rail
    cord: Cord
    count: int
    cord_length_m: float
    stall_speed_m_s: float
    roller_displacement_m: float = 0.0
    requirements: Requirements = field(default_factory=Requirements)
    temperature_c: float | None = None
    derating: float = 1.0
    include_cord_mass: bool = True
    stall_speed_reference_mass_kg: float | None = None

    def __post_init__(self) -> None:
        whole = not isinstance(self.count, bool) and isinstance(self.count, numbers.Integral)
        if not whole or not 1 <= self.count <= MAX_CORD_COUNT:
            raise invalid("field_design.count", f"must be an integer in [1, {MAX_CORD_COUNT}] (got {self.count!r})")
        object.__setattr__(self, "count", int(self.count))
        if not (_finite(self.cord_length_m) and self.cord_length_m > 0):
            raise invalid("field_design.cord_length_m", f"must be finite and > 0 m (got {self.cord_length_m!r})")
        if not (_finite(self.stall_speed_m_s) and self.stall_speed_m_s > 0):
            raise invalid("field_design.stall_speed_m_s", f"must be finite and > 0 m/s (got {self.stall_speed_m_s!r})")
        d = self.roller_displacement_m
        if not (_finite(d) and 0 <= d <= self.rail.roller_travel_m + 1e-12):
            raise invalid("field_design.roller_displacement_m",
                          f"must lie in [0, {self.rail.roller_travel_m:g}] m, the rail's roller travel (got {d!r})")
        t_lo, t_hi = TEMPERATURE_RANGE_C
        if self.temperature_c is not None and not (_finite(self.temperature_c) and t_lo <= self.temperature_c <= t_hi):
            raise invalid("field_design.temperature_c", f"must lie in [{t_lo:g}, {t_hi:g}] °C "
                                                        f"(got {self.temperature_c!r})")
        if not (_finite(self.derating) and 0 < self.derating <= MAX_DERATING):
            raise invalid("field_design.derating", f"must lie in (0, {MAX_DERATING:g}] (got {self.derating!r})")
        ref = self.stall_speed_reference_mass_kg
        if ref is not None and not (_finite(ref) and ref > 0):
            raise invalid("field_design.stall_speed_reference_mass_kg", f"must be finite and > 0 kg, or omitted (got {ref!r})")
        self.force_scale()  # raises where the temperature makes the force non-positive

    # -- construction ---------------------------------------------------------
    @classmethod
    def from_sizing(cls, problem: DesignProblem, choice: DesignChoice,
                    stall_speed_reference_mass_kg: float | None = None) -> "FieldDesign":
        """The design a sizing run chose, with the request's vehicle, rail, requirements and environment.

        Parameters
        ----------
        problem : DesignProblem
            The sizing request; its ``cords`` must contain ``choice.cord_id``.
        choice : DesignChoice
            ``outcome.best.design`` (or an alternative's).
        """
        cord = next((c for c in problem.cords if c.id == choice.cord_id), None)
        if cord is None:
            raise invalid("design_choice.cord_id", f"cord {choice.cord_id!r} is not among the request's cords "
                                            f"{[c.id for c in problem.cords]}: pass the problem the design came from")
        return cls(vehicle=problem.vehicle, rail=problem.rail, cord=cord, count=choice.count,
                   cord_length_m=choice.cord_length_m, stall_speed_m_s=problem.stall_speed_m_s,
                   roller_displacement_m=min(choice.roller_displacement_m, problem.rail.roller_travel_m),
                   requirements=problem.requirements, temperature_c=problem.temperature_c,
                   derating=problem.derating, include_cord_mass=problem.include_cord_mass,
                   stall_speed_reference_mass_kg=stall_speed_reference_mass_kg)

    # -- what the field tools ask ---------------------------------------------
    @property
    def uav_mass_kg(self) -> float:
        return self.vehicle.uav_mass_kg

    @property
    def window(self) -> tuple[float, float]:
        """Elongation window ``(lo, hi)`` [-]: the request's and the cord's, inside the curve data."""
        return self.cord.window(self.requirements.min_elongation, self.requirements.max_elongation)

    def force_scale(self, temperature_c: float | None = None) -> float:
        """Factor on the catalogue cord force at ``temperature_c`` [°C] (None: the design's) [-]."""
        t = self.temperature_c if temperature_c is None else temperature_c
        try:
            return self.cord.force_scale(t, self.derating)
        except ValueError as exc:
            raise invalid("field_design.temperature_c", f"{exc}: choose a temperature nearer "
                                                       f"{self.cord.reference_temperature_c:g} °C") from None

    def stall_speed_at(self, uav_mass_kg: float | None = None) -> float:
        """Stall speed [m/s] of the UAV at ``uav_mass_kg`` [kg] (None: the design's mass)."""
        m = self.vehicle.uav_mass_kg if uav_mass_kg is None else uav_mass_kg
        ref = self.stall_speed_reference_mass_kg
        return self.stall_speed_m_s if ref is None else self.stall_speed_m_s * math.sqrt(m / ref)

    def required_speed_m_s(self, uav_mass_kg: float | None = None) -> float:
        """``(1 + margin)·v_stall`` [m/s] at ``uav_mass_kg`` [kg]."""
        return (1.0 + self.requirements.speed_margin) * self.stall_speed_at(uav_mass_kg)

    def roller_range(self) -> RollerRange:
        """The rear-roller settings the window and the travel allow for this cord length."""
        lo, hi = self.window
        b, L = self.cord_length_m, self.rail.stroke_m
        P0, dmax = self.rail.cord_path_length_m, self.rail.roller_travel_m
        floor = max(0.0, roller_floor_m(b, lo, L, P0))
        top_window = roller_ceiling_m(b, hi, P0)
        ceiling, limit = (dmax, "roller_travel") if dmax <= top_window else (top_window, "start_elongation")
        curve = self.cord.launch_curve()
        data_top = roller_ceiling_m(b, min(curve.strain_max, self.cord.strain_limit), P0)
        return RollerRange(floor, ceiling, limit, data_top, (lo, hi))

    def vehicle_at(self, uav_mass_kg: float | None = None, thrust: Thrust | None = None) -> Vehicle:
        """The vehicle with another UAV mass [kg] and/or thrust."""
        changes = {}
        if uav_mass_kg is not None:
            if not (_finite(uav_mass_kg) and uav_mass_kg > 0):
                raise invalid("vehicle.uav_mass_kg", f"must be finite and > 0 kg (got {uav_mass_kg!r})")
            changes["uav_mass_kg"] = float(uav_mass_kg)
        if thrust is not None:
            changes["thrust"] = thrust
        return dataclasses.replace(self.vehicle, **changes) if changes else self.vehicle

    def cord_set(self, temperature_c: float | None = None) -> CordSet:
        """The cords at ``temperature_c`` [°C] (None: the design's)."""
        return CordSet(self.cord.launch_curve(), self.count, self.cord_length_m,
                       mass_kg_per_m=self.cord.mass_kg_per_m or 0.0,
                       force_scale=self.force_scale(temperature_c), strain_limit=self.cord.strain_limit,
                       loading_curve=self.cord.loading)

    def launch(self, uav_mass_kg: float | None = None, temperature_c: float | None = None,
               roller_displacement_m: float | None = None, thrust: Thrust | None = None,
               rail: Rail | None = None) -> Launch:
        """The launch at another mass [kg], temperature [°C], roller setting [m] or thrust (None: the design's)."""
        d = self.roller_displacement_m if roller_displacement_m is None else roller_displacement_m
        return Launch(self.vehicle_at(uav_mass_kg, thrust), self.rail if rail is None else rail,
                      self.cord_set(temperature_c), d, include_cord_mass=self.include_cord_mass)

    def with_roller(self, roller_displacement_m: float) -> "FieldDesign":
        return dataclasses.replace(self, roller_displacement_m=roller_displacement_m)

    def summary(self) -> str:
        return f"{self.count} × {self.cord.id}, b = {self.cord_length_m:.3f} m"
