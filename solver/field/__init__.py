"""Field tools: what designers and crews need beyond one nominal launch.

- :func:`setting_chart` / :func:`roller_setting`: the gentlest rear-roller
  setting for each UAV mass × temperature of a built catapult, or the limit
  that makes a case impossible (app.services.setting_chart_export prints it as CSV and SVG).
- :func:`size_robust`: one cord set (type, count, length) for every scenario
  of a mass × temperature (× thrust lost) set, with a setting per scenario,
  optimising the worst case; names the scenario that makes a request impossible.
- :func:`sensitivities`: derivatives of exit speed and peak g with respect to
  each physical input, by CasADi automatic differentiation, per unit and relative.
- :func:`engine_out`: the exit speed with zero thrust, flagged below stall.

Every function takes a :class:`FieldDesign` (``FieldDesign.from_sizing(problem,
outcome.best.design)`` makes one from a sizing answer) or, for robust
sizing, a :class:`RobustProblem`. Plain solver code: no web or database imports.
"""

from solver.field.design import FieldDesign, RollerRange
from solver.field.engine_out import EngineOutCheck, engine_out
from solver.field.robust import (RobustDesign, RobustOutcome, RobustProblem, Scenario, ScenarioSetting,
                                 ScenarioVerdict, robust_nlp, size_robust)
from solver.field.sensitivity import Sensitivity, SensitivityReport, sensitivities
from solver.field.setting_chart import LimitViolation, RollerSetting, SettingChart, roller_setting, setting_chart

__all__ = [
    "EngineOutCheck", "FieldDesign", "LimitViolation", "RobustDesign", "RobustOutcome", "RobustProblem",
    "RollerRange", "RollerSetting", "Scenario", "ScenarioSetting", "ScenarioVerdict", "Sensitivity",
    "SensitivityReport", "SettingChart", "engine_out", "robust_nlp", "roller_setting",
    "sensitivities", "setting_chart", "size_robust",
]
