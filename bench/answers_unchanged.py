"""Every figure of 30 seeded requests, dumped to JSON, and a comparison of two dumps.

A refactoring of the sizing must leave its answers alone. This script sizes
30 requests drawn from a seeded generator (nominal sizing with
``size_catapult``, robust sizing with ``size_robust``, and the field tools:
setting chart, sensitivities, engine-out) and writes every figure of every
answer (designs, margins, performances, trajectories, diagnoses, counters,
messages) to a JSON file. Wall-clock times are left out: they are not answers.

Run:
    .venv/bin/python bench/answers_unchanged.py dump OUT.json
    .venv/bin/python bench/answers_unchanged.py compare BEFORE.json AFTER.json

``compare`` accepts numbers within 1e-9 relative (1e-12 absolute near zero)
and texts that are equal, or whose numbers agree to the last printed digit.
It exits 1 and lists the first differences otherwise.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import re
import sys
import time

import numpy as np

SEED = 20261214
RTOL = 1e-9
ATOL = 1e-12
#: Fields that are timings, not answers.
SKIPPED_FIELDS = {"wall_time_ms"}


# -- the requests --------------------------------------------------------------------------------------

def _imports():
    # Imported late so that ``compare`` runs without the solver, and so PYTHONPATH picks the tree.
    from catalog import builtin_catalog
    try:
        from solver.domain import Rail, Thrust, Vehicle
    except ImportError:   # the tree before the domain model's module was renamed
        from solver.config import Rail, Thrust, Vehicle
    from solver.field import (FieldDesign, RobustProblem, engine_out, roller_setting, sensitivities, setting_chart,
                              size_robust)
    from solver.sizing import DesignProblem, Objective, Requirements, size_catapult
    return dict(builtin_catalog=builtin_catalog, Rail=Rail, Thrust=Thrust, Vehicle=Vehicle, FieldDesign=FieldDesign,
                RobustProblem=RobustProblem, engine_out=engine_out, roller_setting=roller_setting,
                sensitivities=sensitivities, setting_chart=setting_chart, size_robust=size_robust,
                DesignProblem=DesignProblem, Objective=Objective, Requirements=Requirements,
                size_catapult=size_catapult)


#: Rubber's force rises about 3.4 % per +10 °C (ideal rubber, entropic elasticity); the built-in
#: cords carry no coefficient, so the temperature-dependent requests give them this one.
RUBBER_COEFFICIENT_PER_K = 0.0034
CORD_IDS = ("sandow-18", "shock-cord-16mm-derived", "shock-cord-20mm-derived", "mil-c-5651-5-8in-derived",
            "shock-cord-14mm-derived", "shock-cord-22mm-derived")


def fitting_length(p: dict, fraction: float) -> float:
    """A cord length [m] at ``fraction`` of the range the 20-80 % window and the rail's path allow."""
    L, P0, dmax = p["stroke_m"], p["cord_path_m"], p["roller_travel_m"]
    b_lo, b_hi = max(L / 0.6, P0 / 1.8), (P0 + 2 * dmax - L) / 1.2
    return b_lo + fraction * max(b_hi - b_lo, 0.0)


