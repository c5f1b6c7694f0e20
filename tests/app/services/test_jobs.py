"""The worker jobs: what a worker's warm-up leaves built for the requests that follow."""

from __future__ import annotations

import copy
import threading

from app.schemas.designs import DesignRequest
from app.schemas.examples import DESIGN_EXAMPLE
from app.services import designs, jobs
from app.services.cords import base_catalog
from solver import per_thread


def whole_catalogue_builds(stall_speeds_m_s: tuple[float, ...]) -> list[tuple[str, int]]:
    """In a thread of its own (an empty function cache, as a new worker has): the warm-up, then the OpenAPI
    example over the whole built-in catalogue at each stall speed; each design's status and how many functions
    its sizing built."""
    catalog, seen = base_catalog(None), []

    def worker() -> None:
        jobs.warm_up()
        for stall_speed_m_s in stall_speeds_m_s:
            body = copy.deepcopy(DESIGN_EXAMPLE)
            del body["search"]["cord_ids"]
            body["uav"]["stall_speed_m_s"] = stall_speed_m_s
            job, args = designs.job_for(designs.prepare(DesignRequest.model_validate(body), catalog, 30.0))
            before = per_thread.cache_info()["builds"]
            outcome = job(*args)["outcome"]
            seen.append((outcome["status"], per_thread.cache_info()["builds"] - before))

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    return seen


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

    built: list[int] = []

    def worker() -> None:
        jobs.warm_up()
        design = FieldDesign(jobs.paper_launch().vehicle, Rail(5.0, 0.175, 14.5, 1.0),
                             base_catalog(None).get("sandow-18"), count=5, cord_length_m=9.0, stall_speed_m_s=18.7,
                             roller_displacement_m=0.65)
        before = per_thread.cache_info()["builds"]
        assert engine_out(design).setting_for_required_speed is not None
        sensitivities(design)
        setting_chart(design, [55.0, 65.0, 75.0])
        built.append(per_thread.cache_info()["builds"] - before)

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    assert built == [0], "a field tool's first read built a function the warm-up could have"
