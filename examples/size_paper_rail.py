"""Size a catapult for the paper's rail from a plain Python script (no web, no database).

Run:  .venv/bin/python examples/size_paper_rail.py
"""

import math

from catalog import builtin_catalog
from solver.domain import Rail, Thrust, Vehicle
from solver.sizing import DesignProblem, Objective, size_catapult

vehicle = Vehicle(uav_mass_kg=65, cradle_mass_kg=5, friction_coefficient=0.1, thrust=Thrust(static_n=250))
rail = Rail(stroke_m=5, elevation_rad=math.radians(15), cord_path_length_m=14.5, roller_travel_m=1.0)
cord = builtin_catalog().get("sandow-18")

outcome = size_catapult(DesignProblem(vehicle, rail, stall_speed_m_s=18.7, cords=(cord,),
                                      objective=Objective.MIN_PEAK_ACCELERATION))
print(outcome.status, "-", outcome.message)
if outcome.success:
    for margin in outcome.best.margins:
        flag = "binding" if margin.binding else ""
        print(f"  {margin.name:18s} {margin.value:10.4f} limit {margin.limit:8.4f} {margin.unit:4s} {flag}")

# The paper's own choice, 8 m cords, breaks the 20-80 % window: the answer says so
# and offers the compliant design with a free length.
fixed = size_catapult(DesignProblem(vehicle, rail, 18.7, (cord,), cord_length_m=8.0))
print(fixed.status, "-", fixed.message)
if fixed.free_length_alternative is not None:
    d = fixed.free_length_alternative.design
    print(f"  with a free length: {d.count} x {d.cord_id}, b = {d.cord_length_m:.3f} m, "
          f"roller {d.roller_displacement_m:.3f} m")
