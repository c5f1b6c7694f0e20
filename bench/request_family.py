"""A seeded family of design requests as users send them, shared by the speed benches.

Run: .venv/bin/python bench/request_family.py   (prints a one-line summary of each request)

Six user cords (POST /api/v1/cords bodies) with NONLINEAR, SYNTHETIC BENCHMARK
curves (not catalogue data): the Ø18 line 330 N + 980 N per unit strain
scaled by (d/18)² for d = 10 … 20 mm, bent by a seeded S-shape, 5–9 points,
half of them with an unloading branch 8–20 % below loading. Then
``FAMILY_SIZE`` design requests over those six cords (``search.cord_ids``):
UAV 30 … 110 kg, linear thrust, aero (wing area, drag and lift
coefficients), a rail of 4 … 6.5 m, a free cord length, one of the four
scalar objectives, 0–3 alternatives. Every third request is made
infeasible, in turn by a stall speed the rail cannot reach (×1.5), by an
acceleration limit no cord set meets (3 g), and by both.

:func:`family` gives the plain JSON bodies (for HTTP); :func:`catalog_with`
the built-in catalogue plus the six cords, and :func:`problems` the solver
problems of the requests (for in-process timing), built through the
service's own request handling so both see the same problem.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

FAMILY_SEED = 2026
FAMILY_SIZE = 60
DIAMETERS_MM = (10, 12, 14, 16, 18, 20)
#: What makes a third of the requests infeasible, in turn.
INFEASIBLE_KINDS = ("stall", "max_g", "both")


def family_cords(seed: int = FAMILY_SEED) -> list[dict]:
    """The six POST /api/v1/cords bodies (SYNTHETIC BENCHMARK CURVES, see the module docstring)."""
    rng = np.random.default_rng(seed)
    cords = []
    for i, diameter_mm in enumerate(DIAMETERS_MM):
        scale = (diameter_mm / 18.0) ** 2
        points = int(rng.integers(5, 10))
        bend_n = float(rng.uniform(20.0, 60.0))
        strains = np.linspace(0.1, 0.9, points)
        # 330 + 980 ε plus a monotone S-shape (its slope stays below the line's 980 N per unit strain).
        force = scale * (330.0 + 980.0 * strains + bend_n * np.sin(math.pi * (strains - 0.5) / 0.35).clip(-1, 1))
        force = np.maximum.accumulate(force + np.arange(points) * 1e-3)   # strictly rising
        body = {"id": f"bench-{diameter_mm}mm", "name": f"Benchmark cord {diameter_mm} mm (synthetic)",
                "manufacturer": "", "diameter_mm": float(diameter_mm),
                "elongation": [round(float(s), 4) for s in strains],
                "force_n": [round(float(f), 2) for f in force],
                "mass_kg_per_m": round(0.29 * scale, 4)}
        if i % 2 == 0:
            loss = float(rng.uniform(0.08, 0.20))
            body["unloading_force_n"] = [round(float(f) * (1 - loss), 2) for f in force]
        cords.append(body)
    return cords


def family(size: int = FAMILY_SIZE, seed: int = FAMILY_SEED) -> list[dict]:
    """``size`` POST /api/v1/designs bodies over :func:`family_cords`; every third one infeasible."""
    rng = np.random.default_rng(seed + 1)
    cord_ids = [c["id"] for c in family_cords(seed)]
    objectives = ("min_peak_acceleration", "min_cord_count", "min_stored_energy", "min_cord_mass")
    requests = []
    for i in range(size):
        stroke_m = float(rng.uniform(4.0, 6.5))
        uav_mass_kg = float(rng.uniform(30.0, 110.0))
        stall_m_s = float(rng.uniform(14.0, 20.0))
        max_g = float(rng.choice([8.0, 10.0, 12.0]))
        request = {
            "name": f"family {i:02d}",
            "uav": {"mass_kg": round(uav_mass_kg, 2), "stall_speed_m_s": round(stall_m_s, 2),
                    "wing_area_m2": round(float(rng.uniform(0.8, 2.5)), 3),
                    "drag_coefficient": round(float(rng.uniform(0.03, 0.09)), 4),
                    "lift_coefficient": round(float(rng.uniform(0.2, 0.6)), 3),
                    "thrust": {"kind": "linear", "static_thrust_n": round(float(rng.uniform(50.0, 400.0)), 1),
                               "zero_thrust_speed_m_s": round(float(rng.uniform(40.0, 70.0)), 1)}},
            "cradle": {"mass_kg": round(float(rng.uniform(3.0, 9.0)), 2),
                       "friction_coefficient": round(float(rng.uniform(0.05, 0.15)), 3)},
            "rail": {"stroke_m": round(stroke_m, 3), "elevation_deg": round(float(rng.uniform(8.0, 20.0)), 2),
                     "cord_path_length_m": round(stroke_m * float(rng.uniform(2.6, 3.2)), 3),
                     "roller_travel_m": round(float(rng.uniform(0.8, 2.0)), 3)},
            "requirements": {"speed_margin": 0.15, "max_acceleration_g": max_g,
                             "min_elongation": 0.2, "max_elongation": 0.8},
            "search": {"cord_ids": cord_ids, "max_cords": int(rng.integers(8, 25)),
                       "objective": objectives[i % 4], "alternatives": int(rng.integers(0, 4))},
        }
        if i % 3 == 2:
            kind = INFEASIBLE_KINDS[(i // 3) % 3]
            if kind in ("stall", "both"):
                request["uav"]["stall_speed_m_s"] = round(stall_m_s * 1.5, 2)
            if kind in ("max_g", "both"):
                request["requirements"]["max_acceleration_g"] = 3.0
        requests.append(request)
    return requests


def catalog_with(cords: list[dict] | None = None):
    """The built-in catalogue plus the family's cords, as a user who posted them sees it."""
    from app.services.cords import cord_spec_from_api_dict
    from catalog.loader import builtin_catalog

    catalog = builtin_catalog().copy()
    for body in cords if cords is not None else family_cords():
        catalog.add(cord_spec_from_api_dict(body), origin="added")
    return catalog


def problems(requests: list[dict] | None = None, time_limit_s: float = 30.0) -> list:
    """The solver's :class:`~solver.sizing.DesignProblem` of each request, as the service builds it."""
    from app.schemas.designs import DesignRequest
    from app.services import designs

    catalog = catalog_with()
    return [designs.prepare(DesignRequest.model_validate(body), catalog, time_limit_s).problem
            for body in (requests if requests is not None else family())]


def main() -> None:
    from solver.sizing import size_catapult

    for body, problem in zip(family(), problems()):
        result = size_catapult(problem)
        best = result.best
        figure = (f"{best.design.count} × {best.design.cord_id}, {best.performance.exit_speed_m_s:.2f} m/s at "
                  f"{best.performance.peak_acceleration_g:.2f} g" if best is not None else result.message[:90])
        print(f"{body['name']}: {result.status:10s} {result.stats.wall_time_ms:7.1f} ms "
              f"{result.stats.nlp_solves:3d} NLPs  {figure}")


if __name__ == "__main__":
    main()
