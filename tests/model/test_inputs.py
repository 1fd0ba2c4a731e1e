"""Bad input fails early and clearly: a ValueError naming the parameter before any graph is built, and on
the command line a one-line message naming the key, a non-zero exit and nothing written."""

import json
import math

import pytest
from conftest import run_cli

import ancf_casadi as ac
from ancf_casadi.kernels import kernel, shapes


@pytest.fixture
def no_graphs():
    """Fail if an element graph is built inside the block."""
    before = (kernel.element_kernel.cache_info().misses, shapes.shape_function.cache_info().misses)
    yield
    after = (kernel.element_kernel.cache_info().misses, shapes.shape_function.cache_info().misses)
    assert after == before, "a graph was built before the input was rejected"


def _beam(**kw):
    args = {"element": "ne", "length": 1.0, "height": 0.01, "width": 0.01, "n_elements": 4} | kw
    return ac.Beam(**args)


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"nu": 0.5}, "nu"),
        ({"nu": 0.7}, "nu"),
        ({"E": 0.0}, "E"),
        ({"E": -2e11}, "E"),
        ({"E": math.nan}, "E"),
        ({"nu": math.nan}, "nu"),
        ({"density": -1.0}, "density"),
        ({"shear_factor": 0.0}, "shear_factor"),
        ({"law": "rubber"}, "law"),
    ],
)
def test_material_errors_name_the_parameter(kwargs, param, no_graphs):
    args = {"law": "plane_stress", "E": 2e11, "nu": 0.3} | kwargs
    with pytest.raises(ValueError, match=rf"^{param}:"):
        ac.Material(**args)


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"n_elements": 0}, "n_elements"),
        ({"n_elements": 2.5}, "n_elements"),
        ({"n_elements": -3}, "n_elements"),
        ({"height": 0.0}, "height"),
        ({"width": -0.01}, "width"),
        ({"length": math.inf}, "length"),
        ({"length": math.nan}, "length"),
        ({"element": "timoshenko"}, "element"),
    ],
)
def test_beam_errors_name_the_parameter(kwargs, param, no_graphs):
    with pytest.raises(ValueError, match=rf"^{param}:"):
        _beam(**kwargs)


@pytest.mark.parametrize(
    ("load", "param"),
    [
        (ac.PointForce(1.5, (0.0, -10.0)), "at"),
        (ac.PointForce(-0.1, (0.0, -10.0)), "at"),
        (ac.PointForce(1.0, (0.0, -10.0, 0.0)), "value"),
        (ac.PointForce(1.0, (0.0, math.nan)), "value"),
        (ac.PointMoment(2.0, -10.0), "at"),
        (ac.PointMoment(1.0, (0.0, 0.0, -10.0)), "value"),
        (ac.Gravity((0.0, -9.81, 0.0)), "value"),
    ],
)
def test_load_errors_name_the_parameter(load, param, no_graphs):
    mat = ac.plane_stress(2e11, 0.3, density=7800.0)
    with pytest.raises(ValueError, match=rf"^{param}:"):
        ac.Model(_beam(), mat, [ac.Clamp(0.0)], [load])


def test_model_errors_name_the_parameter(no_graphs):
    with pytest.raises(ValueError, match=r"^law:"):
        ac.Model(_beam(), ac.isotropic(2e11, 0.3))
    with pytest.raises(ValueError, match=r"^density:"):
        ac.Model(_beam(), ac.plane_stress(2e11, 0.3), [], [ac.Gravity((0.0, -9.81))])
    with pytest.raises(ValueError, match=r"^at:"):
        ac.Model(_beam(), ac.plane_stress(2e11, 0.3), [ac.Clamp(0.1)])  # no node at X = 0.1
    with pytest.raises(ValueError, match=r"^free:"):
        ac.Model(_beam(), ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0, free=("r_YY.y",))])
    with pytest.raises(ValueError, match=r"^preset:"):
        ac.Clamp(0.0, "welded")
    with pytest.raises(ValueError, match=r"^formulation:"):
        ac.PointMoment(1.0, 1.0, "follower")


