"""A robust outcome, a setting chart, an engine-out check and sensitivities, as the API answers them: built
from the solver objects, JSON-ready.

The solver objects come from the solver tests' own fixtures (the paper's rail and cord); each answer here
is the API block :mod:`app.services.results` builds from them by attribute.
"""

from __future__ import annotations

import dataclasses
import json

from app.schemas.field import EngineOutCheck, SensitivityReport
from app.schemas.robust import RobustDesignResponse
from app.services import results
from solver.field.engine_out import engine_out
from solver.field.robust import RobustOutcome
from solver.field.sensitivity import sensitivities
from tests.solver.test_field_robust import outcome  # noqa: F401  (fixture)
from tests.solver.test_field_setting_chart import (MASSES_KG, TEMPERATURES_C, chart, design,  # noqa: F401
                                                   nominal, problem)


def test_json_ready_robust_outcome(outcome):
    text = json.dumps(results.robust_outcome(outcome), allow_nan=False)
    assert json.loads(text)["best"]["count"] == outcome.best.count


def test_robust_outcome_answers_every_figure_of_the_solver(outcome):
    answered = set(results.robust_outcome(outcome))
    solver_fields = {f.name for f in dataclasses.fields(RobustOutcome)}
    assert answered == solver_fields - {"stats"} | {"solver"}      # the stats are answered as "solver"
    assert answered <= set(RobustDesignResponse.model_fields)


def test_json_ready_setting_chart(chart):
    text = json.dumps(results.setting_chart(chart), allow_nan=False)
    back = json.loads(text)
    assert len(back["cells"]) == len(MASSES_KG) * len(TEMPERATURES_C)
    assert back["cells"][0]["uav_mass_kg"] == MASSES_KG[0]


def test_json_ready_engine_out_check(design):
    check = engine_out(design)
    back = json.loads(json.dumps(results.block(EngineOutCheck, check), allow_nan=False))
    assert back["exit_speed_m_s"] == check.exit_speed_m_s
    assert back["setting_for_required_speed"]["message"] == check.setting_for_required_speed.message


def test_json_ready_sensitivities(design):
    report = sensitivities(design)
    back = json.loads(json.dumps(results.block(SensitivityReport, report), allow_nan=False))
    assert {i["name"] for i in back["inputs"]} == set(report.names())
    assert back["gravity_m_s2"] == report.gravity_m_s2
