"""size_catapult against an independent brute-force reference.

The reference lives in ``bench/bruteforce.py`` (shared with the latency bench)
and imports nothing from ``solver`` or ``catalog``: it restates the brief's
force model (sections 1–2) with scipy's PchipInterpolator for the cord curves,
integrates every launch with its own vectorised RK4 (in travel, on v²/2), and
searches every cord × count × cord length (grid, zoomed) × roller setting
(bracketed root of "exit speed = required speed": the gentlest admissible
preload) for the optimum of each objective (brief section 6).

For seeded random requests (small catalogues, random but physical vehicles,
rails, aero, thrust, cord mass, fixed and free lengths, all four objectives,
some infeasible) the service must

- never be worse than the reference by more than 0.5 % (min_cord_count: no
  more cords, and at equal count a peak within 0.5 %), the service's design
  being re-evaluated independently rather than taken at its word;
- return designs that meet every requirement when re-simulated both with
  ``solver.simulate.simulate`` and with the reference's own integrator
  (1e-4 relative on speed and acceleration, 1e-6 on elongation);
- say "infeasible" only when the reference finds nothing either.

Then the paper's rail (brief section 5): the Ø18 sizing, the 8 m fixed-length
window violation with its diagnosis and free-length alternative, an
impossible request, and the direction in which each objective moves the choice.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, LaunchError, Rail, Thrust, Vehicle
from solver.simulate import simulate
from solver.sizing import DesignProblem, Objective, Requirements, size_catapult


def _load_reference():
    path = Path(__file__).resolve().parents[2] / "bench" / "bruteforce.py"
    spec = importlib.util.spec_from_file_location("bench_bruteforce", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


bf = _load_reference()

G_M_S2 = 9.81                 # the project's g (brief section 3)
OBJECTIVE_RTOL = 5e-3         # the service may not be worse than the reference by more than 0.5 %
SPEED_ACCEL_RTOL = 1e-4       # re-simulated design vs requirement (relative)
STRAIN_TOL = 1e-6             # re-simulated design vs window (absolute elongation)


# -- raw cases: both the service's request and the reference's are built from these ---------------------------
@dataclass(frozen=True)
class RawCord:
    id: str
    strain: tuple[float, ...]
    force_n: tuple[float, ...]             # loading branch
    linear: bool = False                   # straight line through the two points (ForceCurve.linear)
    unloading_force_n: tuple[float, ...] | None = None   # same strains; the launch branch where given
    mass_kg_per_m: float | None = None
    min_elongation: float = 0.20
    max_elongation: float = 0.80
    rated_load_n: float | None = None
    temperature_coefficient_per_k: float | None = None
    diameter_mm: float | None = None

    def launch_force_n(self) -> tuple[float, ...]:
        return self.unloading_force_n if self.unloading_force_n is not None else self.force_n

    def force_scale(self, temperature_c: float | None, derating: float) -> float:
        """Brief/catalogue semantics: derating × (1 + k·(T − 20 °C)) where a coefficient is known."""
        scale = derating
        if temperature_c is not None and self.temperature_coefficient_per_k is not None:
            scale *= 1.0 + self.temperature_coefficient_per_k * (temperature_c - 20.0)
        return scale


@dataclass(frozen=True)
class RawCase:
    name: str
    uav_mass_kg: float
    cradle_mass_kg: float
    stall_speed_m_s: float
    stroke_m: float
    elevation_rad: float
    cord_path_length_m: float
    roller_travel_m: float
    friction_coefficient: float
    cords: tuple[RawCord, ...]
    objective: str
    max_cords: int
    cord_length_m: float | None = None
    speed_margin: float = 0.15
    max_acceleration_g: float = 10.0
    min_elongation: float = 0.20
    max_elongation: float = 0.80
    thrust_static_n: float = 0.0
    thrust_zero_speed_m_s: float | None = None
    wing_area_m2: float = 0.0
    drag_coefficient: float = 0.0
    lift_coefficient: float = 0.0
    air_density_kg_m3: float = 1.225
    include_cord_mass: bool = True
    temperature_c: float | None = None
    derating: float = 1.0

    @property
    def required_speed_m_s(self) -> float:
        return (1.0 + self.speed_margin) * self.stall_speed_m_s


def _curve(strain, force_n, linear: bool) -> ForceCurve:
    if linear:
        (e0, e1), (f0, f1) = strain, force_n
        slope = (f1 - f0) / (e1 - e0)
        return ForceCurve.linear(f0 - slope * e0, slope, e0, e1)
    return ForceCurve.from_points(strain, force_n)


def service_problem(case: RawCase, alternatives: int = 2) -> DesignProblem:
    vehicle = Vehicle(case.uav_mass_kg, case.cradle_mass_kg, case.friction_coefficient,
                      Thrust(case.thrust_static_n, case.thrust_zero_speed_m_s), case.wing_area_m2,
                      case.drag_coefficient, case.lift_coefficient, case.air_density_kg_m3)
    rail = Rail(case.stroke_m, case.elevation_rad, case.cord_path_length_m, case.roller_travel_m)
    cords = tuple(
        Cord(c.id, _curve(c.strain, c.force_n, c.linear), name=c.id, diameter_mm=c.diameter_mm,
             unloading=None if c.unloading_force_n is None else _curve(c.strain, c.unloading_force_n, c.linear),
             min_elongation=c.min_elongation, max_elongation=c.max_elongation, rated_load_n=c.rated_load_n,
             mass_kg_per_m=c.mass_kg_per_m, temperature_coefficient_per_k=c.temperature_coefficient_per_k)
        for c in case.cords)
    requirements = Requirements(case.speed_margin, case.max_acceleration_g, case.min_elongation, case.max_elongation)
    return DesignProblem(vehicle, rail, case.stall_speed_m_s, cords, requirements, Objective(case.objective),
                         case.max_cords, case.cord_length_m, alternatives, case.include_cord_mass,
                         case.temperature_c, case.derating)


def reference_request(case: RawCase) -> "bf.RefRequest":
    cords = tuple(
        bf.RefCord(c.id, bf.CurveData(c.strain, c.launch_force_n(), c.linear), c.mass_kg_per_m,
                   c.min_elongation, c.max_elongation, 1.0, c.rated_load_n,
                   c.force_scale(case.temperature_c, case.derating))
        for c in case.cords)
    return bf.RefRequest(
        mass_kg=case.uav_mass_kg + case.cradle_mass_kg, elevation_rad=case.elevation_rad,
        friction_coefficient=case.friction_coefficient, stroke_m=case.stroke_m,
        cord_path_length_m=case.cord_path_length_m, roller_travel_m=case.roller_travel_m,
        required_speed_m_s=case.required_speed_m_s, max_acceleration_g=case.max_acceleration_g, cords=cords,
        max_cords=case.max_cords, objective=case.objective, cord_length_m=case.cord_length_m,
        min_elongation=case.min_elongation, max_elongation=case.max_elongation,
        thrust_static_n=case.thrust_static_n, thrust_zero_speed_m_s=case.thrust_zero_speed_m_s,
        air_density_kg_m3=case.air_density_kg_m3, wing_area_m2=case.wing_area_m2,
        drag_coefficient=case.drag_coefficient, lift_coefficient=case.lift_coefficient,
        include_cord_mass=case.include_cord_mass)


# -- random requests -----------------------------------------------------------------------------------------------
def _random_cord(rng: np.random.Generator, ident: str, force_mid_n: float) -> RawCord:
    """A monotone rubber-like cord whose force at 50 % strain is about ``force_mid_n``."""
    kind = rng.choice(["linear", "points", "points"])
    f0_share = rng.uniform(0.25, 0.6)                 # force at zero strain / force at 50 % (Ø18: 0.40)
    if kind == "linear":
        e_lo, e_hi = rng.uniform(0.0, 0.15), rng.uniform(0.85, 1.0)
        f = lambda e: force_mid_n * (f0_share + (1 - f0_share) * e / 0.5)  # noqa: E731
        strain = (e_lo, e_hi)
        force = (f(e_lo), f(e_hi))
        linear = True
    else:
        k = int(rng.integers(3, 8))
        strain = tuple(np.round(np.linspace(rng.uniform(0.0, 0.15), rng.uniform(0.85, 1.0), k), 4))
        # mild S-shape around the line: bend < 0 gives a rubber-like plateau mid-range (softer middle,
        # stiffer ends), bend > 0 a stiffer middle; |bend| keeps the curve monotone
        bend = rng.uniform(-0.4 * (1 - f0_share), 0.3)
        e = np.asarray(strain)
        shape = f0_share + (1 - f0_share) * e / 0.5 + bend * np.tanh(4 * (e - 0.5))
        force = tuple(np.round(force_mid_n * shape, 3))
        if np.any(np.diff(force) <= 0):
            force = tuple(np.round(force_mid_n * (f0_share + (1 - f0_share) * e / 0.5), 3))
        linear = False
    unloading = None
    if not linear and rng.random() < 0.35:
        e = np.asarray(strain)
        unloading = tuple(np.round(np.asarray(force) * (0.88 + 0.12 * e / e[-1]), 3))
    mass = float(force_mid_n * 0.29 / 820.0 * rng.uniform(0.6, 1.4)) if rng.random() < 0.85 else None
    lo, hi = (0.20, 0.80) if rng.random() < 0.7 else (float(rng.uniform(0.15, 0.3)), float(rng.uniform(0.7, 0.9)))
    rated = None
    if rng.random() < 0.3:
        rated = float(np.interp(rng.uniform(0.55, 0.9), strain, force))
    temp_coeff = float(rng.uniform(-0.006, -0.001)) if rng.random() < 0.2 else None
    return RawCord(ident, strain, force, linear, unloading, mass, lo, hi, rated, temp_coeff,
                   diameter_mm=float(rng.choice([10, 12, 14, 16, 18, 20, 22])))


def random_case(seed: int, objective: str, fixed_length: bool) -> RawCase:
    rng = np.random.default_rng(seed)
    mass = rng.uniform(20.0, 120.0)
    cradle = mass * rng.uniform(0.05, 0.15)
    stall = rng.uniform(12.0, 30.0)
    stroke = rng.uniform(3.0, 8.0)
    elevation = math.radians(rng.uniform(0.0, 30.0))
    friction = rng.uniform(0.0, 0.2)
    path = stroke * rng.uniform(2.85, 3.4)
    roller_travel = rng.uniform(0.3, 1.5)
    margin = rng.uniform(0.1, 0.2)
    # the limit relative to the mean acceleration the stroke needs (peak/mean of a bungee launch is ~1.5-2)
    a_mean = ((1 + margin) * stall) ** 2 / (2 * G_M_S2 * stroke)
    a_max = float(np.clip(a_mean * rng.uniform(1.3, 3.0), 4.0, 25.0))
    aero = {}
    if rng.random() < 0.6:
        aero = dict(wing_area_m2=mass / 40.0 * rng.uniform(0.6, 1.6), drag_coefficient=rng.uniform(0.03, 0.12),
                    lift_coefficient=rng.uniform(0.2, 1.0), air_density_kg_m3=rng.uniform(1.0, 1.25))
    thrust_kind = rng.choice(["none", "constant", "linear"])
    thrust = {}
    if thrust_kind != "none":
        thrust["thrust_static_n"] = mass * G_M_S2 * rng.uniform(0.05, 0.4)
        if thrust_kind == "linear":
            thrust["thrust_zero_speed_m_s"] = stall * rng.uniform(1.8, 3.5)
    v_req = (1 + margin) * stall
    energy_j = 0.5 * mass * v_req**2 + mass * G_M_S2 * stroke * (math.sin(elevation) + friction * math.cos(elevation))
    n_cords = int(rng.integers(1, 4))
    cords = []
    for k in range(n_cords):
        typical_count = rng.uniform(1.0, 5.0)
        force_mid = energy_j / (typical_count * stroke)     # the set's mean force over the stroke ~ F(50 %)
        cords.append(_random_cord(rng, f"c{seed}-{k}", force_mid))
    window = (0.20, 0.80) if rng.random() < 0.7 else (float(rng.uniform(0.1, 0.25)), float(rng.uniform(0.7, 0.9)))
    length = None
    if fixed_length:
        lo, hi = window
        b_min = max(stroke / (hi - lo), path / (1 + hi))
        b_max = (path + 2 * roller_travel - stroke) / (1 + lo)
        # mostly inside the lengths the geometry allows, sometimes just outside (the paper's 8 m case)
        length = float(b_min + (b_max - b_min) * rng.uniform(-0.15, 1.0))
    temperature = float(rng.uniform(-20, 40)) if rng.random() < 0.3 else None
    derating = float(rng.uniform(0.85, 1.0)) if rng.random() < 0.3 else 1.0
    return RawCase(
        name=f"seed{seed}-{objective}-{'fixed' if fixed_length else 'free'}",
        uav_mass_kg=mass - cradle, cradle_mass_kg=cradle, stall_speed_m_s=stall, stroke_m=stroke,
        elevation_rad=elevation, cord_path_length_m=path, roller_travel_m=roller_travel,
        friction_coefficient=friction, cords=tuple(cords), objective=objective,
        max_cords=int(rng.integers(3, 9)), cord_length_m=length, speed_margin=margin, max_acceleration_g=a_max,
        min_elongation=window[0], max_elongation=window[1], include_cord_mass=bool(rng.random() < 0.7),
        temperature_c=temperature, derating=derating, **aero, **thrust)


OBJECTIVES = ("min_peak_acceleration", "min_cord_count", "min_stored_energy", "min_cord_mass")
RANDOM_CASES = [(seed, OBJECTIVES[seed % 4], seed % 3 == 2) for seed in range(24)]


@functools.lru_cache(maxsize=None)
def reference_best(case: RawCase):
    """The reference's optimum of ``case`` (None: it finds no design); searched once per case, as the random
    comparison and the check of the random set ask for the same ones."""
    return bf.reference_optimum(reference_request(case)).best


# -- independent checks of a service design --------------------------------------------------------------------------
def _raw_cord(case: RawCase, cord_id: str) -> RawCord:
    return next(c for c in case.cords if c.id == cord_id)


def resimulate(case: RawCase, design) -> "solver.simulate.LaunchResult":  # noqa: F821
    """solver.simulate on the service's design, with the cord set rebuilt here from the raw data."""
    raw = _raw_cord(case, design.cord_id)
    curve = _curve(raw.strain, raw.launch_force_n(), raw.linear)
    cords = CordSet(curve, design.count, design.cord_length_m, mass_kg_per_m=raw.mass_kg_per_m or 0.0,
                    force_scale=raw.force_scale(case.temperature_c, case.derating))
    problem = service_problem(case)
    launch = Launch(problem.vehicle, problem.rail, cords, design.roller_displacement_m,
                    include_cord_mass=case.include_cord_mass)
    return simulate(launch, compare_without_cord_mass=False)


