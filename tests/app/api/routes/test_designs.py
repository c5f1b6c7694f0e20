"""POST/GET/DELETE /api/v1/designs, the trajectory (JSON, CSV) and the plot."""

from __future__ import annotations

import csv
import io
import xml.etree.ElementTree as ET

import pytest

from tests.app.helpers import assert_problem, error_fields, loop_reader_turns

URL = "/api/v1/designs"


@pytest.fixture(scope="module")
def paper_design(client):
    """The paper's rail sized with sandow-18 (the default requirements: 15 % margin, 10 g)."""
    from app.schemas.examples import DESIGN_EXAMPLE

    response = client.post(URL, json=DESIGN_EXAMPLE)
    assert response.status_code == 201, response.text
    return response


def test_paper_rail_is_sized_with_sandow_18(paper_design):
    body = paper_design.json()
    assert body["status"] == "optimal" and body["success"] is True
    assert body["design"]["cord_id"] == "sandow-18"
    performance = body["performance"]
    assert performance["exit_speed_m_s"] >= 1.15 * 18.7 * (1 - 1e-9)
    assert performance["peak_acceleration_g"] <= 10.0
    assert performance["required_speed_m_s"] == pytest.approx(1.15 * 18.7)
    assert 0.2 - 1e-6 <= performance["end_elongation"] and performance["start_elongation"] <= 0.8 + 1e-6
    assert {m["name"] for m in body["margins"]} >= {"exit_speed", "peak_acceleration"}
    assert body["solver"]["nlp_solves"] + body["solver"]["nlp_certified"] >= 1
    assert body["request"]["search"]["cord_ids"] == ["sandow-18"]
    assert body["request"]["requirements"] == {"speed_margin": 0.15, "max_acceleration_g": 10.0,
                                               "min_elongation": 0.2, "max_elongation": 0.8}


def test_location_names_the_stored_case(client, paper_design):
    location = paper_design.headers["location"]
    assert location == f"{URL}/{paper_design.json()['id']}"
    assert client.get(location).json() == paper_design.json()


def test_impossible_requirement_is_an_answer_not_an_error(client, design_body):
    design_body["uav"]["stall_speed_m_s"] = 60
    response = client.post(URL, json=design_body)
    assert response.status_code == 201, response.text
    body = response.json()
    assert body["status"] == "infeasible" and body["success"] is False
    assert body["design"] is None and body["performance"] is None
    diagnosis = body["diagnosis"]
    assert diagnosis["binding"] and diagnosis["message"] and diagnosis["suggestions"]
    assert client.get(response.headers["location"]).json()["status"] == "infeasible"
    # No design, so no trajectory and no plot: 404 problems that say why.
    assert "infeasible" in assert_problem(client.get(f"{response.headers['location']}/trajectory"), 404)["detail"]
    assert_problem(client.get(f"{response.headers['location']}/plot.svg"), 404)


def test_whole_catalogue_when_no_cords_are_named(client, design_body):
    del design_body["search"]["cord_ids"]
    body = client.post(URL, json=design_body).json()
    assert body["status"] == "optimal"
    assert "sandow-18" in body["request"]["search"]["cord_ids"]        # the default, filled in


def test_trajectory_json_and_csv(client, paper_design):
    location = paper_design.headers["location"]
    trajectory = client.get(f"{location}/trajectory").json()
    n = len(trajectory["time_s"])
    assert n > 10 and all(len(trajectory[k]) == n for k in ("speed_m_s", "acceleration_g", "strain"))
    assert trajectory["speed_m_s"][-1] == pytest.approx(paper_design.json()["performance"]["exit_speed_m_s"])
    assert trajectory["max_acceleration_g"] == 10.0

    response = client.get(f"{location}/trajectory", params={"format": "csv"})
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(response.text)))
    assert rows[0][:4] == ["time_s", "travel_m", "speed_m_s", "acceleration_g"]
    assert len(rows) == n + 1
    assert float(rows[-1][2]) == pytest.approx(trajectory["speed_m_s"][-1])

    assert error_fields(assert_problem(client.get(f"{location}/trajectory", params={"format": "xls"}), 422)) \
        == {"format"}


