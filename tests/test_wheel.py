"""The wheel serves: built from the checkout, installed into a fresh venv, ``catapult serve`` from an empty folder.

``test_wheel_serves_from_an_empty_directory``: the wheel (``pip wheel --no-deps``) goes into a new venv
with ``--no-deps``; the third-party packages come from this interpreter's site-packages through a ``.pth``
line (not a site directory, so the checkout's editable install is not seen). The server then starts in an
empty directory, creates its SQLite database there, runs the migrations the wheel ships, and answers
/health, /docs and a design. ``test_wheel_installs_with_its_dependencies`` (slow) lets pip resolve every
dependency from PyPI (or its cache) instead.
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import httpx
import pytest

from app.schemas.examples import DESIGN_EXAMPLE
from tests.app.helpers import ROOT, free_port, stop_server, wait_healthy


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                             "-w", str(out), str(ROOT)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    (built,) = out.glob("bungee_catapult-*.whl")
    return built


def _fresh_venv(folder: Path) -> Path:
    venv.EnvBuilder(with_pip=False).create(folder)
    return folder / "bin" / "python"


def _pip(python: Path, *args: str) -> None:
    # this interpreter's pip installs into the other environment (--python)
    result = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", *args],
                            capture_output=True, text=True, timeout=1200)
    assert result.returncode == 0, result.stdout + result.stderr


def _serves(python: Path, folder: Path) -> None:
    """``catapult serve`` in the empty ``folder``: healthy, migrated, documented offline, and sizing."""
    catapult = python.parent / "catapult"
    assert catapult.exists()
    port = free_port()
    environment = {key: value for key, value in os.environ.items() if key not in ("DATABASE_URL", "PYTHONPATH")}
    environment.update(CATAPULT_WARM_UP_SOLVER="false")
    log = folder.parent / f"{folder.name}.log"
    with log.open("w") as output:
        process = subprocess.Popen([str(catapult), "serve", "--host", "127.0.0.1", "--port", str(port),
                                    "--workers", "1", "--log-level", "warning"], cwd=folder, env=environment,
                                   stdout=output, stderr=subprocess.STDOUT)
        base = f"http://127.0.0.1:{port}"
        try:
            health = wait_healthy(base, process, log)
            assert health["database"] == "ok"
            assert (folder / "var" / "catapult.sqlite3").is_file()
            docs = httpx.get(f"{base}/docs", timeout=30)
            assert docs.status_code == 200 and "/docs-assets/swagger-ui-bundle.js" in docs.text
            assert httpx.get(f"{base}/docs-assets/swagger-ui-bundle.js", timeout=30).status_code == 200
            answer = httpx.post(f"{base}/api/v1/designs", json=DESIGN_EXAMPLE, timeout=300)
            assert answer.status_code == 201, answer.text
            body = answer.json()
            # the paper's requirement, computed here: 15 % above the 18.7 m/s stall speed
            assert body["status"] == "optimal"
            assert body["performance"]["exit_speed_m_s"] >= 1.15 * 18.7 * (1 - 1e-9)
        finally:
            stop_server(process)


def test_wheel_ships_the_migrations_and_the_console_script(wheel):
    import zipfile

    names = set(zipfile.ZipFile(wheel).namelist())
    sources = {f"app/migrations/{p.relative_to(ROOT / 'migrations').as_posix()}"
               for p in (ROOT / "migrations").rglob("*") if p.is_file() and p.suffix in (".py", ".mako")}
    assert sources and sources <= names
    entry_points = next(n for n in names if n.endswith("entry_points.txt"))
    assert "catapult = app.cli:console" in zipfile.ZipFile(wheel).read(entry_points).decode()


def test_wheel_serves_from_an_empty_directory(wheel, tmp_path):
    python = _fresh_venv(tmp_path / "venv")
    site = Path(subprocess.check_output([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                        text=True).strip())
    (site / "dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n")
    _pip(python, "--no-deps", str(wheel))
    empty = tmp_path / "empty"
    empty.mkdir()
    _serves(python, empty)


@pytest.mark.slow
def test_wheel_installs_with_its_dependencies(wheel, tmp_path):
    python = _fresh_venv(tmp_path / "venv")
    _pip(python, str(wheel))
    empty = tmp_path / "empty"
    empty.mkdir()
    _serves(python, empty)