def check_design(case: RawCase, design, label: str) -> "bf.RefPerformance":
    """Both integrators agree that ``design`` meets every requirement; returns the reference's evaluation."""
    request = reference_request(case)
    own = bf.evaluate(request, design.cord_id, design.count, design.cord_length_m, design.roller_displacement_m)
    broken = own.violations(request, SPEED_ACCEL_RTOL, STRAIN_TOL)
    assert not broken, f"{case.name}: {label} {design} breaks (reference integrator): {broken}"
    try:
        sim = resimulate(case, design)
    except LaunchError as err:
        pytest.fail(f"{case.name}: {label} {design} fails solver.simulate: {err.message}")
    lo, hi = own.window
    assert sim.exit_speed_m_s >= case.required_speed_m_s * (1 - SPEED_ACCEL_RTOL), (case.name, label,
                                                                                     sim.exit_speed_m_s)
    assert sim.peak_acceleration_g <= case.max_acceleration_g * (1 + SPEED_ACCEL_RTOL), (case.name, label)
    assert sim.end_elongation >= lo - STRAIN_TOL and sim.start_elongation <= hi + STRAIN_TOL, (case.name, label)
    rated = _raw_cord(case, design.cord_id).rated_load_n
    if rated is not None:
        assert sim.max_cord_force_n <= rated * (1 + SPEED_ACCEL_RTOL), (case.name, label, sim.max_cord_force_n, rated)
    # The two integrators describe the same launch.
    assert sim.exit_speed_m_s == pytest.approx(own.exit_speed_m_s, rel=1e-5)
    assert sim.peak_acceleration_g == pytest.approx(own.peak_acceleration_g, rel=1e-5)
    return own


