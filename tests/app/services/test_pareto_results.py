"""A Pareto search stopped by its time limit is still an answer: no design, status time_limit."""

from __future__ import annotations

import dataclasses

from app.schemas.designs import DesignRequest, DesignResponse
from app.schemas.examples import DESIGN_EXAMPLE
from app.services import designs, pareto_results
from solver.sizing.pareto import pareto_front
from tests.solver.test_sizing_bruteforce import SANDOW_18, paper_case, service_problem


def test_time_limit_before_any_design_is_an_answer_without_one():
    problem = dataclasses.replace(service_problem(paper_case(cords=(SANDOW_18,))), time_limit_s=1e-9)
    front = pareto_front(problem)
    assert front.status == "time_limit" and not front.success and front.points == [] and front.stats.timed_out
    outcome = pareto_results.outcome(front)
    assert outcome["design"] is None and outcome["pareto_front"] == [] and outcome["objective"] == "pareto"
    request = DesignRequest.model_validate({**DESIGN_EXAMPLE, "search": {"objective": "pareto"}})
    case = designs.new_case(request.model_dump(mode="json"), {"outcome": outcome, "trajectory": None})
    DesignResponse.model_validate(case.response)              # the documented answer, links without plots
    assert case.response["links"]["pareto"] is None and case.response["links"]["cord"] is None
