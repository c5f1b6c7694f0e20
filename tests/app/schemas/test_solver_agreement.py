"""Each response block that is built from a solver object names exactly that object's figures.

The API's response models are the contract; ``app.services.results.block``
builds each from the solver's dataclass by attribute. A figure added to the
solver but not to the schema would be dropped silently, and a schema field
the solver does not have would fail at run time: this test names either.
Fields that are deliberately not answered (the trajectory goes to its own
endpoint; the engine-out check's full re-simulation is summarised by its
scalars, and its nominal launch is the design's own performance, kept for the
sensitivities to differentiate) are listed here, with why.
"""

from __future__ import annotations

import dataclasses

import pytest

from app.schemas import designs as design_schemas
from app.schemas import field as field_schemas
from app.schemas import performance as performance_schemas
from app.schemas import robust as robust_schemas
from solver import simulate
from solver.field import robust
from solver.field.setting_chart import LimitViolation, RailRollerRange, RollerSetting, SettingChart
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
    (SolverEngineOutCheck, field_schemas.EngineOutCheck, {"performance", "nominal_performance"}, set()),
    (SolverSensitivity, field_schemas.Sensitivity, set(), set()),
    (SolverSensitivityReport, field_schemas.SensitivityReport, set(), {"gravity_m_s2"}),
    (SettingChart, field_schemas.ChartFigures, {"design", "roller_range"},
     {"cord_id", "count", "cord_length_m", "max_acceleration_g", "gravity_m_s2", "elongation_window",
      "roller_range_m"}),
    (RailRollerRange, field_schemas.RollerRange, set(), set()),
    (RollerSetting, field_schemas.RollerSetting, set(), {"limit", "message"}),
    (LimitViolation, field_schemas.LimitViolation, set(), set()),
    (robust.Scenario, robust_schemas.Scenario, set(), {"label"}),
    (robust.ScenarioSetting, robust_schemas.ScenarioSetting, {"performance"},
     {"exit_speed_m_s", "peak_acceleration_g", "launch_time_s", "start_elongation", "end_elongation",
      "max_cord_force_n", "stored_energy_j", "warnings"}),
    (robust.RobustDesign, robust_schemas.RobustChoice, set(), set()),
    (robust.ScenarioVerdict, robust_schemas.ScenarioVerdict, set(), set()),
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
