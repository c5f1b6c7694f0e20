"""Sensitivities against central finite differences of simulate().

Each reference derivative perturbs one physical input of a launch built from
solver.domain directly (Vehicle, Rail, Thrust, CordSet) and re-runs
simulate() (its own Newton solve for t_F), so the implicit dependence of the
launch time is in the reference by construction. Agreement is required to
1e-4 relative. A linear-cord case is also checked against derivatives of the
closed form (brief section 4), fully independent of the integrator.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from catalog.cord import Cord
from catalog.curves import ForceCurve
from solver.closed_form import closed_form_launch
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.field import FieldDesign, sensitivities
from solver.simulate import simulate

RTOL = 1e-4
#: cord-data.md: ideal rubber stiffens about +3.4 % per +10 °C; the catalogue publishes no coefficient.
COEFFICIENT_PER_K = 0.0034


@dataclasses.dataclass(frozen=True)
class Inputs:
    """Raw physical inputs of one launch (SI, elevation in degrees)."""

    uav_mass_kg: float
    cradle_mass_kg: float
    elevation_deg: float
    friction_coefficient: float
    thrust_static_n: float
    zero_thrust_speed_m_s: float | None
    wing_area_m2: float
    drag_coefficient: float
    lift_coefficient: float
    cord_path_length_m: float
    roller_displacement_m: float
    temperature_c: float
    strain: tuple[float, ...]
    force_n: tuple[float, ...]
    count: int = 4
    cord_length_m: float = 11.0
    mass_kg_per_m: float = 0.29
    force_scale_delta: float = 0.0    # added to the temperature's force scale

    @property
    def force_scale(self) -> float:
        return 1.0 + COEFFICIENT_PER_K * (self.temperature_c - 20.0) + self.force_scale_delta

    def launch(self) -> Launch:
        vehicle = Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient,
                          Thrust(self.thrust_static_n, self.zero_thrust_speed_m_s), self.wing_area_m2,
                          self.drag_coefficient, self.lift_coefficient)
        rail = Rail(5.0, math.radians(self.elevation_deg), self.cord_path_length_m, 2.0)
        curve = ForceCurve.from_points(self.strain, self.force_n)
        cords = CordSet(curve, self.count, self.cord_length_m, self.mass_kg_per_m, self.force_scale)
        return Launch(vehicle, rail, cords, self.roller_displacement_m)

    def design(self) -> FieldDesign:
        cord = Cord("test", ForceCurve.from_points(self.strain, self.force_n), mass_kg_per_m=self.mass_kg_per_m,
                    min_elongation=0.1, max_elongation=0.9, temperature_coefficient_per_k=COEFFICIENT_PER_K)
        vehicle = Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient,
                          Thrust(self.thrust_static_n, self.zero_thrust_speed_m_s), self.wing_area_m2,
                          self.drag_coefficient, self.lift_coefficient)
        rail = Rail(5.0, math.radians(self.elevation_deg), self.cord_path_length_m, 2.0)
        return FieldDesign(vehicle, rail, cord, self.count, self.cord_length_m, 18.7,
                           self.roller_displacement_m, temperature_c=self.temperature_c)


#: Nonlinear (PCHIP, 4 segments) cord, aero with lift, linear thrust, friction, cord mass: peak at release.
RELEASE_PEAK = Inputs(uav_mass_kg=60.0, cradle_mass_kg=6.0, elevation_deg=12.0, friction_coefficient=0.12,
                      thrust_static_n=300.0, zero_thrust_speed_m_s=45.0, wing_area_m2=1.2, drag_coefficient=0.05,
                      lift_coefficient=0.6, cord_path_length_m=16.0, roller_displacement_m=1.4, temperature_c=5.0,
                      strain=(0.1, 0.3, 0.5, 0.7, 0.9), force_n=(300.0, 560.0, 760.0, 990.0, 1300.0))

#: A nearly flat cord, high friction relieved by lift, no thrust: the acceleration grows along
#: the stroke and peaks at the rail end, so the peak's derivative carries the dt_F/dθ term. Light cords:
#: with heavy ones the release (over UAV + cradle alone, the cords at rest) would out-pull the rail end.
END_PEAK = Inputs(uav_mass_kg=60.0, cradle_mass_kg=6.0, elevation_deg=10.0, friction_coefficient=0.3,
                  thrust_static_n=40.0, zero_thrust_speed_m_s=None, wing_area_m2=1.5, drag_coefficient=0.04,
                  lift_coefficient=1.1, cord_path_length_m=16.0, roller_displacement_m=1.4, temperature_c=25.0,
                  strain=(0.1, 0.5, 0.9), force_n=(700.0, 710.0, 720.0), mass_kg_per_m=0.05)

#: (report name, field of Inputs perturbed, step)
PERTURBATIONS = (
    ("mass_kg", "uav_mass_kg", 1e-3),          # UAV + cradle mass: moving the UAV's moves the sum by the same
    ("elevation_deg", "elevation_deg", 1e-3),
    ("friction_coefficient", "friction_coefficient", 1e-5),
    ("thrust_static_n", "thrust_static_n", 1e-2),
    ("drag_coefficient", "drag_coefficient", 1e-5),
    ("force_scale", "force_scale_delta", 1e-6),
    ("roller_displacement_m", "roller_displacement_m", 1e-5),
    ("temperature_c", "temperature_c", 1e-3),
)


def central_difference(inputs: Inputs, field: str, step: float) -> tuple[float, float]:
    def run(sign):
        changed = dataclasses.replace(inputs, **{field: getattr(inputs, field) + sign * step})
        r = simulate(changed.launch(), compare_without_cord_mass=False)
        return r.exit_speed_m_s, r.peak_acceleration_g
    (v_up, a_up), (v_dn, a_dn) = run(+1), run(-1)
    return (v_up - v_dn) / (2 * step), (a_up - a_dn) / (2 * step)


@pytest.fixture(scope="module", params=[RELEASE_PEAK, END_PEAK], ids=["peak-at-release", "peak-at-rail-end"])
def case(request):
    inputs = request.param
    return inputs, sensitivities(inputs.design())


def test_where_the_peak_is(case):
    inputs, report = case
    if inputs is RELEASE_PEAK:
        assert report.peak_time_s == 0.0
    else:
        assert report.peak_time_s == pytest.approx(report.launch_time_s, rel=1e-12)


def test_reports_every_input(case):
    _, report = case
    assert report.names() == ["mass_kg", "elevation_deg", "friction_coefficient", "thrust_static_n",
                              "drag_coefficient", "force_scale", "roller_displacement_m", "temperature_c"]


@pytest.mark.parametrize("name, field, step", PERTURBATIONS, ids=[p[0] for p in PERTURBATIONS])
def test_agrees_with_central_differences(case, name, field, step):
    inputs, report = case
    fd_speed, fd_peak = central_difference(inputs, field, step)
    s = report[name]
    assert s.exit_speed_per_unit == pytest.approx(fd_speed, rel=RTOL)
    if fd_peak == 0.0:        # e.g. drag does not act at release, where the peak is
        assert abs(s.peak_acceleration_g_per_unit) < 1e-12
    else:
        assert s.peak_acceleration_g_per_unit == pytest.approx(fd_peak, rel=RTOL)


def test_elasticities_are_relative_derivatives(case):
    inputs, report = case
    base = simulate(inputs.launch(), compare_without_cord_mass=False)
    assert report.exit_speed_m_s == pytest.approx(base.exit_speed_m_s, rel=1e-12)
    for s in report.inputs:
        if s.name == "temperature_c":
            assert s.exit_speed_elasticity is None       # °C is not a ratio scale
            continue
        assert s.exit_speed_elasticity == pytest.approx(s.exit_speed_per_unit * s.value / base.exit_speed_m_s,
                                                        rel=1e-12)
        assert s.peak_acceleration_elasticity == pytest.approx(
            s.peak_acceleration_g_per_unit * s.value / base.peak_acceleration_g, rel=1e-12, abs=1e-15)
    # Mass elasticity of exit speed is near −1/2 (v ∝ √(E/m) for a stiff launch)
    assert -0.6 < report["mass_kg"].exit_speed_elasticity < -0.3


def test_launch_time_derivative_against_central_differences():
    inputs = RELEASE_PEAK
    report = sensitivities(inputs.design())
    step = 1e-5
    times = [simulate(dataclasses.replace(inputs, roller_displacement_m=inputs.roller_displacement_m + s).launch(),
                      compare_without_cord_mass=False).launch_time_s for s in (step, -step)]
    assert report["roller_displacement_m"].launch_time_s_per_unit == pytest.approx(
        (times[0] - times[1]) / (2 * step), rel=RTOL)


def test_linear_cord_against_the_closed_form():
    """Linear cords, constant thrust, no aero, no cord mass: derivatives of the brief's closed form (section 4)."""
    q_per_cord, n_r, count, b, P0, d = 122.4, 330.0, 4, 8.0, 14.0, 0.25
    cord = Cord("linear", ForceCurve.linear(n_r, q_per_cord * b), min_elongation=0.0, max_elongation=1.0)
    vehicle = Vehicle(65.0, 5.0, 0.1, Thrust(250.0))
    rail = Rail(5.0, 0.175, P0, 1.0)
    design = FieldDesign(vehicle, rail, cord, count, b, 18.7, d, include_cord_mass=False)
    report = sensitivities(design)

    def closed(mass=70.0, elevation=0.175, mu=0.1, thrust=250.0, scale=1.0, roller=d):
        return closed_form_launch(mass, scale * count * q_per_cord, b, P0 + 2 * roller, 5.0, elevation, mu, thrust,
                                  scale * count * n_r)

    checks = {"mass_kg": ("mass", 70.0, 1.0), "elevation_deg": ("elevation", 0.175, math.pi / 180),
              "friction_coefficient": ("mu", 0.1, 1.0), "thrust_static_n": ("thrust", 250.0, 1.0),
              "force_scale": ("scale", 1.0, 1.0), "roller_displacement_m": ("roller", d, 1.0)}
    for name, (arg, value, per_unit) in checks.items():
        h = 1e-6 * max(abs(value), 1.0)
        up, dn = closed(**{arg: value + h}), closed(**{arg: value - h})
        dv = (up.exit_speed_m_s - dn.exit_speed_m_s) / (2 * h) * per_unit
        da = (up.initial_acceleration_g - dn.initial_acceleration_g) / (2 * h) * per_unit
        assert report[name].exit_speed_per_unit == pytest.approx(dv, rel=1e-5), name
        assert report[name].peak_acceleration_g_per_unit == pytest.approx(da, rel=1e-5), name


def test_no_temperature_sensitivity_without_a_coefficient():
    design = RELEASE_PEAK.design()
    plain = dataclasses.replace(design, cord=dataclasses.replace(design.cord, temperature_coefficient_per_k=None))
    report = sensitivities(plain)
    assert "temperature_c" not in report.names()
    assert any("no temperature coefficient" in w for w in report.warnings)

