"""A client generated from the live OpenAPI document works the first time, and type-checks.

``python -m app`` on a free port, with an engineer's key made first (the session's ``keyed_server``); openapi-python-client
generates ``catapult_client`` from its ``/openapi.json`` (with docs/openapi-python-client.yaml); ``typed_client_script.py`` then runs the
paper case, a re-post of its stored request, a CSV and an SVG download, a batch and two error cases
through it against the server, and ``mypy --strict`` checks the script with the generated package.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from tests.app.helpers import ROOT

HERE = Path(__file__).resolve().parent
SCRIPT = HERE / "typed_client_script.py"
CONFIG = ROOT / "docs" / "openapi-python-client.yaml"
BIN = Path(sys.executable).parent


def _tool(name: str) -> str:
    path = BIN / name
    if not path.exists():
        if os.environ.get("CI"):
            pytest.fail(f"{name} is missing: pip install -e '.[dev]'")
        pytest.skip(f"{name} is missing: pip install -e '.[dev]'")
    return str(path)


@pytest.fixture(scope="module")
def generated(tmp_path_factory, keyed_server):
    generator, _ = _tool("openapi-python-client"), _tool("mypy")
    folder = tmp_path_factory.mktemp("client")
    # A server with keys, as a shared one runs: the generated client authenticates with an engineer's key.
    base_url, key = keyed_server.base_url, keyed_server.keys["engineer"]
    document = folder / "openapi.json"
    document.write_bytes(httpx.get(f"{base_url}/openapi.json", timeout=30).content)
    package = folder / "gen" / "catapult_client"
    result = subprocess.run([generator, "generate", "--path", str(document), "--config", str(CONFIG),
                             "--meta", "none", "--output-path", str(package)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return base_url, key, package.parent


def test_generated_client_has_named_operations_and_text_bodies(generated):
    _, _, root = generated
    api = root / "catapult_client" / "api"
    operations = {path.stem for path in api.glob("*/*.py") if path.stem != "__init__"}
    assert {"create_design", "get_design", "get_trajectory", "get_trajectory_csv", "get_plot", "create_batch",
            "get_batch", "create_simulation", "get_setting_chart_svg"} <= operations
    assert not [name for name in operations if "api_v1" in name]
    plot = (api / "designs" / "get_plot.py").read_text()
    assert "response.text" in plot                                      # the SVG comes back as a str
    assert "response.text" in (api / "designs" / "get_trajectory_csv.py").read_text()


def test_typed_script_runs_against_the_server(generated):
    base_url, key, root = generated
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), str(ROOT)])}
    result = subprocess.run([sys.executable, str(SCRIPT), base_url, key], capture_output=True, text=True,
                            env=environment, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "ok" in result.stdout


def test_typed_script_type_checks_strictly(generated, tmp_path):
    _, _, root = generated
    shutil.copy(SCRIPT, tmp_path / SCRIPT.name)
    environment = {**os.environ, "MYPYPATH": str(root)}
    result = subprocess.run([_tool("mypy"), "--strict", "--no-incremental", "--cache-dir", str(tmp_path / "cache"),
                             str(tmp_path / SCRIPT.name)], capture_output=True, text=True, env=environment,
                            cwd=tmp_path, timeout=600)
    assert result.returncode == 0 and "Success: no issues found" in result.stdout, result.stdout + result.stderr
