"""The cords' own mass against a lumped chain of masses and springs (the release wave included).

The simulator carries the cords as ``m_eff = m + m_cords/3`` (a uniformly
stretched cord fixed at one end) and takes the release acceleration over the
UAV + cradle alone, because at release the cords are at rest and join the
motion only as the release wave runs down them. The reference below is
written apart from the force model: each cord is ``N`` segments of
un-stretched length ``b/N`` along the cord path (anchor fixed, the cradle at
the other end), with the segments' mass lumped at the nodes, the catalogue's
straight line ``F1 = f0 + k·ε`` per segment (no force when slack), and the
cradle's own gravity, friction and thrust. scipy's DOP853 integrates it to
the rail end.

What is checked: the reported peak is never below the chain's peak by more
than 0.5 %, and the exit speed agrees with the chain's within 1 % (the
lumped ``m/3`` is an average over the stroke; the chain's wave is what it
averages).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle
from solver.simulate import simulate

G_M_S2 = 9.81
#: Segments per cord in the chain; the chain's release acceleration is net/(m + m_cords/(2N)), within 0.1 % of net/m.
SEGMENTS = 120
PEAK_RTOL = 0.005
SPEED_RTOL = 0.01


@dataclass(frozen=True)
class Design:
    """A cord-heavy launch: the cords weigh a good share of the UAV and cradle."""

    name: str
    uav_mass_kg: float
    cradle_mass_kg: float
    elevation_deg: float
    friction_coefficient: float
    thrust_n: float
    stroke_m: float
    cord_path_length_m: float
    roller_displacement_m: float
    count: int
    cord_length_m: float
    mass_kg_per_m: float
    force_at_zero_n: float        # the straight line F1 = f0 + k·ε of one cord
    force_per_unit_strain_n: float

    def launch(self) -> Launch:
        vehicle = Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient,
                          Thrust(self.thrust_n))
        rail = Rail(self.stroke_m, math.radians(self.elevation_deg), self.cord_path_length_m,
                    roller_travel_m=max(self.roller_displacement_m, 0.0))
        curve = ForceCurve.linear(self.force_at_zero_n, self.force_per_unit_strain_n, 0.0, 1.0)
        cords = CordSet(curve, self.count, self.cord_length_m, mass_kg_per_m=self.mass_kg_per_m)
        return Launch(vehicle, rail, cords, self.roller_displacement_m)


#: The paper's rail and 4 × Ø18 (0.98 daN per % + 33 daN; 0.29 kg/m, the cord-data estimate): 9.3 kg of cord on 70 kg.
PAPER = Design("paper_4x18", 65.0, 5.0, 15.0, 0.1, 250.0, 5.0, 14.5, 0.0, 4, 8.0, 0.29, 330.0, 980.0)
#: A light UAV on four long Ø18 cords: 11.6 kg of cord on 39 kg.
LIGHT_UAV = Design("light_uav_4x18", 35.0, 4.0, 10.0, 0.1, 0.0, 4.0, 15.5, 0.5, 4, 10.0, 0.29, 330.0, 980.0)
#: Ø20-like cords (0.36 kg/m, the Ø18 line area-scaled), no thrust, a steep rail: 13.7 kg of cord on 50 kg.
HEAVY_CORD = Design("steep_4x20", 45.0, 5.0, 25.0, 0.15, 0.0, 4.5, 15.0, 0.6, 4, 9.5, 0.36, 407.0, 1210.0)
DESIGNS = (PAPER, LIGHT_UAV, HEAVY_CORD)


@dataclass
class ChainLaunch:
    exit_speed_m_s: float
    peak_acceleration_g: float
    release_acceleration_g: float


def chain_launch(d: Design, segments: int = SEGMENTS) -> ChainLaunch:
    """Integrate the chain from rest to the rail end; the cradle's acceleration is sampled densely."""
    n, N = d.count, segments
    m = d.uav_mass_kg + d.cradle_mass_kg
    seg_length = d.cord_length_m / N
    seg_mass = d.mass_kg_per_m * seg_length * n          # all n cords' segment, side by side
    start_path = d.cord_path_length_m + 2.0 * d.roller_displacement_m
    alpha = math.radians(d.elevation_deg)
    resist = m * G_M_S2 * (math.sin(alpha) + d.friction_coefficient * math.cos(alpha)) - d.thrust_n
    # Nodes 1..N-1 are interior (mass seg_mass); node N is the cradle end (the UAV + cradle + half a segment).
    masses = np.full(N, seg_mass)
    masses[-1] = m + 0.5 * seg_mass

    def tension(x):
        """Set tension of each segment [N] for node positions x[1..N] along the path (node 0 at 0)."""
        strain = np.diff(np.concatenate([[0.0], x])) / seg_length - 1.0
        return np.where(strain > 0.0, n * (d.force_at_zero_n + d.force_per_unit_strain_n * strain), 0.0)

    def node_accelerations(x):
        t = tension(x)
        a = np.empty(N)
        a[:-1] = (t[1:] - t[:-1]) / masses[:-1]
        a[-1] = (-t[-1] + resist) / masses[-1]            # path coordinate: the launch shortens it
        return a

    def rhs(_, y):
        return np.concatenate([y[N:], node_accelerations(y[:N])])

    def at_rail_end(_, y):
        return (start_path - y[N - 1]) - d.stroke_m

    at_rail_end.terminal = True
    at_rail_end.direction = 1
    x0 = start_path * np.arange(1, N + 1) / N
    sol = solve_ivp(rhs, (0.0, 5.0), np.concatenate([x0, np.zeros(N)]), method="DOP853",
                    rtol=1e-9, atol=1e-10, events=at_rail_end, dense_output=True)
    assert sol.status == 1, f"chain did not reach the rail end: {sol.message}"
    t_end = float(sol.t_events[0][0])
    v_end = -float(sol.y_events[0][0][2 * N - 1])
    times = np.linspace(0.0, t_end, 4001)
    cradle = [-node_accelerations(sol.sol(t)[:N])[-1] for t in times]
    return ChainLaunch(v_end, max(cradle) / G_M_S2, cradle[0] / G_M_S2)


