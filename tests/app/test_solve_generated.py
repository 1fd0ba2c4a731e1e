"""Generated bad input for ``ancf-casadi solve``: the ``[model]`` table, the ``--tol``/``--rtol`` flags and
the ``[analysis]`` table.  Every case, run in this process, ends as a refusal naming the key or flag (exit
2), a failure with its status (exit 1), or a result (exit 0, or 3 with warnings that say what is doubtful);
:func:`test_fuzz.check_outcome` states the promise, strict JSON included."""

from __future__ import annotations

import json
import math
import shutil
import tempfile
import tomllib
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from scenes import check_outcome, run_in_process

# a small planar cantilever (NE, 4 elements, 10 N at the tip); its model selection takes about a second
SCENE = """
[beam]
element = "ne"
length = 1.0
height = 0.01
width = 0.01
elements = 4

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
"""
ANALYSES = {
    "static": {"kind": "static"},
    "path": {"kind": "path", "steps": 5},
    "dynamic": {"kind": "dynamic", "t_end": 0.005, "dt": 0.001},
}
ANALYSIS_KEYS = {
    "static": ["steps", "lambda_end", "solver", "tol", "max_iter", "max_time", "method", "monitor"],
    "path": ["steps", "lambda_end", "solver", "tol", "max_iter", "method", "monitor", "max_time"],
    "dynamic": ["t_end", "dt", "integrator", "adaptive_tol", "rayleigh_mass", "halvings", "rho_inf", "steps"],
}
# wrong types, signs, non-finite and absurd sizes, and a few values that are legal somewhere
VALUES = st.sampled_from(
    [-1, 0, 1, 3, -1.0e-3, 0.0, 1.0e-30, 1.0e-3, 0.5, 2.0, 1.0e300, "abc", "", "load", "newton", "rk4", True, [], [1.0]]
)
# the same for a dynamic run, without the moderate positive values that would make it seconds long
DYNAMIC_VALUES = st.sampled_from(
    [-1, 0, -1.0e-3, 0.0, 1.0e-30, 1.0e-3, 0.002, 1.0e300, "abc", "", "rk4", "hht", True, [], [1.0]]
)
# a value of a [model] key: valid tolerances are rare, since each one runs a model selection
MODEL_VALUES = st.sampled_from([-1.0, 0, 1.0e300, "tip", "history", "x", True, False, [], 1.0e-30, 1.0e-1])
FLAG_VALUES = st.sampled_from(["-1", "0", "-0.0", "nan", "inf", "-inf", "1e400", "1e300", "abc", "", "1e-40"])
COMMON = {"max_examples": 25, "deadline": None, "derandomize": True, "database": None}
COMMON_HC = [HealthCheck.function_scoped_fixture, HealthCheck.too_slow]


def _toml(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return json.dumps(value)  # numbers, strings and arrays are written the same way in TOML


def _scene(analysis: dict, model: dict | None = None) -> str:
    text = SCENE + "\n[analysis]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in analysis.items())
    if model is not None:
        text += "\n[model]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in model.items())
    tomllib.loads(text)  # the generator writes valid TOML: what is tested is the scene's reading
    return text


def _run(text: str, *flags: str) -> tuple[int, str, dict | None]:
    """Solve a scene in a fresh folder: (exit code, stderr, result.json or None)."""
    tmp = Path(tempfile.mkdtemp())
    try:
        (tmp / "scene.toml").write_text(text)
        out = tmp / "out"
        code, _, stderr = run_in_process(["solve", str(tmp / "scene.toml"), "--out", str(out), "--no-png", *flags])
        check_outcome(code, stderr, out)
        event(f"exit {int(code)}")  # the mix of outcomes, in --hypothesis-show-statistics
        result = json.loads((out / "result.json").read_text()) if code != 2 else None
        return code, stderr, result
    finally:
        shutil.rmtree(tmp)


@settings(**COMMON, suppress_health_check=COMMON_HC)
@given(model=st.dictionaries(st.sampled_from(["auto", "tol", "rtol", "quantity", "colour"]), MODEL_VALUES))
def test_generated_model_tables(model):
    code, stderr, result = _run(
        _scene(ANALYSES["static"], model),
    )
    if code == 2:
        assert stderr.startswith("ancf-casadi: error: model"), stderr
    elif model.get("auto") is True:
        assert result is not None and ("model" in result or code == 1)
        if code == 0:
            assert result["model"]["met"], "a missed tolerance is exit 3, with its warning"
    else:
        assert set(model) <= {"auto"}, f"a [model] without auto = true and with keys {sorted(model)} was accepted"


@settings(**COMMON, suppress_health_check=COMMON_HC)
@given(tol=st.none() | FLAG_VALUES, rtol=st.none() | FLAG_VALUES)
def test_generated_tolerance_flags(tol, rtol):
    # --tol=VALUE: argparse reads "--tol -inf" as two flags
    flags = [*([f"--tol={tol}"] if tol is not None else []), *([f"--rtol={rtol}"] if rtol is not None else [])]
    code, stderr, result = _run(_scene(ANALYSES["static"]), *flags)
    given_flags = [f for f, v in (("--tol", tol), ("--rtol", rtol)) if v is not None]
    if code == 2:
        assert any(f in stderr for f in given_flags), stderr  # the flag, by its name
    elif given_flags:
        assert len(given_flags) == 1, "--tol with --rtol must be refused"
        assert result is not None and "model" in result
        assert code != 0 or result["model"]["met"], "a missed tolerance is exit 3, with its warning"
    else:
        assert code == 0, stderr


@settings(**(COMMON | {"max_examples": 35}), suppress_health_check=COMMON_HC)
@given(
    kind=st.sampled_from(sorted(ANALYSES)),
    changes=st.lists(st.tuples(st.integers(0, 7), VALUES, DYNAMIC_VALUES), min_size=1, max_size=2),
)
def test_generated_analysis_tables(kind, changes):
    analysis = dict(ANALYSES[kind])
    for index, any_value, dynamic_value in changes:
        value = dynamic_value if kind == "dynamic" else any_value
        analysis[ANALYSIS_KEYS[kind][index]] = value
    code, stderr, result = _run(_scene(analysis))
    if code == 2:
        assert stderr.startswith("ancf-casadi: error: analysis"), stderr
    elif code == 3:
        assert result is not None and result["warnings"]
