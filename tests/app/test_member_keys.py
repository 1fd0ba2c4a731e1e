"""Scene errors of members, joints and curves at the key the user wrote (``joint[1].b``,
``member[1].curve.points``), not under ``constraint[0].joints`` or ``scene``."""

from __future__ import annotations

import copy
import math
import tomllib
import warnings

import pytest
from test_fuzz import BASE_ARC, BASE_FRAME, BASE_STATIC, run_in_process

from ancf_casadi.app.scene import SceneError, scene_from_dict
from ancf_casadi.model.reference_checks import GeometryWarning

FRAME = tomllib.loads(BASE_FRAME)
STATIC = tomllib.loads(BASE_STATIC)


def _frame() -> dict:
    return copy.deepcopy(FRAME)


def _refused(data: dict, key: str) -> str:
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    assert str(info.value).startswith(key + ":"), str(info.value)
    return str(info.value)


def test_a_node_joined_twice_names_the_joint():
    d = _frame()
    d["member"].append({"name": "third", "length": 1.0, "elements": 2, "start": [0.0, 1.0]})
    d["joint"].append({"kind": "rigid", "a": "third", "b": "beam", "at_a": "start"})
    assert "as joint 0 does" in _refused(d, "joint[1].b")


def test_a_loop_of_joints_names_the_joint():
    d = _frame()
    d["joint"].append({"kind": "hinge", "a": "beam", "b": "column", "at_a": "start", "at_b": "end"})
    assert "a loop of joints" in _refused(d, "joint[1].b")


def test_a_joint_the_element_cannot_carry_names_the_joint_kind():
    d = _frame()
    for m in d["member"]:
        m["start"] = [*m.get("start", [0.0, 0.0]), 0.0]
    d["member"][0] |= {"element": "cable3d", "direction": [0.0, 1.0, 0.0]}
    d["load"][0]["value"] = [0.0, -10.0, 0.0]
    assert "needs a section frame" in _refused(d, "joint[0].kind")


def test_a_curve_out_of_the_plane_names_its_points():
    d = copy.deepcopy(STATIC)
    del d["beam"]["length"]
    d["beam"]["curve"] = {"points": [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [1.5, 0.0, 0.2]]}
    assert "points[3] has z = 0.2" in _refused(d, "beam.curve.points")
    f = _frame()
    del f["member"][1]["start"], f["member"][1]["length"]
    f["member"][1]["curve"] = {"points": [[0.0, 1.0, 0.0], [0.5, 1.0, 0.0], [1.0, 1.0, 0.1]]}
    _refused(f, "member[1].curve.points")


def test_unevenly_spaced_curve_points_are_refused_or_warned_at_the_key():
    d = copy.deepcopy(STATIC)
    del d["beam"]["length"]
    d["beam"]["curve"] = {"points": [[0.0, 0.0], [0.001, 0.0], [0.002, 0.0], [1.0, 0.0]]}
    assert "998 times the shortest" in _refused(d, "beam.curve.points")
    d["beam"]["curve"] = {"points": [[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [0.96, 0.0]]}  # 1.2x
    d["load"][0]["at"] = 0.96
    with pytest.warns(GeometryWarning, match=r"^beam\.curve\.points: the longest chord .* 1\.2 times"):
        scene_from_dict(d)


def test_an_evenly_spaced_curve_builds_without_a_warning():
    d = copy.deepcopy(STATIC)
    del d["beam"]["length"]
    d["beam"]["curve"] = {"points": [[0.0, 0.0], [0.25, 0.0], [0.5, 0.0], [0.75, 0.0]]}
    d["load"][0]["at"] = 0.75
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene_from_dict(d)


def test_rtol_on_a_member_scene_is_refused_as_a_structure(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(BASE_FRAME)
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(tmp_path / "out"), "--rtol", "1e-2"])
    assert code == 2, stderr
    assert "has no members" not in stderr
    assert "a Structure of members is not supported" in stderr, stderr
    assert stderr.startswith("ancf-casadi: error: --rtol: "), stderr  # the flag the user gave
    assert not (tmp_path / "out").exists()


def test_a_bad_start_of_an_arc_names_the_beam_key():
    # start is a key of [beam]; it was reported as beam.arc.start
    d = tomllib.loads(BASE_ARC)
    d["beam"]["start"] = [1.0]
    _refused(d, "beam.start")


@pytest.mark.parametrize("value", [-1, 2.5, "abc", {"a": 1}])
def test_tangents_that_are_not_a_list_name_the_key(value):
    # -1 ended in a TypeError ("object of type 'int' has no len()")
    d = copy.deepcopy(STATIC)
    del d["beam"]["length"]
    d["beam"]["curve"] = {"points": [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]], "tangents": value}
    d["beam"]["elements"] = 2
    _refused(d, "beam.curve.tangents")


def test_an_arc_tighter_than_its_section_names_the_radius():
    d = tomllib.loads(BASE_ARC)
    d["beam"]["arc"]["radius"] = 0.004
    d["load"][0]["at"] = 0.004 * math.pi / 3
    assert "the section overlaps itself" in _refused(d, "beam.arc.radius")
    d["beam"]["arc"]["radius"] = 0.009
    d["load"][0]["at"] = 0.009 * math.pi / 3
    with pytest.warns(GeometryWarning, match=r"^beam\.arc\.radius: an arc of radius 0.009 m"):
        scene_from_dict(d)
