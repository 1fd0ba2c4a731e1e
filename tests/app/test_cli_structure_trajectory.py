"""The command line's dynamic output for a structure of two members: trajectory.csv, result.json.

Model: the hinged double pendulum of tests/models.py as a scene.  Reference: ``result.json``'s tip (the end
of the last member, ``summary``) and the library's own trajectory of the same run
(``Trajectory.point_history()``, its default the same tip); trajectory.csv writes 10 significant digits,
so its rows agree to 1e-9 m on positions below 1 m.  The hinge falls by millimetres in 0.02 s, so a row that
reports the first member's end instead of the tip is off by half a metre.
"""

import csv
import json

import numpy as np
from conftest import run_cli
from models import double_pendulum

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

SCENE = """
[[member]]
name = "upper"
element = "cable"
length = 0.5
height = 0.02
width = 0.02
elements = 3

[[member]]
name = "lower"
length = 0.5
elements = 3
start = [0.5, 0.0]

[[joint]]
kind = "hinge"
a = "upper"
b = "lower"

[material]
law = "plane_stress"
E = 2.0e7
nu = 0.3
density = 1000.0

[[constraint]]
kind = "pin"
member = "upper"
at = 0.0

[[load]]
kind = "gravity"
value = [0.0, -9.81]

[analysis]
kind = "dynamic"
t_end = 0.02
dt = 1.0e-3
integrator = "generalized_alpha"
rho_inf = 0.8
"""


def test_the_trajectory_rows_of_a_structure_follow_its_tip(tmp_path):
    scene = tmp_path / "double.toml"
    scene.write_text(SCENE)
    res = run_cli("solve", scene, "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    with (tmp_path / "o" / "trajectory.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    got = np.array([[float(r["tip_x"]), float(r["tip_y"])] for r in rows])
    result = json.loads((tmp_path / "o" / "result.json").read_text())
    assert result["member"] == "lower"
    np.testing.assert_allclose(got[-1], result["tip"]["position"][:2], rtol=0, atol=1e-9)
    ref = simulate(double_pendulum(), GeneralizedAlpha(0.8), t_end=0.02, dt=1e-3).point_history()
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
