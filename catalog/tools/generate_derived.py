"""Generate the derived built-in entries (``catalog/data/*-derived.toml``) from ``sandow-18.toml``.

Nothing here is measured. Each derived entry scales the published Ø18 mm
line by cross-section area, ``(d / 18 mm)²`` at the Ø18 entry's own strain
points (20, 50, 80 %, the paper's fit range; never extrapolated), and
estimates the mass per metre from an effective density of 1.13 g/cm³
(``1130 kg/m³ × π·d²/4``, rounded to two significant figures). MIL-C-5651
sizes carry their second-hand figures (the 1/4 in mass, ring test loads)
where cord-data.md has them.

Usage (from the repository root)::

    .venv/bin/python -m catalog.tools.generate_derived           # (re)write the files
    .venv/bin/python -m catalog.tools.generate_derived --check   # exit 1 if a file differs

The test suite checks that the committed files equal :func:`render_all`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parents[1] / "data"
BASE_FILE = DATA_DIR / "sandow-18.toml"
BASE_DIAMETER_MM = 18.0

#: Effective density of a braided rubber shock cord [kg/m³], from the 1/4 in
#: MIL-C-5651D figure 35.7 g/m (second-hand) over π·(6.35 mm)²/4.
EFFECTIVE_DENSITY_KG_M3 = 1130.0
#: 1 lbf [N].
NEWTON_PER_LBF = 4.4482216152605

METRIC_DIAMETERS_MM = (8.0, 10.0, 12.0, 14.0, 16.0, 20.0, 22.0, 25.0)
#: MIL-C-5651 standard diameters [in] as (numerator, denominator).
MIL_SIZES_IN = ((1, 4), (5, 16), (3, 8), (7, 16), (1, 2), (9, 16), (5, 8), (3, 4), (13, 16))

MIL_DIAMETER_SOURCE = ("MIL-C-5651D shock cord, standard diameters 1/4 ... 13/16 in "
                       "(aviation maintenance references)")
MIL_MASS_QUARTER_INCH = {
    "value": 0.0357,
    "status": "second-hand",
    "source": "MIL-C-5651D Table III, 2.4 lb / 100 ft for 1/4 in cord, as cited (not checked against the standard)",
    "note": "2.4 lb / 100 ft = 1.0886 kg / 30.48 m = 35.7 g/m",
}
_TEST_LOAD_SOURCE = ("a forum post quoting a manufacturer of MIL-C-5651D Type II shock-cord rings "
                     "(recorded in the project's reference notes, cord-data.md); the original is not identified")
#: Second-hand ring test loads [lbf] with the wording they were quoted in.
MIL_TEST_LOADS_LBF = {
    (5, 8): (750.0, "quoted as '750 lb (HD 900)': the heavy-duty ring is tested at 900 lb (4003 N)"),
    (3, 4): (950.0, "quoted as '950 lb (HD)': whether this is the standard or the heavy-duty ring is not stated"),
    (13, 16): (1160.0, "quoted as '1160 lb (HD 1460)': the heavy-duty ring is tested at 1460 lb (6494 N)"),
}

FIGURE_ORDER = ("diameter_mm", "loading", "unloading", "min_elongation", "max_elongation", "strain_limit",
                "rated_load_n", "breaking_load_n", "test_load_n", "mass_kg_per_m",
                "temperature_coefficient_per_k", "reference_temperature_c")
SCALAR_ORDER = ("id", "name", "manufacturer", "diameter_mm", "min_elongation", "max_elongation",
                "strain_limit", "mass_kg_per_m", "test_load_n")


def _base() -> dict:
    return tomllib.loads(BASE_FILE.read_text(encoding="utf-8"))


def _sig2(x: float) -> float:
    return float(f"{x:.2g}")


def _mass_kg_per_m(diameter_mm: float) -> tuple[float, float]:
    exact = EFFECTIVE_DENSITY_KG_M3 * math.pi * (diameter_mm / 1000.0) ** 2 / 4.0
    return exact, _sig2(exact)


def _fmt_mm(d: float) -> str:
    return f"{d:g}"


def _hysteresis_note(diameter_mm: float) -> str | None:
    if diameter_mm >= 20.0:
        return ("Hysteresis: the paper (Assumption 13) says makers show it for Ø >= 20 mm and it must be taken "
                "into account. No unloading curve is known for this entry, so a launch runs on the loading "
                "curve, which overstates the energy the cord returns.")
    if diameter_mm > BASE_DIAMETER_MM:
        return (f"Hysteresis: Ø {diameter_mm:g} mm lies between the paper's <= 18 mm (neglected) and >= 20 mm "
                "(must be taken into account, Assumption 13); no unloading curve is known for this entry.")
    return None


def entry(diameter_mm: float, cord_id: str, name: str, *, mil: tuple[int, int] | None = None) -> dict:
    """One derived entry as plain data in the file format."""
    base = _base()
    factor = (diameter_mm / BASE_DIAMETER_MM) ** 2
    strain = list(base["loading"]["strain"])
    force = [round(factor * f, 1) for f in base["loading"]["force_n"]]
    base_forces = ", ".join(f"{f:g}" for f in base["loading"]["force_n"])
    points = ", ".join(f"{100 * e:g}" for e in strain)
    data: dict = {
        "id": cord_id,
        "name": name,
        "manufacturer": "",
        "diameter_mm": diameter_mm,
        "min_elongation": base["min_elongation"],
        "max_elongation": base["max_elongation"],
        "strain_limit": base["strain_limit"],
        "loading": {"kind": "points", "strain": strain, "force_n": force},
    }
    sources: dict = {}
    if mil is None:
        sources["diameter_mm"] = {
            "status": "derived",
            "source": "nominal size chosen for the area-scaled range of this catalogue",
            "note": "not a catalogued product: a size at which the Ø18 mm line is scaled by cross-section area",
        }
    else:
        sources["diameter_mm"] = {"status": "published", "source": MIL_DIAMETER_SOURCE,
                                  "note": f"{mil[0]}/{mil[1]} in × 25.4 mm/in = {diameter_mm:g} mm"}
    sources["loading"] = {
        "status": "derived",
        "source": "area scaling of the Ø18 mm line (entry sandow-18: Novaković & Medar 2013, "
                  "Scientific Technical Review 63(3), eq. 25, from the Sandow Technic catalogue)",
        "note": (f"force = (d / 18 mm)² × the Ø18 force at {points} % = {factor:.6f} × [{base_forces}] N, "
                 "rounded to 0.1 N; an approximation, not a measurement; not extrapolated outside 20-80 %"),
    }
    for key in ("min_elongation", "max_elongation", "strain_limit"):
        sources[key] = dict(base["sources"][key])

    if mil == (1, 4):
        data["mass_kg_per_m"] = MIL_MASS_QUARTER_INCH["value"]
        sources["mass_kg_per_m"] = {k: v for k, v in MIL_MASS_QUARTER_INCH.items() if k != "value"}
    else:
        exact, rounded = _mass_kg_per_m(diameter_mm)
        data["mass_kg_per_m"] = rounded
        sources["mass_kg_per_m"] = {
            "status": "derived",
            "source": "effective density 1.13 g/cm³ (from the 1/4 in MIL-C-5651D figure 2.4 lb / 100 ft = "
                      "35.7 g/m, MIL-C-5651D Table III, second-hand)",
            "note": f"1130 kg/m³ × π·({diameter_mm / 1000:g} m)²/4 = {exact:.4f} kg/m, rounded to "
                    "2 significant figures; an estimate",
        }
    if mil in MIL_TEST_LOADS_LBF:
        lbf, wording = MIL_TEST_LOADS_LBF[mil]
        data["test_load_n"] = float(round(lbf * NEWTON_PER_LBF))
        sources["test_load_n"] = {
            "status": "second-hand",
            "source": _TEST_LOAD_SOURCE,
            "note": (f"{lbf:g} lbf × 4.448 N/lbf; {wording}. The stretch at the test is not stated and the "
                     "figure is for a ring (a closed loop), not one straight cord: not a rated load and not a "
                     "point of the curve"),
        }
    data["sources"] = {k: sources[k] for k in FIGURE_ORDER if k in sources}

    notes = [
        f"Derived entry, not a product: the published Ø18 mm Sandow Technic line scaled by cross-section area "
        f"(d / 18 mm)² = {factor:.4f}. Load a supplier's curve (CATAPULT_USER_CORDS) before relying on it.",
    ]
    if mil is not None:
        notes.append("MIL-C-5651D cord is natural-rubber strands in a braided cotton jacket, braided with the "
                     "strands pre-stretched about 3× (aviation maintenance references); its curve may differ "
                     "markedly from the Sandow line this entry is scaled from.")
    hysteresis = _hysteresis_note(diameter_mm)
    if hysteresis:
        notes.append(hysteresis)
    notes.append("No unloading curve, stiffness temperature coefficient, rated load or breaking load is known "
                 "for this entry.")
    data["notes"] = notes
    return data


def entries() -> list[dict]:
    """Every derived entry, metric sizes first."""
    out = []
    for d in METRIC_DIAMETERS_MM:
        out.append(entry(d, f"shock-cord-{_fmt_mm(d)}mm-derived",
                         f"Ø{_fmt_mm(d)} mm shock cord, area-scaled from Sandow Technic Ø18 (derived)"))
    for num, den in MIL_SIZES_IN:
        d = num / den * 25.4
        out.append(entry(round(d, 4), f"mil-c-5651-{num}-{den}in-derived",
                         f"MIL-C-5651 {num}/{den} in (Ø{d:.2f} mm) shock cord, area-scaled from "
                         "Sandow Technic Ø18 (derived)", mil=(num, den)))
    return out


def _value(v) -> str:
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return repr(float(v))
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def render(data: dict) -> str:
    """The TOML text of one entry."""
    lines = [
        f"# {data['name']}",
        "# GENERATED by catalog/tools/generate_derived.py from sandow-18.toml: do not edit by hand;",
        "# change the generator and re-run it. Figures per ONE cord; strain = elongation / un-stretched length.",
        "",
    ]
    for key in SCALAR_ORDER:
        if key in data:
            lines.append(f"{key} = {_value(data[key])}")
    lines.append("notes = [")
    lines.extend(f"    {_value(note)}," for note in data["notes"])
    lines.append("]")
    lines += ["", "[loading]"]
    lines += [f"{k} = {_value(v)}" for k, v in data["loading"].items()]
    for figure, src in data["sources"].items():
        lines += ["", f"[sources.{figure}]"]
        lines += [f"{k} = {_value(v)}" for k, v in src.items()]
    return "\n".join(lines) + "\n"


def render_all() -> dict[str, str]:
    """File name -> TOML text for every derived entry."""
    return {f"{data['id']}.toml": render(data) for data in entries()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 if a file differs")
    args = parser.parse_args(argv)
    differ = []
    for filename, text in render_all().items():
        path = DATA_DIR / filename
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current != text:
            differ.append(filename)
            if not args.check:
                path.write_text(text, encoding="utf-8")
    stale = sorted(p.name for p in DATA_DIR.glob("*-derived.toml") if p.name not in render_all())
    for name in stale:
        print(f"stale derived file (not generated any more): {name}", file=sys.stderr)
    if args.check:
        for name in differ:
            print(f"differs from the generator: {name}", file=sys.stderr)
        return 1 if differ or stale else 0
    for name in differ:
        print(f"wrote {DATA_DIR / name}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