def requests() -> list[tuple[str, str, dict]]:
    """(name, kind, parameters) of the 30 requests; parameters are plain numbers drawn from :data:`SEED`."""
    rng = np.random.default_rng(SEED)
    out = []

    def common():
        return dict(uav_mass_kg=float(rng.uniform(35, 90)), cradle_mass_kg=float(rng.uniform(3, 8)),
                    friction=float(rng.uniform(0.05, 0.15)), thrust_n=float(rng.choice([0.0, 150.0, 250.0, 400.0])),
                    thrust_zero_speed_m_s=float(rng.choice([0.0, 60.0])),
                    stroke_m=float(rng.uniform(4.0, 6.5)), elevation_deg=float(rng.uniform(8, 20)),
                    cord_path_m=float(rng.uniform(13.5, 17.0)), roller_travel_m=float(rng.uniform(0.8, 2.2)),
                    stall_m_s=float(rng.uniform(15.5, 21.0)), max_g=float(rng.choice([8.0, 10.0, 12.0])),
                    cords=[str(c) for c in rng.choice(CORD_IDS, size=int(rng.integers(1, 4)), replace=False)])

    objectives = ("min_peak_acceleration", "min_cord_count", "min_stored_energy", "min_cord_mass")
    for i in range(14):
        p = common()
        p.update(objective=objectives[i % 4], alternatives=int(rng.integers(0, 4)),
                 max_cords=int(rng.integers(6, 17)),
                 cord_length_m=(fitting_length(p, float(rng.uniform(0.1, 0.9))) if i % 5 == 3 else None),
                 temperature_c=(float(rng.uniform(-20, 35)) if i % 3 == 1 else None),
                 include_cord_mass=bool(i % 7 != 2))
        if i == 11:
            p["max_g"] = 3.0   # a request that cannot work: the diagnosis is an answer too
        out.append((f"nominal-{i:02d}", "nominal", p))
    for i in range(8):
        p = common()
        p["cords"] = p["cords"][:2]
        p.update(objective=objectives[i % 4] if i != 3 else "min_peak_acceleration",
                 masses_kg=sorted({round(p["uav_mass_kg"] * f, 1) for f in (0.8, 1.1)}),
                 temperatures_c=sorted({float(round(rng.uniform(-15, 5))), float(round(rng.uniform(15, 35)))})[
                     : 1 + (i % 2)],
                 include_thrust_lost=bool(i == 5 and p["thrust_n"] > 0), alternatives=int(i % 2),
                 max_cords=int(rng.integers(8, 15)), cord_length_m=None, check_grid=[3, 2] if i % 3 == 0 else None,
                 stall_reference=bool(i % 2))
        if i == 6:
            p["max_g"] = 4.0   # infeasible: the blame is an answer too
        out.append((f"robust-{i:02d}", "robust", p))
    tools = ("chart", "sensitivities", "engine_out", "chart", "sensitivities", "engine_out", "roller", "chart")
    for i, tool in enumerate(tools):
        p = common()
        p.update(tool=tool, count=int(rng.integers(3, 10)), cord=p["cords"][0],
                 cord_length_m=fitting_length(p, float(rng.uniform(0.0, 1.0))),
                 temperature_c=(float(rng.uniform(-10, 30)) if i % 2 else None))
        if tool == "engine_out":
            p["thrust_n"] = 250.0
        # A start elongation inside the 20-80 % window, where the travel allows.
        start = float(rng.uniform(0.55, 0.75))
        p["roller_m"] = min(max(((1 + start) * p["cord_length_m"] - p["cord_path_m"]) / 2,
                                0.0), p["roller_travel_m"])
        p["masses_kg"] = [round(p["uav_mass_kg"] * f, 2) for f in (0.7, 1.0, 1.3)]
        p["temperatures_c"] = [-10.0, 10.0, 30.0]
        out.append((f"field-{i:02d}-{tool}", "field", p))
    return out


def inputs(p: dict, lib: dict):
    """The request's cords, vehicle, rail and requirements as solver objects."""
    import catalog  # noqa: F401
    cat = lib["builtin_catalog"]()
    cords = tuple(dataclasses.replace(cat.get(c), temperature_coefficient_per_k=RUBBER_COEFFICIENT_PER_K)
                  for c in p["cords"])
    Thrust, Vehicle, Rail = lib["Thrust"], lib["Vehicle"], lib["Rail"]
    thrust = Thrust(p["thrust_n"], p["thrust_zero_speed_m_s"] or None) if p["thrust_n"] else Thrust()
    vehicle = Vehicle(p["uav_mass_kg"], p["cradle_mass_kg"], p["friction"], thrust)
    rail = Rail(stroke_m=p["stroke_m"], elevation_rad=math.radians(p["elevation_deg"]),
                cord_path_length_m=p["cord_path_m"], roller_travel_m=p["roller_travel_m"])
    return cords, vehicle, rail, lib["Requirements"](max_acceleration_g=p["max_g"])


def answer(kind: str, p: dict, lib: dict):
    """The solver's answer to one request."""
    cords, vehicle, rail, req = inputs(p, lib)
    if kind == "nominal":
        problem = lib["DesignProblem"](
            vehicle, rail, p["stall_m_s"], cords, req, lib["Objective"](p["objective"]), p["max_cords"],
            p["cord_length_m"], p["alternatives"], p["include_cord_mass"], p["temperature_c"])
        return lib["size_catapult"](problem)
    if kind == "robust":
        problem = lib["RobustProblem"](
            vehicle=vehicle, rail=rail, stall_speed_m_s=p["stall_m_s"], cords=cords[:2],
            uav_masses_kg=tuple(p["masses_kg"]), temperatures_c=tuple(p["temperatures_c"]),
            include_thrust_lost=p["include_thrust_lost"], requirements=req,
            objective=lib["Objective"](p["objective"]), max_cords=p["max_cords"], alternatives=p["alternatives"],
            stall_speed_reference_mass_kg=p["uav_mass_kg"] if p["stall_reference"] else None,
            check_grid=None if p["check_grid"] is None else tuple(p["check_grid"]))
        return lib["size_robust"](problem)
    cord = cords[0]
    design = lib["FieldDesign"](vehicle, rail, cord, p["count"], p["cord_length_m"], p["stall_m_s"],
                                min(p["roller_m"], rail.roller_travel_m), req, p["temperature_c"])
    if p["tool"] == "chart":
        return lib["setting_chart"](design, p["masses_kg"], p["temperatures_c"])
    if p["tool"] == "sensitivities":
        return lib["sensitivities"](design)
    if p["tool"] == "engine_out":
        return lib["engine_out"](design)
    return lib["roller_setting"](design, p["masses_kg"][0], p["temperatures_c"][0])