def _describe(case: RawCase, service, reference) -> str:
    return (f"\ncase {case}\nservice: {service}\nreference: {reference}")


# -- the random comparison -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed,objective,fixed", RANDOM_CASES,
                         ids=[f"seed{s}-{o}-{'fixed' if f else 'free'}" for s, o, f in RANDOM_CASES])
def test_service_matches_brute_force(seed, objective, fixed):
    case = random_case(seed, objective, fixed)
    reference = reference_best(case)
    outcome = size_catapult(service_problem(case))
    if not outcome.success:
        assert outcome.status == "infeasible"
        assert outcome.diagnosis is not None and outcome.diagnosis.message
        assert reference is None, "service says infeasible but the reference found a design" + _describe(
            case, outcome.message, reference)
        if outcome.free_length_alternative is not None:
            check_design(replace(case, cord_length_m=None), outcome.free_length_alternative.design,
                         "free-length alternative")
        return
    best = check_design(case, outcome.best.design, "best")
    for k, alt in enumerate(outcome.alternatives):
        other = check_design(case, alt.design, f"alternative {k}")
        # alternatives are feasible and not better than the best
        if objective == "min_cord_count":
            assert (other.count, other.peak_acceleration_g * (1 + 1e-6)) >= (best.count, best.peak_acceleration_g)
        else:
            assert other.objective(objective) >= best.objective(objective) * (1 - 1e-6)
    # The reported objective value is what the design does.
    assert outcome.best.objective_value == pytest.approx(best.objective(objective), rel=1e-4)
    if reference is None:
        return  # the service found a (verified) design the conservative reference did not
    detail = _describe(case, outcome.best.design, reference)
    if objective == "min_cord_count":
        assert best.count <= reference.count, detail
        if best.count == reference.count:
            assert best.peak_acceleration_g <= reference.peak_acceleration_g * (1 + OBJECTIVE_RTOL), detail
    else:
        assert best.objective(objective) <= reference.objective_value * (1 + OBJECTIVE_RTOL), detail


