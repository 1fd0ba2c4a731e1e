"""The ``[model]`` table names the quantity of interest (``quantity``), as ``choose_model`` takes it; a bad one
is refused, naming ``model.quantity``, before any solve."""

from __future__ import annotations

import json

import pytest
from conftest import run_cli
from test_auto import AUTO

from ancf_casadi.app.scene import SceneError, scene_from_dict


def test_a_scene_names_its_quantity_and_the_record_reports_it(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(AUTO.replace("rtol = 1e-3", 'rtol = 1e-2\nquantity = "tip displacement"'))
    res = run_cli("solve", scene, "--out", tmp_path / "out")
    assert res.returncode == 0, res.stderr
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["model"]["quantity"] == "tip displacement" and result["model"]["met"]


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ('auto = true\nrtol = 1e-3\nquantity = "curvature"', "model.quantity: unknown quantity 'curvature'"),
        ("auto = true\nrtol = 1e-3\nquantity = 3", "model.quantity: unknown quantity 3"),
        ('quantity = "tip"', "model.auto: a tolerance or a quantity chooses the model only with auto = true"),
    ],
)
def test_a_bad_quantity_is_refused_before_any_solve(tmp_path, table, message):
    scene = tmp_path / "scene.toml"
    scene.write_text(AUTO.replace("auto = true\nrtol = 1e-3", table))
    res = run_cli("solve", scene, "--out", tmp_path / "out", timeout=60)
    assert res.returncode == 2
    assert res.stderr.startswith(f"ancf-casadi: error: {message}"), res.stderr
    assert not (tmp_path / "out").exists()


def test_the_scene_quantity_reaches_the_choice():
    import tomllib

    scene = scene_from_dict(tomllib.loads(AUTO.replace("rtol = 1e-3", 'rtol = 1e-3\nquantity = "tip"')))
    assert scene.auto is not None and scene.auto.quantity == "tip"
    with pytest.raises(SceneError, match=r"^model\.quantity:"):
        scene_from_dict(tomllib.loads(AUTO.replace("rtol = 1e-3", 'rtol = 1e-3\nquantity = "energy"')))
