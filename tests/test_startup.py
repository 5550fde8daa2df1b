"""Start-up stays light: what each kind of ``robird`` process imports, checked in a fresh interpreter.

Never timed here (``benchmarks/bench_startup.py`` measures the seconds); a module that slips back into
an import path shows up in ``sys.modules``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "pandas", "scipy", "scipy.optimize", "scipy.integrate", "numba", "plotly", "viser", "distributed",
         "dashboard.app")


def _loaded_after(code: str) -> set[str]:
    """The HEAVY modules a fresh interpreter has imported after running ``code``."""
    probe = (f"import sys\n{code}\n"
             f"print('\\n' + __import__('json').dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def _cli(argv: list[str]) -> str:
    return ("from model.cli.main import main\n"
            "import contextlib, io\n"
            "buf = io.StringIO()\n"
            "try:\n"
            f"    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):\n"
            f"        main({argv!r})\n"
            "except SystemExit:\n"
            "    pass\n")


@pytest.mark.parametrize("argv", [["--help"], ["plan", "--speed", "x"], ["study", "reach", "--help"], ["study", "--help"],
                                  ["params", "--list"], ["fit", "--help"]])
def test_help_and_usage_errors_import_no_science_stack(argv):
    assert _loaded_after(_cli(argv)) == set()


def test_the_planner_loads_numba_on_its_first_solve_and_never_pandas():
    assert _loaded_after("import model.planning.planner") & {"numba", "pandas", "scipy", "plotly"} == set()
    after_plan = _loaded_after(_cli(["plan", "--pitches", "5", "--thrusts", "3", "--json"]))
    assert "numba" in after_plan and "numpy" in after_plan
    assert after_plan & {"pandas", "scipy.optimize", "scipy.integrate", "plotly", "viser", "distributed"} == set()


@pytest.mark.parametrize("argv", [["study", "reach", "--cells", "2", "2"], ["study", "surface"], ["study", "thrust"],
                                  ["study", "mission"]])
def test_studies_load_pandas_only_for_csv_and_plotly_only_for_html(argv):
    loaded = _loaded_after(_cli(argv + ["--pitches", "5", "--thrusts", "3", "--json"]))
    assert "numba" in loaded and loaded & {"pandas", "plotly", "distributed", "viser"} == set()