def test_random_set_covers_the_space():
    """The seeded set spans what the issue asks for (a guard against a generator that drifts)."""
    cases = [random_case(*c) for c in RANDOM_CASES]
    assert len(cases) >= 20
    assert {c.objective for c in cases} == set(OBJECTIVES)
    assert any(c.cord_length_m is None for c in cases) and any(c.cord_length_m is not None for c in cases)
    assert all(20.0 <= c.uav_mass_kg + c.cradle_mass_kg <= 120.0 for c in cases)
    assert all(12.0 <= c.stall_speed_m_s <= 30.0 and 3.0 <= c.stroke_m <= 8.0 for c in cases)
    assert all(0 <= math.degrees(c.elevation_rad) <= 30 and 0 <= c.friction_coefficient <= 0.2 for c in cases)
    assert all(1 <= len(c.cords) <= 3 and c.max_cords <= 8 for c in cases)
    assert any(c.wing_area_m2 > 0 for c in cases) and any(c.wing_area_m2 == 0 for c in cases)
    assert any(c.thrust_zero_speed_m_s is not None for c in cases)
    assert any(c.thrust_static_n > 0 and c.thrust_zero_speed_m_s is None for c in cases)
    assert any(c.thrust_static_n == 0 for c in cases)
    assert any(c.include_cord_mass for c in cases) and any(not c.include_cord_mass for c in cases)
    infeasible = [c for c in cases if reference_best(c) is None]
    assert 2 <= len(infeasible) <= len(cases) - 10


