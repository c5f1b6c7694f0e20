"""The one table of solver input names → request paths names real solver inputs, and problems use it."""

from __future__ import annotations

import dataclasses
import inspect

import pytest

from app.core.errors import launch_problem
from app.core.solver_fields import REQUEST_PATHS, in_request_terms, request_path
from solver.domain import CordSet, Launch, LaunchError, Rail, Vehicle
from solver.field import FieldDesign, RobustProblem, setting_chart
from solver.simulate import simulate
from solver.sizing.problem import DesignChoice, DesignProblem

#: Each owner the solver names its inputs after: a dataclass (its fields) or a function (its parameters).
OWNERS = {"vehicle": Vehicle, "rail": Rail, "cord_set": CordSet, "launch": Launch, "design_problem": DesignProblem,
          "robust_problem": RobustProblem, "field_design": FieldDesign, "design_choice": DesignChoice,
          "setting_chart": setting_chart, "simulate": simulate}


def _parameters(owner) -> set[str]:
    if dataclasses.is_dataclass(owner):
        return {f.name for f in dataclasses.fields(owner)}
    return set(inspect.signature(owner).parameters)


@pytest.mark.parametrize("solver_name", sorted(REQUEST_PATHS))
def test_every_solver_name_is_an_input_of_its_owner(solver_name):
    owner, _, parameter = solver_name.partition(".")
    assert owner in OWNERS, f"{solver_name}: no solver owner {owner!r}"
    assert parameter in _parameters(OWNERS[owner]), f"{solver_name}: {owner} has no input {parameter!r}"


def test_a_solver_error_is_answered_with_the_request_path():
    with pytest.raises(LaunchError) as info:
        Vehicle(-70.0)
    assert info.value.details["field"] == "vehicle.uav_mass_kg"
    problem = launch_problem(info.value.reason, info.value.message, info.value.details)
    assert problem.errors[0]["field"] == "uav.mass_kg"
    assert problem.errors[0]["location"] == ["body", "uav", "mass_kg"]
    assert problem.extensions["details"]["field"] == "uav.mass_kg"
    assert problem.detail.startswith("uav.mass_kg: must be finite and > 0 kg")


def test_names_are_renamed_whole_and_nested():
    assert in_request_terms("shots.0: vehicle.uav_mass_kg: must be > 0") == "shots.0: uav.mass_kg: must be > 0"
    assert in_request_terms("see cord_set.count.") == "see configuration.count."
    assert in_request_terms("myvehicle.uav_mass_kg or vehicle.uav_mass_kg_x") == \
        "myvehicle.uav_mass_kg or vehicle.uav_mass_kg_x"
    assert request_path("requirements.speed_margin") == "requirements.speed_margin"
