"""Contract fuzzing: schemathesis against the running service's own OpenAPI schema, every operation.

The real server (``python -m app``, one solver process, SQLite in a temporary
directory) on a loopback port; its ``/openapi.json`` is the contract. For
every operation schemathesis sends the schema's examples, then generated
requests that fit the schema and requests that break it (``positive`` and
``negative`` modes), and every response must:

* not be a 5xx (``not_a_server_error``);
* have a status the operation declares (``status_code_conformance``);
* have the declared media type (``content_type_conformance``), and a body
  that matches the declared schema (``response_schema_conformance``) and
  declared headers (``response_headers_conformance``);
* reject a request that breaks the schema with a 4xx (``negative_data_rejection``).

Path identifiers: half of the requests that name a stored resource name a
real one (made on start), so the 200 responses of the read operations are
checked too, not only their 404s. The sizing time limit is cut to 3 s so a
generated request for the whole catalogue cannot hold the run.

CI: ``EXAMPLES`` per operation. ``make test-full`` (``--run-slow``) runs ``test_contract_deep`` and
``test_contract_stateful``: schemathesis' stateful phase, which chains calls through the links it infers from
the schema (a POST's ``id`` into the ``{..._id}`` of the reads, cancels and deletes that follow), with the same
checks on every response of every sequence. No check is excluded.

One exception is kept, in :func:`_fuzz`: a negative case whose only failure is ``negative_data_rejection``
and whose query, as it goes on the wire, fits the schema (:func:`_query_fits_as_sent`). A query carries
text, and a one-item array is sent as the bare value, so some of schemathesis' negations cannot be told
from valid requests on the wire. Schemathesis 4.32.5 already lets most of these pass; one it did not:
``temperature_c=-4.3488169679111254e-45`` on ``GET /api/v1/designs/{design_id}/setting-chart.svg``, whose
schema is an array of numbers in [-60, 60] or null. The bare value is a valid one-item array, and the
server rightly answered 200. Later, on the same operation, ``temperature_c=1e-14`` came with both masses negated
as values that send nothing (an empty array, or null items), so the server saw them absent (:func:`_sent_texts`).
Each such case is counted in the run's figures.
"""

from __future__ import annotations

import functools
import itertools
import math
import types

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.core.failures import AcceptedNegativeData, FailureGroup
from schemathesis.core.parameters import ParameterLocation
from schemathesis.specs.openapi.checks import (content_type_conformance, negative_data_rejection,
                                               response_headers_conformance, response_schema_conformance,
                                               status_code_conformance)

from app.core.config import Settings
from app.main import create_app
from app.schemas.examples import CALIBRATION_EXAMPLE, CORD_EXAMPLE, DESIGN_EXAMPLE, SIMULATION_EXAMPLE
from app.schemas.trade_studies import TRADE_STUDY_EXAMPLE
from tests.app.helpers import live_server, sqlite_url
from tests.reliability.conftest import record

EXAMPLES = 25
DEEP_EXAMPLES = 100

CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance,
          response_headers_conformance, negative_data_rejection]


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory):
    directory = tmp_path_factory.mktemp("fuzz")
    environment = {f"CATAPULT_{name.upper()}": str(value) for name, value in SERVER_LIMITS.items()}
    with live_server(sqlite_url(directory / "fuzz.sqlite3"), directory / "server.log", workers=1,
                     **environment) as (base, _):
        with httpx.Client(base_url=base, timeout=60) as http:
            assert http.get("/openapi.json").json() == service_schema(), "the server serves another contract"
            design = http.post("/api/v1/designs", json=DESIGN_EXAMPLE)
            simulation = http.post("/api/v1/simulations", json=SIMULATION_EXAMPLE)
            cord = http.post("/api/v1/cords", json={**CORD_EXAMPLE, "id": "fuzz-seed"})
            batch = http.post("/api/v1/batches", json={"cases": [DESIGN_EXAMPLE]})
            study = http.post("/api/v1/trade-studies", json=TRADE_STUDY_EXAMPLE)
            calibration = http.post("/api/v1/calibrations", json=CALIBRATION_EXAMPLE)
            assert [r.status_code for r in (design, simulation, cord, batch, study, calibration)] == [
                201, 201, 201, 202, 201, 201]
            known = {"design_id": design.json()["id"], "simulation_id": simulation.json()["id"],
                     "cord_id": "fuzz-seed", "batch_id": batch.json()["id"], "study_id": study.json()["id"],
                     "calibration_id": calibration.json()["id"]}
        yield base, known


