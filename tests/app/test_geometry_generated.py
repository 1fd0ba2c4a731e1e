"""Generated bad input for the geometry tables (``[beam]``, ``[[member]]``, ``[[joint]]``, ``arc``, ``curve``)
and load histories (``history = [[t, value], ...]``): a valid scene with one key mutated — a value of the
wrong type, range or shape, a key left out, an unknown key — must build or raise a :class:`SceneError` whose
message starts with the mutated key's path (or, for a key others refer to, with the referring key's table).
No other exception, and no solve: every case ends in milliseconds.

Drawn by ``hypothesis`` with a fixed seed (``derandomize``), so a failure is reproducible from its output.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
import warnings

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fuzz import (
    BAD_VALUES,
    BASE_ARC,
    BASE_DYNAMIC,
    BASE_FRAME,
    BASE_STATIC,
    UNKNOWN_KEYS,
    check_outcome,
    dump_scene,
    run_in_process,
)

from ancf_casadi.app.scene import SceneError, scene_from_dict

CURVE = "curve = { points = [[0.0, 0.0], [0.5, 0.05], [1.0, 0.0]], tangents = [[1.0, 0.1], [1.0, 0.0], [1.0, -0.1]] }"
BASE_CURVE = (
    BASE_STATIC.replace("length = 1.0\n", CURVE + "\n")
    .replace("elements = 3", "elements = 2")
    .replace("at = 1.0", f"at = {2 * math.hypot(0.5, 0.05)!r}")
)
BASE_HISTORY = BASE_DYNAMIC.replace("value = [0.0, -10.0]", "history = [[0.0, [0.0, 0.0]], [0.004, [0.0, -10.0]]]")
BASES = {
    "beam": tomllib.loads(BASE_STATIC),
    "frame": tomllib.loads(BASE_FRAME),
    "arc": tomllib.loads(BASE_ARC),
    "curve": tomllib.loads(BASE_CURVE),
    "history": tomllib.loads(BASE_HISTORY),
}
# the tables of this area in each base, by their path in the scene
TABLES = {
    "beam": ["beam"],
    "frame": ["member[0]", "member[1]", "joint[0]"],
    "arc": ["beam", "beam.arc"],
    "curve": ["beam", "beam.curve"],
    "history": ["load[0]"],
}
# values of a wrong shape for vectors and point lists, on top of the fuzzer's BAD_VALUES
SHAPES = [[[0.0, 0.0]], [[0.0, 0.0, 0.0, 0.0]], [0.0, "a"], [[0.0, 0.0], [0.0, 0.0]], [[1.0, [0.0]]], [[0.0]]]
# keys whose value other tables refer to (names, arclengths, positions): a change may be refused there
REFERRED = {"name", "length", "elements", "arc", "curve", "radius", "angle", "degrees", "points", "start", "direction"}
# the tables that refer to a member or to a point of the beam
REFERRING = ("joint[", "constraint[", "load[", "member", "analysis")
DROPPED = object()


def _table(data: dict, path: str) -> dict:
    node: dict = data
    for part in path.split("."):
        name, _, index = part.partition("[")
        node = node[name][int(index[:-1])] if index else node[name]
    return node


@st.composite
def mutations(draw) -> tuple[str, dict, str, str, str]:
    base = draw(st.sampled_from(sorted(BASES)))
    data = copy.deepcopy(BASES[base])
    path = draw(st.sampled_from(TABLES[base]))
    table = _table(data, path)
    op = draw(st.sampled_from(["value", "value", "shape", "number", "drop", "unknown"]))
    if op == "unknown":
        key = draw(st.sampled_from(UNKNOWN_KEYS))
        table[key] = 1.0
        return base, data, path, key, op
    key = draw(st.sampled_from(sorted(table)))
    if op == "drop":
        del table[key]
    elif op == "value":
        table[key] = draw(st.sampled_from(BAD_VALUES))
    elif op == "shape":
        table[key] = draw(st.sampled_from(SHAPES))
    else:
        table[key] = draw(st.floats(allow_nan=True, allow_infinity=True) | st.integers(-(10**6), 10**6))
    return base, data, path, key, op


def _allowed(path: str, key: str, op: str) -> tuple[str, ...]:
    """The prefixes a refusal of the mutation ``op`` of ``path.key`` may start with: the key itself; for a
    key left out, its table (it may name the alternative it lacks: ``value`` for ``history``); for a size
    or a position, its table (``height`` against the length) and the tables that refer to it."""
    own: tuple[str, ...] = (f"{path}.{key}:", f"{path}.{key}.", f"{path}.{key}[")
    if op == "unknown":
        return own
    if op == "drop" or key in REFERRED:
        own += (f"{path}.", path.split(".")[0] + ".")
    if key in REFERRED:
        own += REFERRING
    return own


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(mutations())
def test_a_mutated_geometry_key_builds_or_is_refused_at_its_key(case):
    base, data, path, key, op = case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a legal but suspicious input may warn; the outcome is what counts
        try:
            scene_from_dict(data)
        except SceneError as exc:
            message = str(exc)
            assert message.startswith(_allowed(path, key, op)), (base, path, key, op, message)
            assert "Traceback" not in message and "\n" not in message, message


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(st.floats(-1.0, 1.0, allow_nan=False), st.floats(-1e3, 1e3, allow_nan=False)),
        min_size=0,
        max_size=5,
    )
)
def test_a_generated_history_builds_or_is_refused_at_its_key(points):
    """Histories of any length, order and sign (times out of order, repeated, negative, empty)."""
    data = copy.deepcopy(BASES["history"])
    data["load"][0]["history"] = [[t, [0.0, v]] for t, v in points]
    try:
        scene_from_dict(data)
    except SceneError as exc:
        assert str(exc).startswith("load[0].history"), str(exc)
    else:
        times = [t for t, _ in points]
        assert times and all(b > a for a, b in zip(times, times[1:], strict=False)), times  # accepted: increasing


def test_the_bases_build_without_a_warning():
    """The mutations start from valid scenes (otherwise the suite tests nothing but the first error)."""
    for base in BASES.values():
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            scene_from_dict(copy.deepcopy(base))


@st.composite
def variations(draw) -> tuple[str, dict, str]:
    """A legal but unusual geometry or history (the load kept at the end): it solves, warns or is refused."""
    base = draw(st.sampled_from(["arc", "curve", "history"]))
    data = copy.deepcopy(BASES[base])
    beam, load = data["beam"], data["load"][0]
    if base == "arc":
        arc = beam["arc"]
        arc["radius"] = draw(st.floats(0.004, 5.0))
        arc["degrees"] = draw(st.floats(1.0, 360.0))
        load["at"] = arc["radius"] * math.radians(arc["degrees"])
        return base, data, "beam.arc"
    if base == "curve":
        y = draw(st.floats(-0.6, 0.6))
        x = draw(st.floats(0.05, 0.95))
        beam["curve"] = {"points": [[0.0, 0.0], [x, y], [1.0, 0.0]]}
        load["at"] = math.hypot(x, y) + math.hypot(1.0 - x, y)
        return base, data, "beam.curve"
    times = sorted(draw(st.lists(st.floats(0.0, 0.004), min_size=1, max_size=4)))
    load["history"] = [[t, [0.0, draw(st.floats(-1e3, 1e3))]] for t in times]
    return base, data, "load[0].history"


@settings(max_examples=8, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(variations())
def test_an_unusual_geometry_scene_solves_to_a_promised_outcome(tmp_path_factory, case):
    """Through the command line: a one-line refusal naming the key (exit 2), a failure with its status
    (exit 1) or a result (exit 0) whose warnings name the doubtful key; each within the fuzzer's time limit."""
    base, data, path = case
    folder = tmp_path_factory.mktemp(base)
    scene = folder / "scene.toml"
    scene.write_text(dump_scene(data))
    out = folder / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    check_outcome(code, stderr, out)
    if code == 2:
        assert stderr.removeprefix("ancf-casadi: error: ").startswith((path, "beam.", "load[0].")), stderr
    else:
        result = json.loads((out / "result.json").read_text())
        for w in result["warnings"]:
            if "GeometryWarning" in w or "chord" in w or "fibre" in w:
                assert w.startswith(path), w
