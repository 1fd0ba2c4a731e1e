"""Scene syntax of the geometry: [[member]], [[joint]], geometry keys, member on supports and loads."""

import math
import re
import tomllib

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.app.scene import SceneError, scene_from_dict
from ancf_casadi.model.structure import Joint, Member, Structure
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate
from ancf_casadi.status import Status

FRAME = """
[[member]]
name = "column"
element = "cable"
length = 1.0
height = 0.02
width = 0.02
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
E = 1.0e7
nu = 0.0

[[constraint]]
kind = "clamp"
member = "column"
at = 0.0

[[load]]
kind = "force"
member = "beam"
at = 1.0
value = [0.0, -0.01]

[analysis]
kind = "static"
solver = "newton"
"""

ARCH = """
[beam]
element = "ne"
height = 0.02
width = 0.02
elements = 8
start = [-1.0, 0.0]
arc = { radius = 1.0, degrees = 180, tangent = [0.0, 1.0], normal = [1.0, 0.0] }

[material]
law = "plane_stress"
E = 1.0e7
nu = 0.0

[[constraint]]
kind = "pin"
at = 0.0

[[constraint]]
kind = "pin"
at = 3.141592653589793

[[load]]
kind = "force"
at = 1.5707963267948966
value = [0.0, -0.01]

[analysis]
kind = "static"
solver = "newton"
"""


def test_frame_scene_is_the_python_structure():
    scene = scene_from_dict(tomllib.loads(FRAME))
    beam = ac.Beam("cable", 1.0, 0.02, 0.02, 2, geometry=ac.Straight(origin=(0.0, 1.0)))
    column = ac.Beam("cable", 1.0, 0.02, 0.02, 2, geometry=ac.Straight(direction=(0.0, 1.0)))
    structure = Structure((Member("column", column), Member("beam", beam)), (Joint("rigid", "column", "beam"),))
    model = ac.Model(
        structure,
        ac.plane_stress(1e7, 0.0),
        [ac.Clamp(0.0, member="column")],
        [ac.PointForce(at=1.0, value=(0.0, -0.01), member="beam")],
    )
    assert scene.model.beam == model.beam
    a = ac.solve_static(scene.model, ac.Newton()).tip()
    b = ac.solve_static(model, ac.Newton()).tip("beam")
    np.testing.assert_allclose(a["position"], b["position"], rtol=0, atol=1e-12)
    assert a["displacement"][1] < -1e-3


def test_arch_scene_reads_the_arc():
    scene = scene_from_dict(tomllib.loads(ARCH))
    g = scene.model.beam.geometry
    assert (
        isinstance(g, ac.Arc)
        and g.angle == pytest.approx(math.pi)
        and scene.model.beam.length == pytest.approx(math.pi)
    )
    np.testing.assert_allclose(scene.model.point(scene.model.q_ref, math.pi / 2)[0], [0.0, 1.0], atol=1e-15)
    sol = ac.solve_static(scene.model, ac.Newton())
    assert sol.point(math.pi / 2)["displacement"][1] < 0


def _edit(text: str, old: str, new: str) -> dict:
    assert old in text
    return tomllib.loads(text.replace(old, new, 1))


@pytest.mark.parametrize(
    "text, old, new, key",
    [
        (FRAME, 'kind = "rigid"', 'kind = "weld"', "joint[0].kind"),
        (FRAME, 'a = "column"', 'a = "post"', "joint[0].a"),
        (FRAME, 'b = "beam"', 'b = "column"', "joint[0].b"),
        (FRAME, "start = [0.0, 1.0]", "start = [0.0, 2.0]", "joint[0].at_b"),
        (FRAME, 'member = "beam"', 'member = "girder"', "load[0].member"),
        (FRAME, 'member = "column"\nat', 'member = "beam"\nat', "constraint[0].member"),
        (FRAME, "direction = [0.0, 1.0]", "direction = [0.0, 0.0]", "member[0].direction"),
        (FRAME, "direction = [0.0, 1.0]", 'direction = "up"', "member[0].direction"),
        (FRAME, 'name = "beam"', 'name = "column"', "member[1].name"),
        (FRAME, 'name = "beam"\nlength = 1.0', 'name = "beam"\nelement = "ne"\nlength = 1.0', "member[1].element"),
        (FRAME, "elements = 2\nstart", "elementz = 2\nstart", "member[1].elementz"),
        (FRAME, 'member = "beam"\n', "", "load[0].member"),
        (ARCH, "radius = 1.0", "radius = -1.0", "beam.arc.radius"),
        (ARCH, "degrees = 180", "degrees = 400", "beam.arc.degrees"),
        (ARCH, "degrees = 180, ", "", "beam.arc.angle"),
        (ARCH, "normal = [1.0, 0.0]", "normal = [0.0, 1.0]", "beam.arc.normal"),
        (ARCH, "normal = [1.0, 0.0]", "normal = [0.0, 0.0, 1.0]", "beam.arc.normal"),
        (ARCH, "elements = 8\n", "elements = 8\nlength = 2.0\n", "beam.length"),
        (ARCH, "elements = 8\n", "elements = 8\ndirection = [1.0, 0.0]\n", "beam.arc"),
        (ARCH, "at = 1.5707963267948966", "at = 4.0", "load[0].at"),
    ],
)
def test_bad_geometry_scene_input_names_the_key(text, old, new, key):
    with pytest.raises(SceneError, match="^" + re.escape(key) + ":"):
        scene_from_dict(_edit(text, old, new))


def test_a_jointed_dynamic_scene_runs():
    # the joints' map carries the mass (tests/model/test_structure_dynamics.py); from a scene the frame swings
    data = _edit(FRAME, 'kind = "static"\nsolver = "newton"', 'kind = "dynamic"\nt_end = 0.01\ndt = 0.001')
    data["material"]["density"] = 1000.0
    scene = scene_from_dict(data)
    assert scene.model.jointed
    tr = simulate(scene.model, GeneralizedAlpha(), t_end=0.01, dt=1e-3)
    assert tr.status is Status.CONVERGED and np.abs(tr.x[-1]).max() > 0


def test_beam_and_members_are_exclusive():
    data = tomllib.loads(FRAME)
    data["beam"] = tomllib.loads(ARCH)["beam"]
    with pytest.raises(SceneError, match="^beam:"):
        scene_from_dict(data)


def test_a_mesh_beyond_memory_is_one_line_before_the_support_check():
    # the support check builds the reference coordinates: the size check must come first (it did not:
    # 10^12 elements ended in a MemoryError)
    data = tomllib.loads(ARCH)
    data["beam"]["elements"] = 10**12
    with pytest.raises(SceneError, match=r"^beam\.elements:"):
        scene_from_dict(data)
