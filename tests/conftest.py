"""Shared test fixtures.

``paper_case``: the numerical example of Novaković & Medar (2013) as restated
in the physics brief, section 5 (70 kg, L = 5 m, b = 8 m, x0 = 14.5 m,
T = 250 N constant, μ = 0.1, no aero), with its fictive and real cord sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from catalog.curves import ForceCurve
from solver.domain import CordSet, Launch, Rail, Thrust, Vehicle


@dataclass(frozen=True)
class PaperCase:
    """The paper's numerical example (brief section 5), SI units."""

    uav_mass_kg: float = 65.0
    cradle_mass_kg: float = 5.0
    stroke_m: float = 5.0
    cord_length_m: float = 8.0
    start_path_m: float = 14.5            # x0: Δx0 = 6.5 m, ΔxL = 1.5 m
    friction_coefficient: float = 0.1
    thrust_n: float = 250.0               # constant (paper, Assumption 12)
    fictive_stiffness_n_per_m: float = 800.0    # q of the whole fictive set
    real_cord_count: int = 4
    real_cord_force_at_zero_n: float = 330.0    # n_r of one Ø18 cord (eq. 26)
    real_cord_stiffness_n_per_m: float = 122.4  # q_r of one 8 m Ø18 cord (eq. 26)
    #: The elevation the paper's speeds and times use (it says "15°", but 0.175 rad = 10.03°).
    stated_elevation_rad: float = 0.175
    #: The elevation of the paper's energy check (eq. 21-22).
    elevation_15_deg_rad: float = math.radians(15.0)

    @property
    def mass_kg(self) -> float:
        return self.uav_mass_kg + self.cradle_mass_kg

    def set_stiffness_n_per_m(self, model: str) -> float:
        """q of the whole set [N/m] for ``model`` in {"fictive", "real"}."""
        if model == "fictive":
            return self.fictive_stiffness_n_per_m
        return self.real_cord_count * self.real_cord_stiffness_n_per_m

    def set_force_offset_n(self, model: str) -> float:
        """n_r of the whole set [N]."""
        return 0.0 if model == "fictive" else self.real_cord_count * self.real_cord_force_at_zero_n

    def cords(self, model: str) -> CordSet:
        """Fictive: one linear cord of 800·8 N per unit strain; real: 4 × (330 N + 979.2 N per unit strain)."""
        b = self.cord_length_m
        if model == "fictive":
            curve = ForceCurve.linear(0.0, self.fictive_stiffness_n_per_m * b)
            return CordSet(curve, 1, b)
        if model == "real":
            curve = ForceCurve.linear(self.real_cord_force_at_zero_n, self.real_cord_stiffness_n_per_m * b)
            return CordSet(curve, self.real_cord_count, b)
        raise ValueError(f"unknown cord model {model!r}")

    def vehicle(self) -> Vehicle:
        return Vehicle(self.uav_mass_kg, self.cradle_mass_kg, self.friction_coefficient, Thrust(self.thrust_n))

    def launch(self, model: str, elevation_rad: float) -> Launch:
        rail = Rail(self.stroke_m, elevation_rad, self.start_path_m)
        return Launch(self.vehicle(), rail, self.cords(model))


@pytest.fixture(scope="session")
def paper_case() -> PaperCase:
    return PaperCase()


def pytest_addoption(parser):
    parser.addoption("--run-slow", action="store_true", default=False,
                     help="also run tests marked slow (make test-full)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--run-slow"):
        return
    skip_slow = pytest.mark.skip(reason="slow: run with make test-full (--run-slow)")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip_slow)
