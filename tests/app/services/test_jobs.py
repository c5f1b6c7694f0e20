"""The worker jobs: what a worker's warm-up leaves built for the requests that follow."""

from __future__ import annotations

import copy
from concurrent.futures import ThreadPoolExecutor

from app.schemas.designs import DesignRequest
from app.schemas.examples import DESIGN_EXAMPLE
from app.services import designs, jobs
from app.services.cords import base_catalog
from solver import per_thread


def after_the_warm_up(work):
    """``work()`` after the warm-up, both in a thread of its own (an empty function cache, as a new worker has):
    what it returns, or what it raises."""
    def worker():
        jobs.warm_up()
        return work()

    with ThreadPoolExecutor(max_workers=1) as thread:
        return thread.submit(worker).result()


def whole_catalogue_builds(stall_speeds_m_s: tuple[float, ...]) -> list[tuple[str, int]]:
    """After the warm-up (:func:`after_the_warm_up`), the OpenAPI example over the whole built-in catalogue at each
    stall speed; each design's status and how many functions its sizing built."""
    catalog = base_catalog(None)

    def work() -> list[tuple[str, int]]:
        seen = []
        for stall_speed_m_s in stall_speeds_m_s:
            body = copy.deepcopy(DESIGN_EXAMPLE)
            del body["search"]["cord_ids"]
            body["uav"]["stall_speed_m_s"] = stall_speed_m_s
            job, args = designs.job_for(designs.prepare(DesignRequest.model_validate(body), catalog, 30.0))
            before = per_thread.cache_info()["builds"]
            outcome = job(*args)["outcome"]
            seen.append((outcome["status"], per_thread.cache_info()["builds"] - before))
        return seen

    return after_the_warm_up(work)


def test_after_the_warm_up_neither_a_feasible_nor_an_infeasible_whole_catalogue_design_builds_a_function():
    # 18 m/s: the paper's UAV is launched (its stall speed is 18.7 m/s in the paper); 24 m/s needs 27.6 m/s at the
    # rail's end, beyond what any built-in set reaches on the paper's 5 m rail within 10 g.
    seen = whole_catalogue_builds((18.0, 24.0))
    assert [status for status, _ in seen] == ["optimal", "infeasible"]
    assert [built for _, built in seen] == [0, 0], "a first infeasible answer built the diagnosis's functions"


def test_after_the_warm_up_the_field_tools_first_read_builds_no_function():
    """A stored design's tools on first read, as their endpoints answer it: the engine-out check with its setting
    search, the sensitivities and a setting chart, for the paper's 5 × sandow-18 cut to 9 m at 0.65 m of roller."""
    from solver.domain import Rail
    from solver.field import FieldDesign, engine_out, sensitivities, setting_chart

    def work() -> int:
        design = FieldDesign(jobs.paper_launch().vehicle, Rail(5.0, 0.175, 14.5, 1.0),
                             base_catalog(None).get("sandow-18"), count=5, cord_length_m=9.0, stall_speed_m_s=18.7,
                             roller_displacement_m=0.65)
        before = per_thread.cache_info()["builds"]
        assert engine_out(design).setting_for_required_speed is not None
        sensitivities(design)
        setting_chart(design, [55.0, 65.0, 75.0])
        return per_thread.cache_info()["builds"] - before

    assert after_the_warm_up(work) == 0, "a field tool's first read built a function the warm-up could have"
