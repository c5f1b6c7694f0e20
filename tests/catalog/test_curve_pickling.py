"""A curve crosses to a solver worker as its two tables; the worker's copy is the curve, and is rebuilt once.

The reference is the curve's own data: the forces at its tabulated points, and the derived tables of a curve
built afresh from the same points.
"""

from __future__ import annotations

import pickle

import numpy as np

import catalog.curves as curves
from catalog.bounded_cache import BoundedCache
from catalog.curves import ForceCurve

STRAIN = (0.1, 0.3, 0.5, 0.7, 0.9)
FORCE = (300.0, 560.0, 760.0, 990.0, 1300.0)


def test_an_unpickled_curve_is_the_same_curve_with_the_same_tables():
    curve = ForceCurve.from_points(STRAIN, FORCE)
    back = pickle.loads(pickle.dumps(curve))
    assert back == curve
    assert [float(back.force_n(e)) for e in STRAIN] == [float(curve.force_n(e)) for e in STRAIN]
    fresh = ForceCurve.from_points(STRAIN, FORCE)
    np.testing.assert_array_equal(back._cumulative, fresh._cumulative)      # derived tables rebuilt exactly
    assert back._cf_list == fresh._cf_list and back._bp_list == fresh._bp_list
    assert float(back.antiderivative_n(0.9)) == float(curve.antiderivative_n(0.9))


def test_the_same_tables_unpickle_to_one_curve_and_the_kept_ones_are_bounded(monkeypatch):
    monkeypatch.setattr(curves, "_unpickled", BoundedCache(3))          # three kept, none yet
    blob = pickle.dumps(ForceCurve.from_points(STRAIN, FORCE))
    assert pickle.loads(blob) is pickle.loads(blob)
    scaled = [pickle.dumps(ForceCurve.from_points(STRAIN, FORCE).scaled(1.0 + k / 10)) for k in range(1, 6)]
    loaded = [pickle.loads(b) for b in scaled]
    assert len(curves._unpickled) == 3
    assert [float(c.force_n(0.5)) for c in loaded] == [760.0 * (1.0 + k / 10) for k in range(1, 6)]
    assert pickle.loads(blob) is not None and len(curves._unpickled) == 3
