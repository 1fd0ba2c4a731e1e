"""The command line's small valid scenes (a 3-element clamped cable: static, path and dynamic) and how the
tests run it: in this process within a time limit (:func:`run_in_process`), its outcome checked against what
it promises for any scene (:func:`check_outcome`)."""

from __future__ import annotations

import contextlib
import io
import json
import re
import signal
from pathlib import Path

import pytest

from ancf_casadi.app.cli import main

BASE_STATIC = """
[beam]
element = "cable"
length = 1.0
height = 0.01
width = 0.01
elements = 3

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3
density = 7800.0

[[constraint]]
kind = "clamp"
at = 0.0

[[load]]
kind = "force"
at = 1.0
value = [0.0, -10.0]

[analysis]
kind = "static"
"""

BASE_PATH = BASE_STATIC.replace('kind = "static"', 'kind = "path"\nsteps = 4\nlambda_end = 1.0')
BASE_DYNAMIC = BASE_STATIC.replace('kind = "static"', 'kind = "dynamic"\nt_end = 0.004\ndt = 1.0e-3')

TIME_LIMIT_S = 30  # per case; the bound is 60 s


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def run_in_process(argv: list[str]) -> tuple[int, str, str]:
    """Run the CLI in this process: (exit code, stdout, stderr).  An escaping exception fails the test with
    its traceback (that is what a user would see); a run past the time limit fails too."""
    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(TIME_LIMIT_S)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse
                code = exc.code if isinstance(exc.code, int) else 2
    except _Timeout:
        pytest.fail(f"ancf-casadi {' '.join(argv)} did not end within {TIME_LIMIT_S} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    return code, out.getvalue(), err.getvalue()


ERROR_LINE = re.compile(
    r"^ancf-casadi: error: (scene|beam|member|joint|material|constraint|load|preload|analysis|model|out|tol|rtol"
    r"|--tol|--rtol)\S*: \S"
)


def check_outcome(code: int, stderr: str, out: Path) -> None:
    """The promised behaviour for any scene."""
    assert code in (0, 1, 2, 3), (code, stderr)
    assert "Traceback" not in stderr, stderr
    if code == 2:
        lines = stderr.strip().splitlines()
        assert len(lines) == 1, stderr
        assert ERROR_LINE.match(lines[0]), lines[0]
        assert not out.exists() or not any(out.iterdir()), "exit 2 must write nothing"
        return
    result = json.loads((out / "result.json").read_text())
    assert result["status"] in (
        "converged",
        "max_iterations",
        "diverged",
        "step_too_small",
        "solver_error",
        "newton_failed",
        "time_limit",
        "step_limit",
    )
    assert (result["status"] == "converged") == (code in (0, 3)), (code, result["status"])
    assert (code == 3) <= bool(result["warnings"]), "exit 3 says why, in result.json's warnings"
    json.loads((out / "result.json").read_text(), parse_constant=_refuse_constant)  # strict JSON


def _refuse_constant(name: str):
    raise ValueError(f"result.json holds {name}, which strict JSON parsers reject")
