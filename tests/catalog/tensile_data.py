"""Generated tensile tests of a known curve pair (the reference the fitting tests compare with).

The pair is written here in closed form, independently of the fitting code:
a cubic loading curve, rising everywhere (its slope 2500 − 6000ε + 6000ε²
has no real root), and an unloading curve that is the loading one times
0.7 … 1.0 (meeting it at the turning strain 0.9, as real branches do).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad

TOP_STRAIN = 0.9
#: Force per cycle added to both branches [N]: a known cycle-to-cycle scatter (sample std 5.164 N).
CYCLE_OFFSETS_N = (0.0, -6.0, -2.0, 2.0, 6.0)
#: The first cycle of a new specimen pulls harder (Mullins effect).
MULLINS_FACTOR = 1.35
NOISE_N = 3.0
REFERENCE_TEMPERATURE_C = 20.0
TRUE_COEFFICIENT_PER_K = 0.004


def loading_n(strain, temperature_c: float = REFERENCE_TEMPERATURE_C):
    e = np.asarray(strain, dtype=float)
    return (2500 * e - 3000 * e**2 + 2000 * e**3) * (1 + TRUE_COEFFICIENT_PER_K * (temperature_c - 20.0))


def unloading_n(strain, temperature_c: float = REFERENCE_TEMPERATURE_C):
    e = np.asarray(strain, dtype=float)
    return loading_n(e, temperature_c) * (0.7 + 0.3 * e / TOP_STRAIN)


def true_hysteresis_loss(lo: float = 0.0, hi: float = TOP_STRAIN) -> float:
    """(∫ loading − ∫ unloading) / ∫ loading, by adaptive quadrature."""
    w_load = quad(lambda e: float(loading_n(e)), lo, hi)[0]
    w_unload = quad(lambda e: float(unloading_n(e)), lo, hi)[0]
    return (w_load - w_unload) / w_load


def true_cycle_scatter_n() -> float:
    """Sample standard deviation of the offsets of the cycles after the first [N]."""
    return float(np.std(CYCLE_OFFSETS_N[1:], ddof=1))


def samples(*, cycles: int = 5, points: int = 150, temperature_c: float = REFERENCE_TEMPERATURE_C,
            seed: int = 1, with_columns: bool = False) -> list[dict]:
    """Triangle-wave cycles 0 → 0.9 → 0 in strain, noisy forces, a Mullins first cycle."""
    rng = np.random.default_rng(seed)
    rows = []
    up = np.linspace(0.0, TOP_STRAIN, points)
    down = up[::-1][1:]
    for c in range(cycles):
        factor = MULLINS_FACTOR if c == 0 else 1.0
        offset = CYCLE_OFFSETS_N[c % len(CYCLE_OFFSETS_N)]
        for direction, strains, curve in (("load", up, loading_n), ("unload", down, unloading_n)):
            for e in strains:
                force = max(0.0, factor * float(curve(e, temperature_c)) + offset + rng.normal(0.0, NOISE_N))
                row = {"strain": float(e), "force_n": force}
                if with_columns:
                    row.update(cycle=c + 1, direction=direction)
                rows.append(row)
    return rows


def csv_text(rows: list[dict], gauge_length_m: float) -> str:
    """The rows as a rig's CSV: extension in mm over the gauge length."""
    lines = ["extension_mm,force_n"]
    lines += [f"{r['strain'] * gauge_length_m * 1000:.5f},{r['force_n']:.4f}" for r in rows]
    return "\n".join(lines) + "\n"