def figures(obj, depth: int = 0):
    """Every figure of an answer as plain JSON values (dataclasses walked field by field)."""
    if depth > 40:
        raise RecursionError("answer nests too deep")
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else repr(x)
    if isinstance(obj, np.ndarray):
        return [figures(v, depth + 1) for v in obj.tolist()]
    if isinstance(obj, dict):
        return {str(k): figures(v, depth + 1) for k, v in obj.items() if k not in SKIPPED_FIELDS}
    if isinstance(obj, (list, tuple)):
        return [figures(v, depth + 1) for v in obj]
    name = type(obj).__name__
    if name == "Cord":
        return {"cord_id": obj.id}
    if dataclasses.is_dataclass(obj):
        return {f.name: figures(getattr(obj, f.name), depth + 1) for f in dataclasses.fields(obj)
                if f.name not in SKIPPED_FIELDS}
    if hasattr(obj, "force_n"):   # a force curve: its points say it all
        return {"curve": type(obj).__name__}
    raise TypeError(f"no figures for {type(obj)!r}")


def dump(path: str) -> None:
    lib = _imports()
    out = {}
    for name, kind, params in requests():
        t0 = time.perf_counter()
        try:
            result = {"answer": figures(answer(kind, params, lib))}
        except ValueError as err:   # a refused request (LaunchError) is an answer too
            result = {"error": type(err).__name__, "message": str(err),
                      "details": figures(getattr(err, "details", {}))}
        out[name] = {"request": params, **result}
        print(f"{name:28s} {time.perf_counter() - t0:6.2f} s  "
              f"{summary(result)}", flush=True)
    with open(path, "w") as fh:
        json.dump(out, fh, indent=1, sort_keys=True)


def summary(result: dict) -> str:
    if "error" in result:
        return f"refused: {result['message'][:70]}"
    a = result["answer"]
    if isinstance(a, dict):
        for key in ("status", "feasible", "message"):
            if key in a:
                return f"{key} = {str(a[key])[:80]}"
    return ""


_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _texts_agree(a: str, b: str) -> bool:
    """Equal, or equal but for numbers that differ by at most one unit in their last printed digit."""
    if a == b:
        return True
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        return False
    for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b)):
        if x == y:
            continue
        digits = x.split("e")[0].split("E")[0]
        decimals = len(digits.split(".")[1]) if "." in digits else 0
        exponent = int(x.lower().split("e")[1]) if "e" in x.lower() else 0
        if abs(float(x) - float(y)) > 1.000001 * 10.0 ** (exponent - decimals):
            return False
    return True


def differences(a, b, where: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{where}/{k}: only in {'after' if k not in a else 'before'}")
            else:
                out.extend(differences(a[k], b[k], f"{where}/{k}"))
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items before, {len(b)} after"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out.extend(differences(x, y, f"{where}[{i}]"))
        return out
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return [] if a == b else [f"{where}: {a!r} before, {b!r} after"]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        ok = abs(a - b) <= max(RTOL * max(abs(a), abs(b)), ATOL)
        return [] if ok else [f"{where}: {a!r} before, {b!r} after (relative {abs(a - b) / max(abs(a), 1e-300):.2e})"]
    if isinstance(a, str) and isinstance(b, str):
        return [] if _texts_agree(a, b) else [f"{where}: text differs:\n    before {a!r}\n    after  {b!r}"]
    return [] if a == b else [f"{where}: {a!r} before, {b!r} after"]


def compare(before_path: str, after_path: str) -> int:
    with open(before_path) as fh:
        before = json.load(fh)
    with open(after_path) as fh:
        after = json.load(fh)
    diffs = differences(before, after)
    names = sorted(set(before) | set(after))
    bad = sorted({d.split("/")[1].split("[")[0] for d in diffs})
    print(f"{len(names)} requests, {len(names) - len(bad)} identical (1e-9 relative, texts to the last digit)")
    for d in diffs[:40]:
        print("  " + d)
    if len(diffs) > 40:
        print(f"  ... {len(diffs) - 40} more")
    return 1 if diffs else 0


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "dump":
        dump(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
