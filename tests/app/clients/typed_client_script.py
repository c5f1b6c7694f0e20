"""A launcher engineer's script against the service, through the client openapi-python-client generates.

Run by tests/app/clients/test_generated_client.py (``python typed_client_script.py BASE_URL KEY`` with the
generated ``catapult_client`` on the path) and type-checked there with ``mypy --strict``: it must need no
casts or ``type: ignore``. Exits non-zero (an AssertionError) when an answer is not what it should be.
"""

from __future__ import annotations

import csv
import io
import sys
import time

import httpx

from catapult_client import AuthenticatedClient
from catapult_client.api.batches import create_batch, get_batch
from catapult_client.api.designs import create_design, get_design, get_plot, get_trajectory_csv
from catapult_client.api.simulations import create_simulation
from catapult_client.models import (BatchRequest, BatchResponse, Configuration, ConstantThrust, Cradle, DesignRequest,
                                    DesignResponse, DesignUav, LinearCord, ProblemDocument, RailGeometry, Search,
                                    SimulationRequest, Uav)
from catapult_client.types import Unset

STALL_SPEED_M_S = 18.7
REQUIRED_SPEED_M_S = 1.15 * STALL_SPEED_M_S        # the paper's requirement: 15 % above stall


def paper_case(stall_speed_m_s: float = STALL_SPEED_M_S) -> DesignRequest:
    """The paper's rail (65 kg UAV, 5 kg cradle, 250 N, μ 0.1, 5 m stroke at 15°, 14.5 m path), Ø18 cords."""
    return DesignRequest(
        name=f"paper rail, stall {stall_speed_m_s} m/s",
        uav=DesignUav(mass_kg=65, stall_speed_m_s=stall_speed_m_s,
                      thrust=ConstantThrust(kind="constant", thrust_n=250)),
        cradle=Cradle(mass_kg=5, friction_coefficient=0.1),
        rail=RailGeometry(stroke_m=5, elevation_deg=15, cord_path_length_m=14.5, roller_travel_m=1.0),
        search=Search(cord_ids=["sandow-18"], alternatives=1))


def designed(answer: DesignResponse | ProblemDocument | None) -> DesignResponse:
    assert isinstance(answer, DesignResponse), answer
    return answer


def main(base_url: str, key: str) -> None:
    client = AuthenticatedClient(base_url=base_url, token=key, timeout=httpx.Timeout(120.0),
                                 raise_on_unexpected_status=True)

    # The paper's case: a design that meets every requirement.
    case = designed(create_design.sync(client=client, body=paper_case()))
    assert case.status == "optimal" and case.success, case.message
    assert case.design is not None and case.performance is not None
    assert abs(case.required_speed_m_s - REQUIRED_SPEED_M_S) < 1e-9
    assert case.performance.exit_speed_m_s >= REQUIRED_SPEED_M_S * (1 - 1e-9)
    assert case.performance.peak_acceleration_g <= 10.0
    assert case.design.cord_id == "sandow-18"

    # The stored request is a typed request: posted again, it gives the same design.
    again = designed(create_design.sync(client=client, body=case.request))
    assert again.design is not None and again.id != case.id
    assert (again.design.count, again.design.cord_length_m) == (case.design.count, case.design.cord_length_m)
    stored = designed(get_design.sync(case.id, client=client))
    assert stored.request.to_dict() == case.request.to_dict()

    # CSV: one row per time step; it starts at rest and ends at the rail end with the reported exit speed.
    text = get_trajectory_csv.sync(case.id, client=client)
    assert isinstance(text, str), text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert float(rows[0]["speed_m_s"]) == 0.0 and abs(float(rows[0]["travel_m"])) < 1e-12
    assert abs(float(rows[-1]["travel_m"]) - 5.0) < 1e-6
    assert abs(float(rows[-1]["speed_m_s"]) - case.performance.exit_speed_m_s) < 1e-3

    # SVG: the speed and acceleration plot.
    svg = get_plot.sync(case.id, client=client)
    assert isinstance(svg, str) and "<svg" in svg and svg.rstrip().endswith("</svg>"), svg

    # A batch: three stall speeds; the slowest-stalling UAV needs the gentlest launch.
    speeds = (16.0, 18.7, 21.0)
    queued = create_batch.sync(client=client, body=BatchRequest(name="stall sweep",
                                                                cases=[paper_case(v) for v in speeds]))
    assert isinstance(queued, BatchResponse), queued
    batch = queued
    deadline = time.monotonic() + 300
    while batch.done < batch.total and time.monotonic() < deadline:
        time.sleep(0.2)
        polled = get_batch.sync(queued.id, client=client)
        assert isinstance(polled, BatchResponse), polled
        batch = polled
    assert batch.status == "succeeded", [item.error for item in batch.items]
    peaks = []
    for item in sorted(batch.items, key=lambda i: i.position):
        assert item.error is None and item.design_id is not None
        member = designed(get_design.sync(item.design_id, client=client))
        assert member.performance is not None
        assert member.performance.exit_speed_m_s >= 1.15 * speeds[item.position] * (1 - 1e-9)
        peaks.append(member.performance.peak_acceleration_g)
    assert peaks == sorted(peaks), peaks

    # Errors: a bad field names itself and its limit; a configuration that cannot launch says by how much.
    bad = paper_case(-1.0)
    refused = create_design.sync(client=client, body=bad)
    assert isinstance(refused, ProblemDocument) and refused.status == 422, refused
    assert not isinstance(refused.errors, Unset)
    error = next(e for e in refused.errors if e.field == "uav.stall_speed_m_s")
    assert not isinstance(error.limit, Unset) and error.limit.gt == 0
    # 3 t on a 45° rail against one cord: m·g·sin α ≈ 21 kN, far beyond the cord's 1.1 kN pull at release.
    heavy = SimulationRequest(
        uav=Uav(mass_kg=3000), cradle=Cradle(mass_kg=5, friction_coefficient=0.1),
        rail=RailGeometry(stroke_m=5, elevation_deg=45, cord_path_length_m=14.5),
        configuration=Configuration(cord=LinearCord(kind="linear", force_at_zero_n=330, force_per_unit_strain_n=979.2),
                                    count=1, cord_length_m=8))
    stuck = create_simulation.sync(client=client, body=heavy)
    assert isinstance(stuck, ProblemDocument) and stuck.reason == "cannot_start", stuck
    assert not isinstance(stuck.details, Unset)
    net_force_n = stuck.details.net_force_n              # a number, or "inf"/"-inf"/"nan" when not finite
    assert isinstance(net_force_n, float) and net_force_n < 0, net_force_n
    missing = get_design.sync("no-such-case", client=client)
    assert isinstance(missing, ProblemDocument) and missing.status == 404, missing
    print("typed client: paper case, re-post, CSV, SVG, batch of", len(speeds), "and errors: ok")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