# -- the paper's rail (brief section 5) -----------------------------------------------------------------------------
#: The paper's Ø18 cord: its catalogue points (a straight line, 0.98 daN per % plus 33 daN) and mass per metre.
SANDOW_18 = RawCord("sandow-18", (0.2, 0.5, 0.8), (526.0, 820.0, 1114.0), mass_kg_per_m=0.29, diameter_mm=18.0)


def paper_case(**changes) -> RawCase:
    """70 kg (65 UAV + 5 cradle), L = 5 m, path 14.5 m, roller travel 1 m, T = 250 N, μ = 0.1, 15°, stall 18.7 m/s."""
    base = RawCase(name="paper", uav_mass_kg=65.0, cradle_mass_kg=5.0, stall_speed_m_s=18.7, stroke_m=5.0,
                   elevation_rad=math.radians(15.0), cord_path_length_m=14.5, roller_travel_m=1.0,
                   friction_coefficient=0.1, cords=(SANDOW_18,), objective="min_peak_acceleration", max_cords=8,
                   thrust_static_n=250.0)
    return replace(base, **changes)


def test_paper_rail_free_length_is_sized_within_the_window():
    case = paper_case()
    assert case.required_speed_m_s == pytest.approx(21.505, rel=1e-12)
    outcome = size_catapult(service_problem(case))
    assert outcome.success and outcome.status == "optimal"
    design = outcome.best.design
    own = check_design(case, design, "best")
    assert own.exit_speed_m_s >= 21.505 * (1 - SPEED_ACCEL_RTOL)
    assert own.peak_acceleration_g <= 10.0 * (1 + SPEED_ACCEL_RTOL)
    assert 0.20 - STRAIN_TOL <= own.end_elongation <= own.start_elongation <= 0.80 + STRAIN_TOL
    # as good as the brute force
    reference = bf.reference_optimum(reference_request(case)).best
    assert reference is not None
    assert own.peak_acceleration_g <= reference.peak_acceleration_g * (1 + OBJECTIVE_RTOL)

    # Margins: every requirement is reported, with values that match an independent evaluation,
    # satisfied, and flagged binding exactly where the design sits on the limit.
    margins = {m.name: m for m in outcome.best.margins}
    assert {"exit_speed", "peak_acceleration", "end_elongation", "start_elongation", "roller_travel"} <= set(margins)
    expected = {
        "exit_speed": (own.exit_speed_m_s, 21.505, +1),
        "peak_acceleration": (own.peak_acceleration_g, 10.0, -1),
        "end_elongation": (own.end_elongation, 0.20, +1),
        "start_elongation": (own.start_elongation, 0.80, -1),
        "roller_travel": (design.roller_displacement_m, 1.0, -1),
    }
    for name, (value, limit, sense) in expected.items():
        m = margins[name]
        assert m.value == pytest.approx(value, rel=1e-5, abs=1e-9), name
        assert m.limit == pytest.approx(limit, rel=1e-12), name
        assert m.margin == pytest.approx(sense * (value - limit), rel=1e-4, abs=1e-6), name
        assert m.margin >= -1e-6 * abs(limit), name
        if m.binding:
            assert abs(m.relative_margin) < 1e-2, name
        else:
            assert m.relative_margin > 1e-4, name
    # The brute force's optimum ends the stroke on the 20 % floor with the roller at its travel,
    # well above the required speed (it is the window, not the speed, that sets the preload):
    assert reference.exit_speed_m_s > 1.02 * 21.505
    ref_perf = bf.evaluate(reference_request(case), reference.cord_id, reference.count, reference.cord_length_m,
                           reference.roller_displacement_m)
    assert ref_perf.end_elongation == pytest.approx(0.20, abs=1e-9)
    assert reference.roller_displacement_m == pytest.approx(1.0, abs=1e-9)
    assert margins["end_elongation"].binding and margins["roller_travel"].binding
    assert not margins["exit_speed"].binding and not margins["peak_acceleration"].binding


