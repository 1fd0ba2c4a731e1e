"""Fuzz suite for the command line: generated malformed scenes must end in bounded time with the promised
behaviour — exit 2 with one line naming the key and nothing written; exit 1 with ``result.json`` carrying a
status; or exit 0 with a converged ``result.json``.  A Python traceback is a bug.

The scenes are mutations of small valid scenes (a 3-element cable, static, path and dynamic), drawn from a
seeded generator, so a failure is reproducible from its test id.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import random
import re
import signal
import tomllib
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
BASES = {"static": BASE_STATIC, "path": BASE_PATH, "dynamic": BASE_DYNAMIC}

# a right-angle frame of two members and a rigid joint, and an arc (curved reference in [beam])
BASE_FRAME = """
[[member]]
name = "column"
element = "cable"
length = 1.0
height = 0.01
width = 0.01
elements = 2
direction = [0.0, 1.0]

[[member]]
name = "beam"
length = 1.0
elements = 2
start = [0.0, 1.0]

[[joint]]
kind = "rigid"
a = "column"
b = "beam"

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3

[[constraint]]
kind = "clamp"
member = "column"
at = 0.0

[[load]]
kind = "force"
member = "beam"
at = 1.0
value = [0.0, -10.0]

[analysis]
kind = "static"
solver = "newton"
"""
BASE_ARC = BASE_STATIC.replace(
    "length = 1.0\n", "arc = { radius = 1.0, degrees = 60.0, normal = [0.0, 1.0] }\nstart = [0.0, 0.0]\n"
).replace("at = 1.0", "at = 1.0471975511965976")
GEOMETRY_BASES = {"frame": BASE_FRAME, "arc": BASE_ARC}

# values that are wrong for most keys, and values that are absurd for any size or number
BAD_VALUES = [
    "abc",
    "",
    -1,
    0,
    -1.0e300,
    1.0e300,
    1.0e-300,
    float("nan"),
    float("inf"),
    True,
    [],
    [1.0],
    [1.0, 2.0, 3.0, 4.0],
    {"a": 1},
    10**12,
    2.5,
    [[0.0, 1.0]],
]
UNKNOWN_KEYS = ["colour", "Elements", "valu", "kindd", "at_"]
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


def _tables(data: dict):
    """(path, table) of every table in a parsed scene (arrays of tables expanded)."""
    for key, value in data.items():
        if isinstance(value, dict):
            yield key, value
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, dict):
                    yield f"{key}[{i}]", item


def _mutate(data: dict, rng: random.Random) -> tuple[dict, str]:
    data = copy.deepcopy(data)
    tables = list(_tables(data))
    name, table = rng.choice(tables)
    op = rng.choice(["bad", "bad", "bad", "drop", "unknown"])
    key = rng.choice(sorted(table))
    if op == "drop":
        del table[key]
        return data, f"drop {name}.{key}"
    if op == "unknown":
        k = rng.choice(UNKNOWN_KEYS)
        table[k] = 1.0
        return data, f"unknown {name}.{k}"
    value = rng.choice(BAD_VALUES)
    table[key] = value
    return data, f"{name}.{key} = {value!r}"


def _dump(data: dict) -> str:
    """A minimal TOML writer for the scene subset (tables, arrays of tables, scalars, arrays)."""

    def scalar(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, float):
            if v != v:
                return "nan"
            if v in (float("inf"), float("-inf")):
                return "inf" if v > 0 else "-inf"
            return repr(v)
        if isinstance(v, int):
            return str(v)
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{json.dumps(k)} = {scalar(x)}" for k, x in v.items()) + "}"
        raise TypeError(v)

    lines: list[str] = []
    for key, value in data.items():
        items = value if isinstance(value, list) else [value]
        for item in items:
            lines.append(f"[[{key}]]" if isinstance(value, list) else f"[{key}]")
            for k, v in item.items():
                lines.append(f"{json.dumps(k)} = {scalar(v)}")
            lines.append("")
    return "\n".join(lines)


def _cases(n: int, seed: int = 20261214, bases: dict | None = None):
    bases = BASES if bases is None else bases
    rng = random.Random(seed)
    out = []
    for i in range(n):
        kind = rng.choice(sorted(bases))
        data, what = _mutate(tomllib.loads(bases[kind]), rng)
        out.append(pytest.param(kind, _dump(data), id=f"{i:02d}-{kind}-{what}"))
    return out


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


@pytest.mark.parametrize(("kind", "text"), _cases(60))
def test_fuzzed_scene_ends_with_a_promised_outcome(kind, text, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    check_outcome(code, stderr, out)


@pytest.mark.parametrize(("kind", "text"), _cases(40, seed=20261215, bases=GEOMETRY_BASES))
def test_fuzzed_geometry_scene_ends_with_a_promised_outcome(kind, text, tmp_path):
    """The same promise for members, joints and curved references."""
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    check_outcome(code, stderr, out)


@pytest.mark.parametrize("kind", sorted(BASES) + sorted(GEOMETRY_BASES))
def test_base_scenes_converge(kind, tmp_path):
    """The mutations start from valid scenes (otherwise the fuzz suite tests nothing but the first error)."""
    scene = tmp_path / "scene.toml"
    scene.write_text((BASES | GEOMETRY_BASES)[kind])
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    assert code == 0, stderr
    check_outcome(code, stderr, out)


ENCODINGS = [
    pytest.param(b"\x00\x01\x02\xff\xfe binary", id="binary"),
    pytest.param(BASE_STATIC.encode("utf-16"), id="utf-16"),
    pytest.param(BASE_STATIC.encode()[: len(BASE_STATIC) // 2], id="truncated"),
    pytest.param(b"", id="empty"),
    pytest.param(b"[beam\nelement = 1", id="invalid-toml"),
]


@pytest.mark.parametrize("raw", ENCODINGS)
def test_unreadable_scene_files_are_one_line_errors(raw, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_bytes(raw)
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    assert code == 2, stderr
    check_outcome(code, stderr, out)