SCENE = """
[beam]
element = "ne"
length = 1.0
height = 0.01
width = 0.01
elements = 5

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3
shear_factor = "paper"

[[constraint]]
kind = "clamp"
at = 0.0
preset = "paper"

[[load]]
kind = "force"
at = 1.0
value = [0.0, -10.0]

[analysis]
kind = "static"
"""

BAD = [
    ("nu = 0.3", "nu = 0.5", "material.nu"),
    ("E = 2.0e11", "E = -1.0", "material.E"),
    ("E = 2.0e11", "E = nan", "material.E"),
    ("elements = 5", "elements = 0", "beam.elements"),
    ("height = 0.01", "height = 0.0", "beam.height"),
    ('element = "ne"', 'element = "nope"', "beam.element"),
    ('law = "plane_stress"', 'law = "rubber"', "material.law"),
    ('law = "plane_stress"', 'law = "isotropic"', "material.law"),
    ("at = 1.0", "at = 1.5", "load[0].at"),
    ("value = [0.0, -10.0]", "value = [0.0, -10.0, 0.0]", "load[0].value"),
    ('kind = "force"', 'kind = "pressure"', "load[0].kind"),
    ("at = 0.0", "at = 0.33", "constraint[0].at"),
    ('preset = "paper"', 'preset = "glued"', "constraint[0].preset"),
    ('kind = "static"', 'kind = "static"\nsteps = 0', "analysis.steps"),
    ("width = 0.01", "width = 0.01\ncolour = 1", "beam.colour"),
]


@pytest.mark.parametrize(("old", "new", "key"), BAD, ids=[b[2] + ":" + b[1][:12] for b in BAD])
def test_scene_errors_name_the_key(old, new, key):
    import tomllib

    from ancf_casadi.app.scene import SceneError, scene_from_dict

    assert old in SCENE
    data = tomllib.loads(SCENE.replace(old, new, 1))
    with pytest.raises(SceneError) as err:
        scene_from_dict(data)
    assert str(err.value).startswith(key + ":"), str(err.value)


def test_cli_bad_scene_one_line_nonzero_nothing_written(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text(SCENE.replace("nu = 0.3", "nu = 0.5"))
    out = tmp_path / "out"
    res = run_cli("solve", scene, "--out", out)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "material.nu" in lines[0] and "Traceback" not in res.stderr
    assert not out.exists()


def test_cli_solves_a_scene(tmp_path):
    scene = tmp_path / "ok.toml"
    scene.write_text(SCENE)
    res = run_cli("solve", scene, "--out", tmp_path / "out")
    assert res.returncode == 0, res.stderr
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["status"] == "converged"
    # paper Table 2, NE, 5 elements
    assert abs(result["tip"]["displacement"][1] - (-0.01975106)) < 5e-8
    assert len(result["nodes"]) == 6 and all(len(n) == 3 for n in result["nodes"])
    assert result["tip"]["position"][2] == 0.0


def test_cli_reports_a_solver_failure(tmp_path):
    scene = tmp_path / "hard.toml"
    scene.write_text(SCENE.replace('kind = "static"', 'kind = "static"\nsolver = "newton"\ntol = 1e-30\nmax_iter = 1'))
    res = run_cli("solve", scene, "--out", tmp_path / "out")
    assert res.returncode == 1
    assert "did not converge" in res.stderr
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["status"] != "converged"


def test_cli_elements_json():
    res = run_cli("elements", "--json")
    assert res.returncode == 0
    rows = json.loads(res.stdout)
    names = {r["name"]: r for r in rows}
    assert {"omsh", "patsh", "ne", "shen"} <= set(names)
    assert names["ne"]["coordinates_per_node"] == ["r", "r_X", "r_Y-", "r_Y+"]
    assert names["shen"]["dim"] == 3 and len(names["shen"]["coordinates_per_node"]) == 7
    assert all(r["description"] for r in rows)