def test_plot_is_an_svg_with_labelled_axes(client, paper_design):
    response = client.get(f"{paper_design.headers['location']}/plot.svg")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("image/svg+xml")
    ET.fromstring(response.content)                                  # well-formed XML
    text = response.text
    for label in ("time [s]", "speed [m/s]", "required speed", "acceleration limit"):
        assert label in text


def test_the_plot_is_drawn_in_a_worker_once_and_read_back_stored(client, design_body):
    """The first read draws the plot in the solver pool (not in a thread of the route's) and stores it with the
    case; later reads answer the stored plot; deleting the case deletes it."""
    import threading

    from sqlalchemy import func, select

    from app.models import FieldResult
    from app.services import exports

    design_body["name"] = "plot stored"
    location = client.post(URL, json=design_body).headers["location"]
    case_id = location.rsplit("/", 1)[1]
    drawn_here = []
    original = exports.trajectory_svg

    def watched(*args, **kwargs):
        drawn_here.append(threading.current_thread().name)
        return original(*args, **kwargs)

    def stored_plots() -> int:
        with client.app.state.sessions() as session, session.begin():
            return session.scalar(select(func.count()).select_from(FieldResult).where(
                FieldResult.design_id == case_id, FieldResult.kind == "plot_svg"))

    exports.trajectory_svg = watched
    try:
        first = client.get(f"{location}/plot.svg")
        assert first.status_code == 200 and stored_plots() == 1
        again = client.get(f"{location}/plot.svg")
    finally:
        exports.trajectory_svg = original
    assert again.content == first.content and "plot stored" in again.text
    # Once, by the pool (this app's pool runs its worker as a thread: the server's run processes).
    assert len(drawn_here) == 1 and drawn_here[0].startswith("solver")
    assert client.delete(location).status_code == 204
    assert stored_plots() == 0
    assert_problem(client.get(f"{location}/plot.svg"), 404)


def test_listing_is_newest_first_and_paginated(client, design_body):
    ids = []
    for margin in (0.10, 0.12, 0.14):
        design_body["requirements"]["speed_margin"] = margin
        ids.append(client.post(URL, json=design_body).json()["id"])
    page = client.get(URL, params={"limit": 2, "offset": 0}).json()
    assert [item["id"] for item in page["items"]] == ids[::-1][:2]
    assert page["total"] >= 3 and page["next"] == f"{URL}?limit=2&offset=2"
    second = client.get(page["next"]).json()
    assert second["items"][0]["id"] == ids[0]
    assert_problem(client.get(URL, params={"limit": 0}), 422)
    assert_problem(client.get(URL, params={"limit": 10_000}), 422)


def test_a_stored_answer_is_sent_as_stored_and_one_stored_earlier_goes_through_the_model(client, settings,
                                                                                          design_body):
    """A case's answer is stored in its served form and read back as stored; a case stored before that form was
    kept (or under an earlier model) is served by the model, with what that version lacked filled in."""
    from sqlalchemy import update

    from app.core.db import create_db_engine
    from app.models import DesignCase
    from app.services.designs import SERVED_FORM

    design_body["name"] = "served as stored"
    posted = client.post(URL, json=design_body)
    case_id = posted.json()["id"]
    assert client.get(f"{URL}/{case_id}").json() == posted.json()
    # An answer of an earlier version: members added since are missing from it.
    earlier = {key: value for key, value in posted.json().items()
               if key not in ("engine_out", "sensitivities", "compliance", "pareto_front")}
    engine = create_db_engine(settings.database_url)
    try:
        for form in (SERVED_FORM, "an earlier model", None):
            with engine.begin() as connection:
                connection.execute(update(DesignCase).where(DesignCase.id == case_id)
                                   .values(response=earlier, served_form=form))
            hooks = client.event_hooks
            if form == SERVED_FORM:        # a stamp that lies, so that the hook checking served answers objects
                client.event_hooks = {"response": []}
            try:
                served = client.get(f"{URL}/{case_id}").json()
                listed = next(item for item in client.get(URL, params={"limit": 100}).json()["items"]
                              if item["id"] == case_id)
            finally:
                client.event_hooks = hooks
            if form == SERVED_FORM:                        # taken at its word: sent as stored
                assert served == listed == earlier
            else:
                assert served == listed == {**earlier, "engine_out": None, "sensitivities": None,
                                            "compliance": None, "pareto_front": None}
    finally:
        engine.dispose()
    assert client.delete(f"{URL}/{case_id}").status_code == 204     # out of the other tests' listings


