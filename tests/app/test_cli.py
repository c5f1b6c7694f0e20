"""The ``catapult`` command line and ``python -m solver``: no server, the API's JSON, problems on stderr."""

from __future__ import annotations

import argparse
import copy
import csv
import json
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

from app import cli
from app.schemas.examples import DESIGN_EXAMPLE, SIMULATION_EXAMPLE

REQUIRED_SPEED_M_S = 1.15 * 18.7            # the paper's requirement: 15 % above the 18.7 m/s stall speed
# The paper's real-cord launch (4 cords, 330 N + 979.2 N per unit strain, 8 m, 0.175 rad): its published
# launch time and exit speed (Novaković & Medar 2013, the reproduced figures in docs/physics.md).
PAPER_LAUNCH_TIME_S, PAPER_EXIT_SPEED_M_S = 0.4116, 21.848


def write(folder: Path, name: str, document) -> Path:
    path = folder / name
    path.write_text(document if isinstance(document, str) else json.dumps(document))
    return path


def test_size_prints_the_design_and_writes_json_csv_svg_next_to_the_request(tmp_path, capsys, client):
    request = write(tmp_path, "paper.json", DESIGN_EXAMPLE)
    assert cli.main(["size", str(request)]) == 0
    printed = capsys.readouterr().out
    document = json.loads((tmp_path / "paper.design.json").read_text())
    assert document["status"] == "optimal" and printed.startswith("optimal: ")
    design, performance = document["design"], document["performance"]
    assert f"{design['count']} × {design['cord_id']}" in printed
    assert performance["exit_speed_m_s"] >= REQUIRED_SPEED_M_S * (1 - 1e-9)
    assert document["required_speed_m_s"] == pytest.approx(REQUIRED_SPEED_M_S, rel=1e-12)

    rows = list(csv.DictReader((tmp_path / "paper.trajectory.csv").open()))
    assert float(rows[-1]["travel_m"]) == pytest.approx(DESIGN_EXAMPLE["rail"]["stroke_m"], abs=1e-6)
    assert float(rows[-1]["speed_m_s"]) == pytest.approx(performance["exit_speed_m_s"], rel=1e-4)
    svg = ElementTree.parse(tmp_path / "paper.plot.svg").getroot()
    assert svg.tag.endswith("svg")

    # The same JSON through the API gives the same design.
    api = client.post("/api/v1/designs", json=DESIGN_EXAMPLE).json()
    assert api["design"] == design and api["request"] == document["request"]


def test_simulate_reproduces_the_paper_launch(tmp_path, capsys):
    request = write(tmp_path, "launch.json", SIMULATION_EXAMPLE)
    assert cli.main(["simulate", str(request), "--output-dir", str(tmp_path / "out")]) == 0
    document = json.loads((tmp_path / "out" / "launch.simulation.json").read_text())
    assert document["performance"]["launch_time_s"] == pytest.approx(PAPER_LAUNCH_TIME_S, abs=1e-4)
    assert document["performance"]["exit_speed_m_s"] == pytest.approx(PAPER_EXIT_SPEED_M_S, abs=1e-3)
    assert "exit speed 21.848 m/s" in capsys.readouterr().out
    assert (tmp_path / "out" / "launch.simulation.trajectory.csv").is_file()


def bad_design(**changes):
    body = copy.deepcopy(DESIGN_EXAMPLE)
    for path, value in changes.items():
        block, name = path.split("__")
        body[block][name] = value
    return body


@pytest.mark.parametrize(("command", "document", "expected"), [
    ("size", bad_design(uav__stall_speed_m_s=-1), ["uav.stall_speed_m_s", "greater than 0", "gt 0"]),
    ("size", bad_design(search__cord_ids=["no-such-cord"]), ["no-such-cord"]),
    ("size", bad_design(uav__wingspan_m=3), ["uav.wingspan_m", "Extra inputs are not permitted"]),
    ("size", '{"uav": {"mass_kg": NaN}}', ["NaN is not a finite number"]),
    ("size", "{not json", ["is not valid JSON"]),
    ("simulate", {**SIMULATION_EXAMPLE, "configuration": {**SIMULATION_EXAMPLE["configuration"], "cord": {
        "kind": "linear", "force_at_zero_n": 5, "force_per_unit_strain_n": 10}}, "uav": {"mass_kg": 65}},
     ["cannot start the cradle", "net_force_n = -"]),
])
def test_bad_input_exits_2_with_the_problem_on_stderr(tmp_path, capsys, command, document, expected):
    request = write(tmp_path, "bad.json", document)
    assert cli.main([command, str(request)]) == cli.EXIT_BAD_INPUT
    out, err = capsys.readouterr()
    for text in expected:
        assert text in err
    assert out == "" and list(tmp_path.iterdir()) == [request]          # nothing written


def test_a_missing_file_exits_2(tmp_path, capsys):
    assert cli.main(["size", str(tmp_path / "absent.json")]) == cli.EXIT_BAD_INPUT
    assert "cannot read" in capsys.readouterr().err


def test_a_subcommand_is_one_entry_of_the_registry():
    ran = []
    extra = cli.Command("echo", "say it", lambda p: p.add_argument("word"),
                        lambda args: ran.append(args.word) or 0)
    args = cli.parser((*cli.COMMANDS, extra)).parse_args(["echo", "hello"])
    assert args.run(args) == 0 and ran == ["hello"]
    assert {c.name for c in cli.COMMANDS} >= {"size", "simulate", "serve"}
    serve = cli.parser().parse_args(["serve", "--host", "0.0.0.0", "--port", "9001"])
    assert isinstance(serve, argparse.Namespace) and (serve.host, serve.port) == ("0.0.0.0", 9001)


def test_console_script_is_installed():
    catapult = Path(sys.executable).parent / "catapult"
    result = subprocess.run([str(catapult), "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "size" in result.stdout and "serve" in result.stdout


def test_python_m_solver_sizes_the_paper_rail_without_web_or_database_code():
    probe = ("import runpy, sys\n"
             "sys.argv = ['solver']\n"
             "try:\n    runpy.run_module('solver', run_name='__main__')\n"
             "except SystemExit as exc:\n    code = exc.code\n"
             "print('loaded', sorted({m.split('.')[0] for m in sys.modules} & {'fastapi', 'sqlalchemy', 'app'}))\n"
             "print('exit', code)\n")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("optimal - ")
    assert "loaded []" in result.stdout and "exit 0" in result.stdout
    refused = subprocess.run([sys.executable, "-m", "solver", "--cord", "nope"], capture_output=True, text=True,
                             timeout=600)
    assert refused.returncode != 0 and "unknown cord nope" in refused.stderr
