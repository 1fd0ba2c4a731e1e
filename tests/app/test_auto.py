"""A scene's model chosen to a tolerance: ``[model] auto = true`` and ``ancf-casadi solve --tol/--rtol``."""

from __future__ import annotations

import json

import pytest
from scenes import check_outcome, run_in_process

import ancf_casadi as ac

AUTO = """
[beam]
length = 1.0
height = 0.01
width = 0.01

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3
shear_factor = "paper"

[model]
auto = true
rtol = 1e-3

[[constraint]]
kind = "clamp"
at = 0.0
preset = "paper"

[[load]]
kind = "force"
at = 1.0
value = [0.0, -10.0]
"""


def _run(tmp_path, text: str, *extra: str):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out), *extra])
    check_outcome(code, stderr, out)
    return code, stderr, (json.loads((out / "result.json").read_text()) if code != 2 else None)


def _exact_tip_uy() -> float:
    """The Table 2 cantilever's tip deflection by the exact (inextensible) elastica, P L^2 / EI = 0.06."""
    return ac.analytic.cantilever_elastica(10.0 * 12 / (2e11 * 0.01**4)).uy


def test_auto_scene_meets_its_tolerance_and_reports_the_choice(tmp_path):
    code, stderr, result = _run(tmp_path, AUTO)
    assert code == 0, stderr
    true_error = abs(result["tip"]["displacement"][1] - _exact_tip_uy())
    assert true_error < 1e-3 * abs(_exact_tip_uy())
    model = result["model"]
    assert model["element"] == result["element"] and model["n_elements"] == result["n_elements"]
    assert model["candidates"] and model["reference"]["n_elements"] == 100
    assert result["estimated_error"]["value"] == model["estimated_error"]


def test_command_line_tol_does_what_auto_does(tmp_path):
    """``--rtol`` on a scene that names its element and mesh (here the paper's NE, 4 elements) replaces them
    by the chosen model, as ``auto = true`` does.  (Which of two models that both meet the tolerance is the
    cheapest depends on measured CPU time, so the test asserts the tolerance and the record.)"""
    text = AUTO.replace("[model]\nauto = true\nrtol = 1e-3\n", "").replace(
        "width = 0.01\n", 'width = 0.01\nelement = "ne"\nelements = 4\n'
    )
    code, stderr, result = _run(tmp_path, text, "--rtol", "1e-3")
    assert code == 0, stderr
    assert result["model"]["element"] == result["element"] and result["model"]["met"]
    assert abs(result["tip"]["displacement"][1] - _exact_tip_uy()) < 1e-3 * abs(_exact_tip_uy())
    assert (result["element"], result["n_elements"]) != ("ne", 4)  # NE with 4 elements misses 1e-3


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("rtol = 1e-3", "rtol = -1.0", "model.rtol"),
        ("rtol = 1e-3", "rtol = 1e-3\ntol = 1e-6", "model.tol"),
        ("auto = true", "auto = 1", "model.auto"),
        ("auto = true", "auto = true\ncolour = 2", "model.colour"),
        ("width = 0.01\n", "", "beam.width"),
    ],
)
def test_bad_model_tables_name_their_key(tmp_path, old, new, key):
    code, stderr, _ = _run(tmp_path, AUTO.replace(old, new, 1))
    assert code == 2
    assert stderr.startswith(f"ancf-casadi: error: {key}:"), stderr