def test_paper_rail_with_8_m_cords_breaks_the_window_and_offers_a_free_length():
    case = paper_case(cord_length_m=8.0)
    outcome = size_catapult(service_problem(case))
    assert not outcome.success and outcome.status == "infeasible"
    assert bf.reference_optimum(reference_request(case)).best is None
    # The stroke takes L/b of stretch; the window allows hi − lo (computed here, not read from the service).
    stretch, width, b_needed = 5.0 / 8.0, 0.80 - 0.20, 5.0 / (0.80 - 0.20)
    assert stretch == pytest.approx(0.625) and width == pytest.approx(0.60)
    diagnosis = outcome.diagnosis
    assert "elongation_window" in diagnosis.binding
    message = diagnosis.message
    assert f"{100 * stretch:.1f}" in message.replace(" %", "%")          # 62.5 %
    assert f"{100 * width:.0f}%" in message.replace(" %", "%")           # 60 %
    assert f"{b_needed:.3f}" in message                                  # b ≥ L/(hi − lo) = 8.333 m
    assert any(f"{b_needed:.3f}" in s for s in diagnosis.suggestions)
    alternative = outcome.free_length_alternative
    assert alternative is not None
    free = replace(case, cord_length_m=None)
    own = check_design(free, alternative.design, "free-length alternative")
    assert alternative.design.cord_length_m >= b_needed - 1e-6
    assert 0.20 - STRAIN_TOL <= own.end_elongation and own.start_elongation <= 0.80 + STRAIN_TOL


