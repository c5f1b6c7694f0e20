"""Does a one-scenario robust sizing answer like the nominal sizing of the same request?

    .venv/bin/python bench/one_scenario_vs_nominal.py

The 14 nominal requests of ``bench/answers_unchanged.py`` are sized twice:
by ``size_catapult`` and as a robust request with one scenario (the same
mass, the temperature or 20 °C) by ``size_robust``. It prints both best
designs and counts the identical ones (cord, count, and length and roller
setting to 1e-9 m). The two searches share their candidates, bounds, branch
and bound and verification checks; they differ in the start point, the NLP
variant and the roller setting they verify (the NLP's, or each scenario's
gentlest on the fine grid). One search with one rule for both would move the
answers of whichever side gives its rule up, by as much as this prints.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import answers_unchanged as seeded  # noqa: E402

#: The temperature of a one-scenario request whose nominal twin gives none [°C].
DEFAULT_TEMPERATURE_C = 20.0
TOLERANCE_M = 1e-9


def robust_twin(p: dict, lib: dict):
    from solver.field import RobustProblem
    cords, vehicle, rail, requirements = seeded.inputs(p, lib)
    temperature = DEFAULT_TEMPERATURE_C if p["temperature_c"] is None else p["temperature_c"]
    return RobustProblem(vehicle=vehicle, rail=rail, stall_speed_m_s=p["stall_m_s"], cords=cords,
                         uav_masses_kg=(p["uav_mass_kg"],), temperatures_c=(temperature,),
                         requirements=requirements,
                         objective=lib["Objective"](p["objective"]), max_cords=p["max_cords"],
                         cord_length_m=p["cord_length_m"], alternatives=p["alternatives"],
                         include_cord_mass=p["include_cord_mass"], check_grid=None)


def main() -> int:
    lib = seeded._imports()
    from solver.field import size_robust
    identical = compared = 0
    for name, kind, p in seeded.requests():
        if kind != "nominal":
            continue
        nominal, robust = seeded.answer(kind, p, lib), size_robust(robust_twin(p, lib))
        n = None if nominal.best is None else (nominal.best.design.cord_id, nominal.best.design.count,
                                               nominal.best.design.cord_length_m,
                                               nominal.best.design.roller_displacement_m,
                                               nominal.best.performance.peak_acceleration_g)
        r = None if robust.best is None else (robust.best.cord_id, robust.best.count, robust.best.cord_length_m,
                                              robust.best.settings[0].roller_displacement_m,
                                              robust.best.worst_peak_acceleration_g)
        same = (n is None and r is None) or (n is not None and r is not None and n[:2] == r[:2]
                                             and abs(n[2] - r[2]) <= TOLERANCE_M and abs(n[3] - r[3]) <= TOLERANCE_M)
        compared += 1
        identical += same
        show = lambda d, status: status if d is None else (                      # noqa: E731
            f"{d[0]} × {d[1]}, length {d[2]:.6f} m, roller {d[3]:.6f} m, peak {d[4]:.4f} g")
        print(f"{name} ({p['objective']}): {'identical' if same else 'differs'}\n"
              f"    nominal       {show(n, nominal.status)}\n    one scenario  {show(r, robust.status)}")
    print(f"identical: {identical} of {compared}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
