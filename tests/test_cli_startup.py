"""CLI start-up: what each quick command imports (issue 16's start-up targets, never timed here).

Start-up time is measured in bench/bench_model.py. What a test can hold without timing is the
import set: ``--help`` needs no numerical library, ``inspect`` needs numpy alone (it reads an
.npz), and ``build-model`` adds only the config's parser (pydantic, yaml). A heavy import slipping
into one of these paths (scipy, control, cvxpy, matplotlib, pint, sympy, dask) costs 0.05-0.3 s
per call; typer 0.29 routes every parameter through pydantic and costs ~0.15 s on ``inspect``,
which is why pyproject.toml keeps typer below 0.29.
"""

from __future__ import annotations

import inspect
import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app

from .conftest import ROOT

ARIS = str(ROOT / "configs" / "aris.yaml")
HEAVY = ("numpy", "scipy", "control", "slycot", "cvxpy", "clarabel", "matplotlib", "pint",
         "sympy", "pydantic", "yaml", "dask", "distributed", "pyarrow")

# Runs the console entry in a fresh interpreter and prints which heavy packages it loaded.
_PROBE = ("import sys, io, json, contextlib\n"
          "heavy = json.loads(sys.argv[1]); sys.argv = ['aris-ctl'] + sys.argv[2:]\n"
          "from aris_ctl.app.cli import app\n"
          "try:\n"
          "    with contextlib.redirect_stdout(io.StringIO()):\n"
          "        app()\n"
          "except SystemExit as e:\n"
          "    code = e.code\n"
          "print(json.dumps([code, sorted(m for m in heavy if m in sys.modules)]))\n")


def _imports(*args: str) -> list[str]:
    r = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(HEAVY), *args],
                       capture_output=True, text=True, cwd=ROOT, check=True)
    code, loaded = json.loads(r.stdout.strip().splitlines()[-1])
    assert code in (0, None), r.stderr
    return loaded


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("startup") / "m.npz"
    r = CliRunner().invoke(app, ["build-model", ARIS, "-o", str(path)])
    assert r.exit_code == 0, r.output
    return str(path)


def test_help_imports_no_numerical_library():
    assert _imports("--help") == []
    assert _imports("synthesize", "--help") == []


def test_inspect_imports_numpy_alone(model_file):
    assert _imports("inspect", model_file) == ["numpy"]


def test_build_model_imports_only_numpy_and_the_config_parser(tmp_path):
    # Also the probe's own check: it reports the imports a command does make.
    assert _imports("build-model", ARIS, "-o", str(tmp_path / "m.npz")) == [
        "numpy", "pydantic", "yaml"]


def test_command_annotations_are_objects_not_strings():
    # typer evaluates string annotations (PEP 563) on every call: ~17 ms of eval, a 3x
    # slower command tree. The CLI modules do without `from __future__ import annotations`.
    callbacks = [info.callback for info in app.registered_commands]
    assert len(callbacks) >= 12
    for callback in callbacks:
        hints = inspect.unwrap(callback).__annotations__
        strings = [name for name, hint in hints.items() if isinstance(hint, str)]
        assert not strings, (callback.__name__, strings)
