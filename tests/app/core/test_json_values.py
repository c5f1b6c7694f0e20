"""Stored documents' JSON text: the values json.dumps (the standard library, the reference) writes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.core import json_values

DOCUMENT = {"exit_speed_m_s": 21.505000000000003, "tiny": 5e-324, "huge": 1.7976931348623157e308, "count": 4,
            "ids": ["paper-18", "ø18 – élastique"], "negative_zero": -0.0, "exponent": 1e-05,
            "nested": [{"a": None, "b": True, "c": [0.1, 0.2, 0.30000000000000004]}]}


def test_a_document_reads_back_as_the_values_the_standard_library_writes():
    assert json.loads(json_values.dumps(DOCUMENT)) == json.loads(json.dumps(DOCUMENT)) == DOCUMENT


@pytest.mark.parametrize("document", [{"digits": 10**30}, {3: "an integer key"}, {"lone": "\ud800"}])
def test_what_orjson_refuses_is_written_as_the_standard_library_does(document):
    assert json.loads(json_values.dumps(document)) == json.loads(json.dumps(document))


@pytest.mark.parametrize("value", [np.float64(0.1), np.int64(7), np.array([1.5, 2.5])])
def test_numpy_values_are_written_as_plain_ones(value):
    assert json.loads(json_values.dumps({"v": value})) == {"v": np.asarray(value).tolist()}