@pytest.fixture(scope="module", params=DESIGNS, ids=[d.name for d in DESIGNS])
def pair(request):
    design = request.param
    return design, simulate(design.launch(), compare_without_cord_mass=False), chain_launch(design)


def test_designs_are_cord_heavy(pair):
    design, result, _ = pair
    assert result.cords_mass_kg >= 0.13 * (design.uav_mass_kg + design.cradle_mass_kg)


def test_reported_peak_is_not_below_the_chains(pair):
    _, result, chain = pair
    assert result.peak_acceleration_g >= chain.peak_acceleration_g * (1 - PEAK_RTOL)
    # ... nor far above it: the release is the chain's peak too.
    assert result.peak_acceleration_g <= chain.peak_acceleration_g * (1 + PEAK_RTOL)


def test_release_acceleration_is_over_uav_and_cradle(pair):
    design, result, chain = pair
    assert result.release_acceleration_g == pytest.approx(chain.release_acceleration_g, rel=2e-3)
    assert result.peak_acceleration_g >= result.release_acceleration_g
    # The lumped m/3 alone would have reported net/m_eff: several per cent low on these designs.
    lumped = result.release_acceleration_g * (design.uav_mass_kg + design.cradle_mass_kg) / result.effective_mass_kg
    assert lumped < chain.peak_acceleration_g * (1 - 0.03)


def test_exit_speed_agrees_with_the_chain(pair):
    _, result, chain = pair
    assert result.exit_speed_m_s == pytest.approx(chain.exit_speed_m_s, rel=SPEED_RTOL)


def test_chain_converges_with_segments():
    """The reference is resolved: halving the segments moves its figures far less than the tolerances."""
    coarse, fine = chain_launch(PAPER, SEGMENTS // 2), chain_launch(PAPER)
    assert coarse.exit_speed_m_s == pytest.approx(fine.exit_speed_m_s, rel=SPEED_RTOL / 10)
    assert coarse.peak_acceleration_g == pytest.approx(fine.peak_acceleration_g, rel=PEAK_RTOL / 2)