def test_a_case_is_read_on_the_event_loop_and_from_a_thread_when_the_loop_cannot_read_it(client, paper_design):
    """GET of one case reads it with the database's loop reader (an SQLite file); a read that reader cannot make now
    (None: the file busy) goes through a session in a thread, with the same answer."""
    location = paper_design.headers["location"]
    if client.app.state.loop_reader is None:
        pytest.skip("no loop reader: the database is not an SQLite file")
    asked = []
    with loop_reader_turns(client.app) as turns:
        for stand_in in turns:
            assert client.get(location).json() == paper_design.json()
            assert_problem(client.get(f"{URL}/no-such-case"), 404)
            asked += stand_in.asked
    case_id = paper_design.json()["id"]
    assert asked == [(case_id,), ("no-such-case",)] * 2


def test_a_cases_trajectory_and_plots_read_on_the_event_loop_and_from_a_thread_alike(client, paper_design):
    """The trajectory (JSON and CSV), the stored plot and the cord curve read the case with the loop reader; one
    that cannot read now (None) sends them through a session in a thread, with the same answers. A case not there
    is a 404 both ways."""
    if client.app.state.loop_reader is None:
        pytest.skip("no loop reader: the database is not an SQLite file")
    links = paper_design.json()["links"]
    paths = [links["trajectory"], f"{links['trajectory']}?format=csv", f"{links['trajectory']}.csv", links["plot"],
             links["cord"]]
    first = {path: client.get(path).content for path in paths}
    asked = set()
    with loop_reader_turns(client.app) as turns:
        for stand_in in turns:
            for path, content in first.items():
                again = client.get(path)
                assert again.status_code == 200 and again.content == content
            for tail in ("trajectory", "trajectory.csv", "plot.svg", "cord.svg"):
                assert_problem(client.get(f"{URL}/no-such-case/{tail}"), 404)
            asked |= {parameters[0] for parameters in stand_in.asked if parameters}   # the cords' read takes none
    assert asked == {paper_design.json()["id"], "no-such-case"}


def test_delete(client, design_body):
    location = client.post(URL, json=design_body).headers["location"]
    assert client.delete(location).status_code == 204
    assert_problem(client.get(location), 404)
    assert_problem(client.delete(location), 404)


def test_validation_of_design_requests(client, design_body):
    design_body["requirements"].update(min_elongation=0.7, max_elongation=0.5)
    design_body["search"].update(max_cords=0, objective="fastest")
    del design_body["uav"]["stall_speed_m_s"]
    document = assert_problem(client.post(URL, json=design_body), 422)
    assert error_fields(document) == {"requirements.max_elongation", "search.max_cords", "search.objective",
                                      "uav.stall_speed_m_s"}


def test_a_cord_named_twice_is_refused(client, design_body):
    design_body["search"]["cord_ids"] = ["sandow-18", "sandow-18"]
    assert error_fields(assert_problem(client.post(URL, json=design_body), 422)) == {"search.cord_ids"}


def test_unknown_cord_id_names_its_position(client, design_body):
    design_body["search"]["cord_ids"] = ["sandow-18", "unobtainium-99"]
    document = assert_problem(client.post(URL, json=design_body), 422)
    assert error_fields(document) == {"search.cord_ids.1"}


def test_unknown_design_is_404(client):
    for suffix in ("", "/trajectory", "/plot.svg"):
        assert_problem(client.get(f"{URL}/nope{suffix}"), 404)


def test_an_offset_beyond_sql_integers_is_a_422_naming_it(client):
    # Found by schemathesis: SQLite cannot bind an offset past 64 bits (a 500 before).
    answer = client.get(URL, params={"limit": 5, "offset": 2**70})
    assert answer.status_code == 422
    assert answer.headers["content-type"].startswith("application/problem+json")
    assert [e["field"] for e in answer.json()["errors"]] == ["offset"]
    assert client.get(URL, params={"limit": 5, "offset": 2**62}).status_code == 200
