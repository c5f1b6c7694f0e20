"""Each response block that is built from a solver object names exactly that object's figures.

The API's response models are the contract; ``app.services.results.block``
builds each from the solver's dataclass by attribute. A figure added to the
solver but not to the schema would be dropped silently, and a schema field
the solver does not have would fail at run time: this test names either.
Fields that are deliberately not answered (the trajectory goes to its own
endpoint; the engine-out check's full re-simulation is summarised by its
scalars) are listed here, with why.
"""

from __future__ import annotations

import dataclasses

import pytest

from app.schemas import designs as design_schemas
from app.schemas import field as field_schemas
from app.schemas import performance as performance_schemas
from solver import simulate
from solver.field.engine_out import EngineOutCheck as SolverEngineOutCheck
from solver.field.sensitivity import Sensitivity as SolverSensitivity, SensitivityReport as SolverSensitivityReport
from solver.sizing import problem

#: (solver dataclass, response model, solver fields not answered, schema fields the solver has as properties)
PAIRS = [
    (simulate.LaunchResult, performance_schemas.Performance, {"trajectory"}, set()),
    (simulate.EnergyBalance, performance_schemas.EnergyBalance, set(), {"relative_residual"}),
    (problem.DesignChoice, design_schemas.DesignChoice, set(), set()),
    (problem.ConstraintMargin, design_schemas.ConstraintMargin, set(), set()),
    (problem.Diagnosis, design_schemas.Diagnosis, set(), set()),
    (problem.SolverStats, design_schemas.SolverStats, set(), set()),
    (SolverEngineOutCheck, field_schemas.EngineOutCheck, {"performance"}, set()),
    (SolverSensitivity, field_schemas.Sensitivity, set(), set()),
    (SolverSensitivityReport, field_schemas.SensitivityReport, set(), {"gravity_m_s2"}),
]


@pytest.mark.parametrize("solver_type, model, unanswered, properties", PAIRS,
                         ids=[f"{p[0].__name__}-{p[1].__name__}" for p in PAIRS])
def test_schema_and_solver_name_the_same_figures(solver_type, model, unanswered, properties):
    solver_fields = {f.name for f in dataclasses.fields(solver_type)}
    schema_fields = set(model.model_fields)
    assert solver_fields - unanswered - schema_fields == set(), "solver figures the API would drop"
    assert schema_fields - solver_fields - properties == set(), "schema fields the solver does not have"
    for name in properties:
        assert isinstance(getattr(solver_type, name), property), name
    assert unanswered <= solver_fields, "an excluded field that no longer exists"
