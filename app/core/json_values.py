"""Plain JSON values from solver output (numpy scalars, tuples, non-finite floats)."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


def json_safe(value: Any) -> Any:
    """Plain JSON value: numpy scalars to int, bool or float, tuples to lists, non-finite floats to their name."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if math.isfinite(number) else str(number)
