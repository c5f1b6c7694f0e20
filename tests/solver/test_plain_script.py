"""The solver core runs from a plain script with no web or database code loaded."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = ("fastapi", "starlette", "uvicorn", "sqlalchemy", "alembic", "app")


def test_example_script_runs_without_web_or_database_imports():
    probe = (
        "import runpy, sys\n"
        f"runpy.run_path({str(ROOT / 'examples' / 'size_paper_rail.py')!r}, run_name='__main__')\n"
        f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {FORBIDDEN!r})\n"
        "print('FORBIDDEN:', bad)\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "FORBIDDEN: []" in done.stdout
    assert done.stdout.startswith("optimal")
    assert "infeasible" in done.stdout and "with a free length" in done.stdout