#: What the fuzzed server is told (environment) and the same as settings, to build its schema here.
SERVER_LIMITS = {"solver_time_limit_s": 3.0, "max_batch_cases": 20}


def service_schema() -> dict:
    """The OpenAPI document of the service as configured for the fuzzed server (no database is touched)."""
    return create_app(Settings(database_url="sqlite://", **SERVER_LIMITS)).openapi()


# Loaded at collection (schemathesis' lazy fixture loader does not work with this pytest); the fixture below
# checks that the running server serves this very document.
schema = schemathesis.openapi.from_dict(service_schema())
_alternate = itertools.count()


def _fuzz(case, fuzz_server) -> None:
    base, known = fuzz_server
    # Every other request naming a stored resource names a real one (never for DELETE: the seed must stay).
    if case.path_parameters and case.method.upper() != "DELETE" and next(_alternate) % 2 == 0:
        for name in case.path_parameters:
            if name in known:
                case.path_parameters[name] = known[name]
    try:
        case.call_and_validate(base_url=base, checks=CHECKS, timeout=60)
    except FailureGroup as failures:
        # The one exception kept (see the module docstring): every other check passed, and the server
        # was right to accept what actually reached it.
        if not (all(isinstance(failure, AcceptedNegativeData) for failure in failures.exceptions)
                and _query_fits_as_sent(case)):
            raise
        record("contract fuzzing: negative cases valid as sent (query text), accepted", 1)
    record("contract fuzzing: requests sent", 1)


def _query_fits_as_sent(case) -> bool:
    """Whether only the query of ``case`` is negated, and the query's text, read as the server reads it, fits
    every query parameter's schema. Only schemas of numbers, arrays of them and null are judged (False for any
    other)."""
    meta = case.meta
    others = (ParameterLocation.PATH, ParameterLocation.HEADER, ParameterLocation.COOKIE, ParameterLocation.BODY)
    if meta is None or any(meta.is_negative_at(location) for location in others):
        return False
    declared = _query_parameters()[(case.path, case.method.lower())]
    for name, value in (case.query or {}).items():
        if name not in declared:
            return False
        schema, required = declared[name]
        texts = _sent_texts(value)
        if not (_fits(texts, schema) if texts else not required):      # nothing sent: the parameter is absent
            return False
    return True


def _sent_texts(value) -> list[str]:
    """The texts a query value goes on the wire as: schemathesis sends ``{}`` as an empty text, and requests
    repeats the parameter once per item of a list and drops ``None`` (alone or as an item), so ``None`` and ``[]``
    send nothing."""
    if value == {}:
        return [""]
    items = value if isinstance(value, (list, tuple)) else [value]
    return [str(item) for item in items if item is not None]


@functools.cache
def _query_parameters() -> dict[tuple[str, str], dict[str, tuple[dict, bool]]]:
    """Each operation's query parameters with their schemas and whether they are required, by (path, method), from
    the service's own document: built once, not on every case hypothesis replays while it shrinks a failure."""
    return {(path, method): {parameter["name"]: (parameter["schema"], parameter.get("required", False))
                             for parameter in operation.get("parameters", []) if parameter["in"] == "query"}
            for path, operations in service_schema()["paths"].items() for method, operation in operations.items()}


def _fits(texts: list[str], schema: dict) -> bool:
    """Whether the repeated query values ``texts`` fit ``schema`` read as numbers, one number, or a list."""
    if "anyOf" in schema:
        return any(_fits(texts, branch) for branch in schema["anyOf"])
    kind = schema.get("type")
    if kind == "array":
        return (len(texts) <= schema.get("maxItems", len(texts)) and len(texts) >= schema.get("minItems", 0)
                and all(_fits([text], schema.get("items", {})) for text in texts))
    if kind in ("number", "integer") and len(texts) == 1:
        try:
            number = float(texts[0]) if kind == "number" else int(texts[0])
        except ValueError:
            return False
        return (schema.get("minimum", -math.inf) <= number <= schema.get("maximum", math.inf)
                and schema.get("exclusiveMinimum", -math.inf) < number < schema.get("exclusiveMaximum", math.inf))
    return False


