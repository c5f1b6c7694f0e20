"""The simulator against an independent adaptive integration (scipy DOP853).

The reference below restates the brief's section 2 force model from scratch:
it does not call solver.forces, solver.integrator or the catalog's curve
evaluation. The cord curve is scipy's PchipInterpolator on the same points
(an independent implementation of the monotone cubic). Cases cover tabulated
nonlinear cords (some launched on an unloading branch), aero with lift
unloading the cradle, linear thrust T0·(1 − v/vs) and the cord-mass
correction m_eff = m + n·b·(mass per metre)/3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.optimize import minimize_scalar

from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.simulate import simulate

G_M_S2 = 9.81  # the g of the project (README, brief section 3)
RTOL = 1e-5


@dataclass(frozen=True)
class Case:
    """Raw inputs of one launch (SI units); both the simulator and the reference are built from these."""

    name: str
    uav_mass_kg: float
    cradle_mass_kg: float
    friction_coefficient: float
    thrust_static_n: float
    thrust_zero_speed_m_s: float | None
    wing_area_m2: float
    drag_coefficient: float
    lift_coefficient: float
    air_density_kg_m3: float
    stroke_m: float
    elevation_rad: float
    cord_path_length_m: float
    roller_travel_m: float
    roller_displacement_m: float
    cord_count: int
    cord_length_m: float
    cord_mass_kg_per_m: float
    force_scale: float
    loading_strain: tuple[float, ...]
    loading_force_n: tuple[float, ...]
    unloading_strain: tuple[float, ...] | None = None
    unloading_force_n: tuple[float, ...] | None = None
    include_cord_mass: bool = True

    # The launch runs on the unloading branch where the cord has one.
    @property
    def launch_strain(self) -> tuple[float, ...]:
        return self.unloading_strain if self.unloading_strain is not None else self.loading_strain

    @property
    def launch_force_n(self) -> tuple[float, ...]:
        return self.unloading_force_n if self.unloading_force_n is not None else self.loading_force_n

    def launch(self) -> Launch:
        thrust = Thrust(self.thrust_static_n, self.thrust_zero_speed_m_s)
        vehicle = Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient, thrust,
                          self.wing_area_m2, self.drag_coefficient, self.lift_coefficient, self.air_density_kg_m3)
        rail = Rail(self.stroke_m, self.elevation_rad, self.cord_path_length_m, self.roller_travel_m)
        curve = ForceCurve.from_points(self.launch_strain, self.launch_force_n)
        cords = CordSet(curve, self.cord_count, self.cord_length_m, self.cord_mass_kg_per_m, self.force_scale)
        return Launch(vehicle, rail, cords, self.roller_displacement_m, self.include_cord_mass)


@dataclass
class Reference:
    exit_speed_m_s: float
    launch_time_s: float
    initial_acceleration_m_s2: float
    final_acceleration_m_s2: float
    thrust_work_j: float
    friction_work_j: float
    drag_work_j: float
    stored_energy_j: float
    peak_cord_force_per_cord_n: float
    lift_off_travel_m: float | None
    peak_acceleration_m_s2: float
    #: travel [m] and acceleration [m/s²] at the ``sample_times_s`` asked for (from the dense solution)
    sampled_travel_m: np.ndarray | None = None
    sampled_acceleration_m_s2: np.ndarray | None = None


def reference_launch(case: Case, include_cord_mass: bool | None = None,
                     strain_points=None, force_points_n=None, sample_times_s=None) -> Reference:
    """Brief section 2, integrated by DOP853 to s = L (terminal event); optionally sampled at times before it."""
    include = case.include_cord_mass if include_cord_mass is None else include_cord_mass
    strain_pts = np.asarray(case.launch_strain if strain_points is None else strain_points, dtype=float)
    force_pts = np.asarray(case.launch_force_n if force_points_n is None else force_points_n, dtype=float)
    pchip = PchipInterpolator(strain_pts, force_pts, extrapolate=False)
    slope = pchip.derivative()
    strain_lo, strain_hi = float(strain_pts[0]), float(strain_pts[-1])

    m = case.uav_mass_kg + case.cradle_mass_kg
    n, b = case.cord_count, case.cord_length_m
    m_eff = m + (n * b * case.cord_mass_kg_per_m / 3.0 if include else 0.0)
    start_path = case.cord_path_length_m + 2.0 * case.roller_displacement_m
    weight = m * G_M_S2
    sin_a, cos_a = math.sin(case.elevation_rad), math.cos(case.elevation_rad)
    half_rho_s = 0.5 * case.air_density_kg_m3 * case.wing_area_m2
    L = case.stroke_m

    def strain(s):
        return (start_path - s - b) / b

    def cord_force_per_cord(s):
        eps = strain(s)
        if np.ndim(eps):             # the dense samples, at once: each inside the data, or one by one as below
            inside = (strain_lo <= eps) & (eps <= strain_hi)
            if np.all(inside):
                return case.force_scale * pchip(eps)
            return np.array([cord_force_per_cord(x) for x in s])
        if strain_lo <= eps <= strain_hi:
            return case.force_scale * float(pchip(eps))
        if s <= L:
            raise AssertionError(f"reference left the curve's data at strain {eps} before the rail end")
        # Only the integrator's trial stages past the rail end land here (the step that
        # straddles s = L): continue the curve linearly with its end slope (C¹).
        edge = strain_lo if eps < strain_lo else strain_hi
        return case.force_scale * float(pchip(edge) + slope(edge) * (eps - edge))

    def thrust(v):
        if case.thrust_zero_speed_m_s is None:
            return case.thrust_static_n
        return case.thrust_static_n * (1.0 - v / case.thrust_zero_speed_m_s)

    def normal(v):
        return np.maximum(weight * cos_a - half_rho_s * v * v * case.lift_coefficient, 0.0)

    def drag(v):
        return half_rho_s * v * v * case.drag_coefficient

    def acceleration(s, v):
        net = (n * cord_force_per_cord(s) + thrust(v) - weight * sin_a
               - case.friction_coefficient * normal(v) - drag(v))
        return net / m_eff

    def rhs(t, y):
        s, v = y[0], y[1]
        return [v, acceleration(s, v), thrust(v) * v, case.friction_coefficient * normal(v) * v, drag(v) * v]

    def reaches_end(t, y):
        return y[0] - L

    reaches_end.terminal = True
    reaches_end.direction = 1

    def lifts_off(t, y):
        return weight * cos_a - half_rho_s * y[1] ** 2 * case.lift_coefficient

    lifts_off.terminal = False
    lifts_off.direction = -1

    sol = solve_ivp(rhs, (0.0, 20.0), [0.0] * 5, method="DOP853", rtol=1e-10, atol=1e-12,
                    events=[reaches_end, lifts_off], dense_output=True)
    assert sol.status == 1 and sol.t_events[0].size == 1, f"reference did not reach the rail end: {sol.message}"
    assert np.all(sol.y[1][1:] > 0), "reference cradle stopped on the rail"
    y_end = sol.y_events[0][0]
    t_end = float(sol.t_events[0][0])
    v_end = float(y_end[1])
    lift_off = float(sol.y_events[1][0][0]) if sol.t_events[1].size else None
    eps0, eps_end = strain(0.0), strain(L)
    # Peak: a dense sample of the solution, then Brent's method around the best sample.
    # (The samples evaluated as arrays: the same operations on each as one by one, so the same numbers.)
    times = np.linspace(0.0, t_end, 20001)
    samples = acceleration(*sol.sol(times)[:2])
    i = int(np.argmax(samples))
    around = (times[max(i - 1, 0)], times[min(i + 1, len(times) - 1)])
    refined = minimize_scalar(lambda t: -acceleration(*sol.sol(t)[:2]), bounds=around, method="bounded",
                              options={"xatol": 1e-12})
    # At release the cords are at rest: the first acceleration is over the UAV + cradle alone,
    # and the peak is at least that.
    release = acceleration(0.0, 0.0) * m_eff / m
    peak = max(samples[i], -float(refined.fun), release)
    return Reference(
        exit_speed_m_s=v_end,
        launch_time_s=t_end,
        initial_acceleration_m_s2=release,
        final_acceleration_m_s2=acceleration(L, v_end),
        thrust_work_j=float(y_end[2]),
        friction_work_j=float(y_end[3]),
        drag_work_j=float(y_end[4]),
        stored_energy_j=n * b * case.force_scale * float(pchip.integrate(eps_end, eps0)),
        peak_cord_force_per_cord_n=case.force_scale * float(np.max(pchip(np.linspace(eps_end, eps0, 2001)))),
        lift_off_travel_m=lift_off,
        peak_acceleration_m_s2=peak,
        **_samples(sol, acceleration, t_end, sample_times_s),
    )


def _samples(sol, acceleration, t_end: float, sample_times_s) -> dict:
    if sample_times_s is None:
        return {}
    times = np.asarray(sample_times_s, dtype=float)
    assert np.all(times <= t_end), "reference samples must lie before the rail end"
    states = [sol.sol(t)[:2] for t in times]
    return {"sampled_travel_m": np.array([s for s, _ in states]),
            "sampled_acceleration_m_s2": np.array([acceleration(s, v) for s, v in states])}


# --- cord point sets -----------------------------------------------------------------------

def rubber_like(strain, stiffness_n, stiffening_n, offset_n=0.0):
    """Engineering force of a rubber cord: neo-Hookean λ − λ⁻² plus stiffening near full stretch."""
    strain = np.asarray(strain, dtype=float)
    stretch = 1.0 + strain
    return offset_n + stiffness_n * (stretch - stretch**-2) + stiffening_n * strain**4


def _points(strain, force):
    return tuple(float(x) for x in strain), tuple(float(f) for f in force)


# Ø18-like loading curve (the paper's eq. 25 line through 20-80 %, bent like a real cord) and its
# unloading branch ~12 % lower (hysteresis: the launch sees less force than the winch put in).
_STRAIN_A = np.array([0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95])
_LOAD_A = np.array([260.0, 535.0, 690.0, 815.0, 950.0, 1120.0, 1340.0])
_UNLOAD_A = _LOAD_A * (1.0 - 0.12 * (1.0 - _STRAIN_A / 0.95)) - 25.0
# A softer, more nonlinear rubber-like cord (uneven strain spacing), with an unloading branch
# tabulated at different strains from its loading branch.
_STRAIN_B_LOAD = np.array([0.0, 0.15, 0.3, 0.5, 0.75, 1.0])
_STRAIN_B_UNLOAD = np.array([0.02, 0.2, 0.4, 0.6, 0.8, 1.0])
_LOAD_B = rubber_like(_STRAIN_B_LOAD, 700.0, 400.0)
_UNLOAD_B = 0.85 * rubber_like(_STRAIN_B_UNLOAD, 700.0, 400.0) - 10.0


HAND_PICKED = [
    Case(  # Ø18-like cords, unloading branch, aero, linear thrust, heavy cords.
        name="o18_unloading_aero_thrust",
        uav_mass_kg=65.0, cradle_mass_kg=5.0, friction_coefficient=0.1,
        thrust_static_n=300.0, thrust_zero_speed_m_s=55.0,
        wing_area_m2=1.6, drag_coefficient=0.06, lift_coefficient=0.35, air_density_kg_m3=1.225,
        stroke_m=5.0, elevation_rad=math.radians(12.0), cord_path_length_m=13.9, roller_travel_m=0.6,
        roller_displacement_m=0.3, cord_count=4, cord_length_m=8.0, cord_mass_kg_per_m=0.29, force_scale=1.0,
        loading_strain=_points(_STRAIN_A, _LOAD_A)[0], loading_force_n=_points(_STRAIN_A, _LOAD_A)[1],
        unloading_strain=_points(_STRAIN_A, _UNLOAD_A)[0], unloading_force_n=_points(_STRAIN_A, _UNLOAD_A)[1],
    ),
    Case(  # High-lift UAV: lift exceeds weight before the rail end (normal force clipped at 0).
        name="lift_off_before_rail_end",
        uav_mass_kg=18.0, cradle_mass_kg=4.0, friction_coefficient=0.3,
        thrust_static_n=120.0, thrust_zero_speed_m_s=45.0,
        wing_area_m2=2.2, drag_coefficient=0.08, lift_coefficient=1.1, air_density_kg_m3=1.225,
        stroke_m=4.0, elevation_rad=math.radians(20.0), cord_path_length_m=9.6, roller_travel_m=0.5,
        roller_displacement_m=0.5, cord_count=2, cord_length_m=6.0, cord_mass_kg_per_m=0.13, force_scale=0.9,
        loading_strain=_points(_STRAIN_B_LOAD, _LOAD_B)[0], loading_force_n=_points(_STRAIN_B_LOAD, _LOAD_B)[1],
        unloading_strain=_points(_STRAIN_B_UNLOAD, _UNLOAD_B)[0],
        unloading_force_n=_points(_STRAIN_B_UNLOAD, _UNLOAD_B)[1],
    ),
    Case(  # Flat rail, no friction, constant thrust, loading branch only.
        name="flat_rail_loading_only",
        uav_mass_kg=30.0, cradle_mass_kg=3.0, friction_coefficient=0.0,
        thrust_static_n=80.0, thrust_zero_speed_m_s=None,
        wing_area_m2=0.9, drag_coefficient=0.05, lift_coefficient=0.4, air_density_kg_m3=1.0,
        stroke_m=3.0, elevation_rad=0.0, cord_path_length_m=8.75, roller_travel_m=0.0,
        roller_displacement_m=0.0, cord_count=3, cord_length_m=5.0, cord_mass_kg_per_m=0.089, force_scale=1.0,
        loading_strain=_points(_STRAIN_B_LOAD, _LOAD_B)[0], loading_force_n=_points(_STRAIN_B_LOAD, _LOAD_B)[1],
    ),
    Case(  # Steep 45° rail, heavy friction, no thrust, warm cords (force scale > 1).
        name="steep_45deg_no_thrust",
        uav_mass_kg=45.0, cradle_mass_kg=8.0, friction_coefficient=0.35,
        thrust_static_n=0.0, thrust_zero_speed_m_s=None,
        wing_area_m2=1.2, drag_coefficient=0.1, lift_coefficient=0.5, air_density_kg_m3=1.1,
        stroke_m=4.5, elevation_rad=math.radians(45.0), cord_path_length_m=12.2, roller_travel_m=1.0,
        roller_displacement_m=0.2, cord_count=6, cord_length_m=7.5, cord_mass_kg_per_m=0.36, force_scale=1.08,
        loading_strain=_points(_STRAIN_A, _LOAD_A)[0], loading_force_n=_points(_STRAIN_A, _LOAD_A)[1],
        unloading_strain=_points(_STRAIN_A, _UNLOAD_A)[0], unloading_force_n=_points(_STRAIN_A, _UNLOAD_A)[1],
    ),
]


def _random_case(rng: np.random.Generator, index: int) -> Case:
    """A launching case drawn over reasonable ranges; point counts 5-7 (few compiled model sizes)."""
    while True:
        uav_mass = rng.uniform(10.0, 120.0)
        cradle_mass = rng.uniform(1.0, 10.0)
        mass = uav_mass + cradle_mass
        stroke = rng.uniform(2.0, 7.0)
        cord_length = stroke / rng.uniform(0.4, 0.75)
        count = int(rng.integers(2, 9))
        points = int(rng.integers(5, 8))
        inner = np.sort(rng.uniform(0.08, 0.92, points - 2))
        if np.min(np.diff(np.concatenate([[0.0], inner, [1.0]]))) < 0.04:
            continue
        strain = np.concatenate([[rng.uniform(0.0, 0.04)], inner, [1.0]])
        # Per-cord force sized for a 4-12 g launch of this mass.
        stiffness = rng.uniform(4.0, 12.0) * G_M_S2 * mass / count / 0.9
        load = rubber_like(strain, stiffness, rng.uniform(0.0, 0.8) * stiffness, rng.uniform(0.0, 0.2) * stiffness)
        unloading = None
        if rng.random() < 0.5:
            unloading = load * (1.0 - rng.uniform(0.05, 0.2) * (1.0 - strain)) - rng.uniform(0.0, 0.02) * stiffness
        span = stroke / cord_length
        end_strain = rng.uniform(strain[0] + 0.01, 1.0 - span - 0.01)
        roller_travel = rng.uniform(0.0, 1.2)
        roller = rng.uniform(0.0, roller_travel)
        cord_path = cord_length * (1.0 + end_strain + span) - 2.0 * roller
        zero_speed = None if rng.random() < 0.3 else rng.uniform(40.0, 90.0)
        case = Case(
            name=f"random{index:02d}",
            uav_mass_kg=uav_mass, cradle_mass_kg=cradle_mass, friction_coefficient=rng.uniform(0.0, 0.4),
            thrust_static_n=rng.uniform(0.0, 0.4) * mass * G_M_S2, thrust_zero_speed_m_s=zero_speed,
            wing_area_m2=rng.uniform(0.3, 2.0), drag_coefficient=rng.uniform(0.03, 0.15),
            lift_coefficient=rng.uniform(0.2, 1.0), air_density_kg_m3=rng.uniform(0.9, 1.3),
            stroke_m=stroke, elevation_rad=rng.uniform(0.0, math.radians(45.0)),
            cord_path_length_m=cord_path, roller_travel_m=roller_travel, roller_displacement_m=roller,
            cord_count=count, cord_length_m=cord_length, cord_mass_kg_per_m=rng.uniform(0.05, 0.4),
            force_scale=rng.uniform(0.85, 1.15),
            loading_strain=_points(strain, load)[0], loading_force_n=_points(strain, load)[1],
            unloading_strain=None if unloading is None else _points(strain, unloading)[0],
            unloading_force_n=None if unloading is None else _points(strain, unloading)[1],
        )
        try:
            reference = reference_launch(case)
        except AssertionError:
            continue  # does not launch
        if reference.exit_speed_m_s > 5.0 and reference.final_acceleration_m_s2 > -5.0 * G_M_S2:
            return case


def _random_cases(count: int, seed: int = 73_102_013) -> list[Case]:
    rng = np.random.default_rng(seed)
    return [_random_case(rng, i) for i in range(count)]


CASES = HAND_PICKED + _random_cases(8)
CASE_IDS = [c.name for c in CASES]


class _Runs(dict):
    """(simulation, reference) per case name, computed on first use (a failure stays with its case)."""

    def __missing__(self, name):
        case = next(c for c in CASES if c.name == name)
        self[name] = (simulate(case.launch()), reference_launch(case))
        return self[name]


@pytest.fixture(scope="module")
def runs():
    return _Runs()


def test_cases_cover_the_features():
    assert len(CASES) >= 10
    assert sum(c.unloading_strain is not None for c in CASES) >= 3
    assert sum(c.thrust_zero_speed_m_s is not None and c.thrust_static_n > 0 for c in CASES) >= 3
    assert all(c.wing_area_m2 > 0 and c.cord_mass_kg_per_m > 0 for c in CASES)
    assert len({len(c.launch_strain) for c in CASES}) >= 2


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_exit_speed_and_launch_time_match_reference(runs, case):
    result, ref = runs[case.name]
    assert_allclose(result.exit_speed_m_s, ref.exit_speed_m_s, rtol=RTOL)
    assert_allclose(result.launch_time_s, ref.launch_time_s, rtol=RTOL)


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_accelerations_and_forces_match_reference(runs, case):
    result, ref = runs[case.name]
    assert_allclose(result.initial_acceleration_g, ref.initial_acceleration_m_s2 / G_M_S2, rtol=1e-9)
    assert_allclose(result.final_acceleration_g, ref.final_acceleration_m_s2 / G_M_S2, rtol=RTOL,
                    atol=RTOL * abs(ref.initial_acceleration_m_s2) / G_M_S2)
    assert_allclose(result.max_cord_force_n, ref.peak_cord_force_per_cord_n, rtol=1e-9)
    assert_allclose(result.stored_energy_j, ref.stored_energy_j, rtol=1e-9)


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_energy_balance(runs, case):
    result, ref = runs[case.name]
    energy = result.energy
    assert energy.relative_residual < 1e-6
    scale_j = ref.stored_energy_j
    assert_allclose([energy.thrust_work_j, energy.friction_work_j, energy.drag_work_j],
                    [ref.thrust_work_j, ref.friction_work_j, ref.drag_work_j], rtol=RTOL, atol=RTOL * scale_j)
    mass = case.uav_mass_kg + case.cradle_mass_kg
    cords_mass = case.cord_count * case.cord_length_m * case.cord_mass_kg_per_m
    assert_allclose(result.effective_mass_kg, mass + cords_mass / 3.0, rtol=1e-12)
    assert_allclose(energy.cord_kinetic_energy_j, 0.5 * cords_mass / 3.0 * ref.exit_speed_m_s**2, rtol=2 * RTOL)


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_exit_speed_without_cord_mass(runs, case):
    result, _ = runs[case.name]
    light = reference_launch(case, include_cord_mass=False)
    assert result.cord_mass_included
    assert result.exit_speed_without_cord_mass_m_s is not None
    assert_allclose(result.exit_speed_without_cord_mass_m_s, light.exit_speed_m_s, rtol=RTOL)
    assert result.exit_speed_without_cord_mass_m_s > result.exit_speed_m_s


def test_cord_mass_switched_off_matches_reference():
    case = replace(HAND_PICKED[0], include_cord_mass=False)
    result = simulate(case.launch())
    ref = reference_launch(case)
    assert not result.cord_mass_included
    assert result.exit_speed_without_cord_mass_m_s is None
    assert_allclose(result.exit_speed_m_s, ref.exit_speed_m_s, rtol=RTOL)
    assert_allclose(result.launch_time_s, ref.launch_time_s, rtol=RTOL)


@pytest.mark.parametrize("case", [c for c in CASES if c.unloading_strain is not None],
                         ids=[c.name for c in CASES if c.unloading_strain is not None])
def test_launch_runs_on_the_unloading_branch(runs, case):
    """The reference on the unloading points matches; on the loading points it clearly does not."""
    result, ref = runs[case.name]
    on_loading = reference_launch(case, strain_points=case.loading_strain, force_points_n=case.loading_force_n)
    assert_allclose(result.exit_speed_m_s, ref.exit_speed_m_s, rtol=RTOL)
    assert on_loading.exit_speed_m_s > ref.exit_speed_m_s * (1 + 100 * RTOL)
    assert abs(result.exit_speed_m_s - on_loading.exit_speed_m_s) > 100 * RTOL * ref.exit_speed_m_s


def test_lift_off_reported_where_the_reference_lifts_off(runs):
    case = next(c for c in CASES if c.name == "lift_off_before_rail_end")
    result, ref = runs[case.name]
    assert ref.lift_off_travel_m is not None and ref.lift_off_travel_m < case.stroke_m
    assert result.lift_off_before_rail_end
    assert any("lifts off" in w for w in result.warnings)
    # The simulator reports the first grid point with zero normal force: within one step after.
    largest_step_m = float(np.max(np.diff(result.trajectory.travel_m)))
    assert ref.lift_off_travel_m - 1e-9 <= result.lift_off_travel_m <= ref.lift_off_travel_m + largest_step_m
    assert_allclose(result.exit_speed_m_s, ref.exit_speed_m_s, rtol=RTOL)


#: Found by the solver properties (make test-full): a light UAV whose lift unloads the rail mid-stroke,
#: so the acceleration peaks at a kink between grid points, not at release.
LIFT_PEAKS_MID_STROKE = Case(
    name="lift_peaks_mid_stroke", uav_mass_kg=3.0, cradle_mass_kg=0.0, friction_coefficient=0.25,
    thrust_static_n=0.0, thrust_zero_speed_m_s=None, wing_area_m2=2.0, drag_coefficient=0.0, lift_coefficient=1.0,
    air_density_kg_m3=1.0, stroke_m=3.0, elevation_rad=0.0, cord_path_length_m=14.318181818181817,
    roller_travel_m=0.0, roller_displacement_m=0.0, cord_count=1, cord_length_m=9.431816609848747,
    cord_mass_kg_per_m=0.0357, force_scale=1.0, loading_strain=(0.2, 0.5, 0.8),
    loading_force_n=(65.5, 102.1, 138.6), include_cord_mass=False)


@pytest.mark.parametrize("case", CASES + [LIFT_PEAKS_MID_STROKE], ids=CASE_IDS + [LIFT_PEAKS_MID_STROKE.name])
def test_peak_acceleration_matches_reference_between_grid_points(case):
    result, ref = simulate(case.launch()), reference_launch(case)
    assert_allclose(result.peak_acceleration_g, ref.peak_acceleration_m_s2 / G_M_S2, rtol=1e-6)


def test_the_mid_stroke_peak_is_between_grid_points():
    # Guards the case above: the largest grid value alone would be off by more than the tolerance.
    result, ref = simulate(LIFT_PEAKS_MID_STROKE.launch()), reference_launch(LIFT_PEAKS_MID_STROKE)
    grid_peak = float(np.max(result.trajectory.acceleration_g))
    assert grid_peak < ref.peak_acceleration_m_s2 / G_M_S2 * (1 - 1e-5)
    assert int(np.argmax(result.trajectory.acceleration_g)) > 0


def test_no_lift_off_where_the_reference_keeps_contact(runs):
    for case in CASES:
        result, ref = runs[case.name]
        if ref.lift_off_travel_m is None:
            assert not result.lift_off_before_rail_end, case.name
            assert result.lift_off_travel_m is None, case.name
