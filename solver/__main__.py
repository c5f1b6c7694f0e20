"""``python -m solver``: size a catapult from the command line with the solver alone (no web, no database).

    python -m solver                                   the paper's rail, stall 18.7 m/s, Ø18 cords
    python -m solver --uav-mass-kg 80 --stall-speed-m-s 20 --cord sandow-18 --cord sandow-22

Every option is a physical input with its unit in its name; the defaults are
the paper's case (Novaković & Medar 2013). Prints the outcome, its margins
and, when nothing works, the diagnosis. For the full request (aero, linear
thrust, requirements, user cords) use ``catapult size request.json``.
"""

from __future__ import annotations

import argparse
import math

from catalog import builtin_catalog
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import DesignProblem, Objective, size_catapult

PAPER = {"uav_mass_kg": 65.0, "cradle_mass_kg": 5.0, "friction_coefficient": 0.1, "thrust_n": 250.0,
         "stroke_m": 5.0, "elevation_deg": 15.0, "cord_path_length_m": 14.5, "roller_travel_m": 1.0,
         "stall_speed_m_s": 18.7}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m solver", description=__doc__.splitlines()[0])
    for name, default in PAPER.items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=float, default=default, help=f"default {default:g}")
    parser.add_argument("--cord", action="append", help="catalogue cord id, repeatable (default sandow-18)")
    parser.add_argument("--objective", choices=[o.value for o in Objective],
                        default=Objective.MIN_PEAK_ACCELERATION.value)
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    catalog = builtin_catalog()
    unknown = [cord_id for cord_id in args.cord or () if cord_id not in catalog.ids]
    if unknown:
        raise SystemExit(f"unknown cord {', '.join(unknown)}; the catalogue has {', '.join(catalog.ids)}")
    cords = tuple(catalog.get(cord_id) for cord_id in (args.cord or ["sandow-18"]))
    vehicle = Vehicle(uav_mass_kg=args.uav_mass_kg, cradle_mass_kg=args.cradle_mass_kg,
                      friction_coefficient=args.friction_coefficient, thrust=Thrust(static_n=args.thrust_n))
    rail = Rail(stroke_m=args.stroke_m, elevation_rad=math.radians(args.elevation_deg),
                cord_path_length_m=args.cord_path_length_m, roller_travel_m=args.roller_travel_m)
    try:
        outcome = size_catapult(DesignProblem(vehicle, rail, stall_speed_m_s=args.stall_speed_m_s, cords=cords,
                                              objective=Objective(args.objective)))
    except ValueError as exc:
        raise SystemExit(f"python -m solver: {exc}") from None
    print(outcome.status, "-", outcome.message)
    if outcome.best is not None:
        for margin in outcome.best.margins:
            print(f"  {margin.name:18s} {margin.value:10.4f} limit {margin.limit:8.4f} {margin.unit:4s}"
                  f"{' binding' if margin.binding else ''}")
    elif outcome.diagnosis is not None:
        for suggestion in outcome.diagnosis.suggestions:
            print(f"  suggestion: {suggestion}")
    return 0 if outcome.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
