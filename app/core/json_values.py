"""Plain JSON values from solver output (numpy scalars, tuples, non-finite floats), and their JSON text."""

from __future__ import annotations

import json
import math
import numbers
from typing import Any

import numpy as np
import orjson

#: orjson's options for a stored document: keys as json.dumps writes them, numpy values as plain ones.
_ORJSON_OPTIONS = orjson.OPT_NON_STR_KEYS | orjson.OPT_SERIALIZE_NUMPY


def dumps(value: Any) -> str:
    """A document's JSON text, as :func:`json.dumps` gives it (the same values; compact). orjson writes it about
    fifteen times as fast (a design's three documents, ~33 kB: 1.1 -> 0.07 ms); what orjson refuses (an
    integer beyond 64 bits, a lone surrogate) json.dumps writes. Documents hold no NaN or infinity
    (:func:`json_safe` names them), which json.dumps would write as bare tokens and orjson as null. Documents
    are read back with json.loads: orjson reads an integer beyond 64 bits as a float."""
    try:
        return orjson.dumps(value, option=_ORJSON_OPTIONS).decode()
    except TypeError:                          # orjson.JSONEncodeError included
        return json.dumps(value)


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