def test_impossible_request_is_diagnosed_with_computed_quantities():
    case = paper_case(stall_speed_m_s=40.0)
    outcome = size_catapult(service_problem(case))
    assert not outcome.success and outcome.status == "infeasible"
    assert bf.reference_optimum(reference_request(case)).best is None
    v_req = 1.15 * 40.0
    stroke_needed = v_req**2 / (2 * 10.0 * G_M_S2)          # average acceleration can't exceed the peak
    assert stroke_needed > case.stroke_m
    diagnosis = outcome.diagnosis
    assert diagnosis.quantities["required_speed_m_s"] == pytest.approx(v_req, rel=1e-12)
    assert diagnosis.quantities["stroke_needed_at_acceleration_limit_m"] == pytest.approx(stroke_needed, rel=1e-9)
    assert "stroke" in diagnosis.binding
    assert f"{stroke_needed:.2f}" in diagnosis.message
    assert diagnosis.suggestions and any(f"{stroke_needed:.2f}" in s for s in diagnosis.suggestions)
    # the acceleration the stroke would need instead
    assert any(f"{v_req**2 / (2 * case.stroke_m * G_M_S2):.2f}" in s for s in diagnosis.suggestions)
    fastest = diagnosis.quantities.get("fastest_allowed_exit_speed_m_s")
    if fastest is not None:
        assert fastest < v_req


def _synthetic_scaled_cord(diameter_mm: float) -> RawCord:
    """Synthetic test cord: the Ø18 line scaled by (d/18)² in force and mass (not catalogue data)."""
    k = (diameter_mm / 18.0) ** 2
    return RawCord(f"synthetic-{diameter_mm:g}", SANDOW_18.strain, tuple(f * k for f in SANDOW_18.force_n),
                   mass_kg_per_m=0.29 * k, diameter_mm=diameter_mm)


def test_each_objective_moves_the_choice_its_way():
    cords = (_synthetic_scaled_cord(12.0), SANDOW_18, _synthetic_scaled_cord(24.0))
    metrics = ("min_peak_acceleration", "min_cord_count", "min_stored_energy", "min_cord_mass")
    got: dict[str, bf.RefPerformance] = {}
    ref: dict[str, bf.RefDesign] = {}
    for objective in metrics:
        case = paper_case(cords=cords, objective=objective, max_cords=12)
        outcome = size_catapult(service_problem(case))
        assert outcome.success, objective
        got[objective] = check_design(case, outcome.best.design, objective)
        ref[objective] = bf.reference_optimum(reference_request(case)).best
    # Each answer is the best of the four answers by its own measure.
    for own_objective in metrics:
        for other in metrics:
            mine, theirs = got[own_objective].objective(own_objective), got[other].objective(own_objective)
            assert mine <= theirs * (1 + 1e-3), (own_objective, other, mine, theirs)
    # The brute force says these choices really differ on this rail, and the service moves the same way.
    assert ref["min_cord_count"].count < ref["min_peak_acceleration"].count
    assert got["min_cord_count"].count < got["min_peak_acceleration"].count
    assert ref["min_cord_mass"].cord_mass_kg < 0.95 * ref["min_peak_acceleration"].cord_mass_kg
    assert got["min_cord_mass"].cord_mass_kg < 0.95 * got["min_peak_acceleration"].cord_mass_kg
    assert got["min_peak_acceleration"].peak_acceleration_g < 0.97 * got["min_cord_mass"].peak_acceleration_g
    assert got["min_peak_acceleration"].peak_acceleration_g < 0.97 * got["min_cord_count"].peak_acceleration_g
    assert got["min_stored_energy"].stored_energy_j < 0.97 * got["min_cord_count"].stored_energy_j
    assert got["min_stored_energy"].stored_energy_j < 0.97 * got["min_cord_mass"].stored_energy_j
    # fewest cords means thicker cords here; the gentlest launch spreads the work over more, thinner ones
    thick = {c.id: c.diameter_mm for c in cords}
    assert thick[got["min_cord_count"].cord_id] > thick[got["min_peak_acceleration"].cord_id]