@schema.parametrize()
@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
def test_contract(case, fuzz_server):
    _fuzz(case, fuzz_server)


@pytest.mark.slow
@schema.parametrize()
@settings(max_examples=DEEP_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
def test_contract_deep(case, fuzz_server):
    _fuzz(case, fuzz_server)


#: Sequences the stateful run tries, and the most calls in one.
STATEFUL_SEQUENCES = 150
STATEFUL_STEPS = 8


@pytest.mark.slow
def test_contract_stateful(fuzz_server):
    base, _ = fuzz_server
    steps = itertools.count()

    class ServiceStateMachine(schema.as_state_machine()):
        def get_call_kwargs(self, case):
            return {"base_url": base, "timeout": 60}

        def validate_response(self, response, case, additional_checks=None, **kwargs):
            next(steps)
            case.validate_response(response, checks=CHECKS, transport_kwargs=kwargs)

    assert ServiceStateMachine.bundles, "schemathesis found no links between the operations: nothing to chain"
    ServiceStateMachine.run(settings=settings(max_examples=STATEFUL_SEQUENCES, stateful_step_count=STATEFUL_STEPS,
                                              deadline=None, suppress_health_check=list(HealthCheck)))
    record("contract fuzzing: stateful calls", next(steps))


def test_the_kept_exception_judges_the_query_text_as_the_server_reads_it():
    """:func:`_fits` on the schema of the case that schemathesis flagged, and on what must stay a failure."""
    temperature, _ = _query_parameters()[("/api/v1/designs/{design_id}/setting-chart.svg", "get")]["temperature_c"]
    assert _fits(["-4.3488169679111254e-45"], temperature)          # the flagged case: a valid one-item array
    assert _fits(["-60", "12.5", "60"], temperature)
    assert not _fits(["60.5"], temperature)                           # out of range
    assert not _fits(["warm"], temperature) and not _fits(["nan"], temperature)
    assert not _fits([str(t) for t in range(11)], temperature)        # more than maxItems
    assert not _fits(["1"], {"type": "string"})                       # a schema it does not judge


def test_the_kept_exception_reads_a_query_value_that_sends_nothing_as_an_absent_parameter():
    """The second case schemathesis flagged there: ``temperature_c=1e-14`` with both masses negated as values that
    never reach the wire, so the server saw a valid query and rightly answered 200."""
    assert _sent_texts([]) == [] and _sent_texts(None) == [] and _sent_texts([None, 2.5]) == ["2.5"]
    assert _sent_texts({}) == [""] and _sent_texts(1e-14) == ["1e-14"] and _sent_texts([1, 2]) == ["1", "2"]
    parameters = _query_parameters()[("/api/v1/designs/{design_id}/setting-chart.svg", "get")]
    mass, required = parameters["uav_mass_min_kg"]
    assert not required and not _fits(_sent_texts({}), mass)          # sent as an empty text: still a failure
    assert not _fits(["0"], mass) and _fits(["0.5"], mass)

    class Meta:
        @staticmethod
        def is_negative_at(location):
            return location == ParameterLocation.QUERY

    def flagged(query):
        return types.SimpleNamespace(meta=Meta(), path="/api/v1/designs/{design_id}/setting-chart.svg",
                                     method="GET", query=query)

    assert _query_fits_as_sent(flagged({"temperature_c": 1e-14, "uav_mass_min_kg": [], "uav_mass_max_kg": []}))
    assert _query_fits_as_sent(flagged({"temperature_c": [None], "uav_mass_max_kg": None}))
    assert not _query_fits_as_sent(flagged({"temperature_c": 1e-14, "uav_mass_min_kg": {}}))
    assert not _query_fits_as_sent(flagged({"temperature_c": 61}))
