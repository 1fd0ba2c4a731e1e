"""Spatial elements: planar equivalence, 3D Poisson locking and its removal, scenes."""

import json

import numpy as np
import pytest
from conftest import run_cli
from models import spatial_cantilever

import ancf_casadi as ac

SPATIAL = [e for e in ac.ELEMENTS.values() if e.dim == 3]


@pytest.mark.parametrize(("planar", "spatial"), [("ne", "ne3d"), ("patsh", "shen"), ("omsh", "omsh3d")])
def test_spatial_beam_loaded_in_its_plane_equals_the_planar_model_when_nu_is_zero(planar, spatial):
    """With nu = 0 the 3D law acting on an in-plane deformation is plane stress, and each spatial element
    contains its planar counterpart's kinematics: with equivalent (full) clamps, identical static answers."""
    ks = ac.paper_shear_factor(0.0)
    for load2, load3 in (((0.0, -10.0), (0.0, -10.0, 0.0)), (-10.0, (0.0, 0.0, -10.0))):
        cls = ac.PointForce if isinstance(load2, tuple) else ac.PointMoment
        a = ac.solve_static(
            ac.Model(
                ac.Beam(planar, 1.0, 0.01, 0.02, 5),
                ac.plane_stress(2e11, 0.0, shear_factor=ks),
                [ac.Clamp(0.0)],
                [cls(1.0, load2)],
            ),
            ac.Newton(),
        )
        b = ac.solve_static(
            ac.Model(
                ac.Beam(spatial, 1.0, 0.01, 0.02, 5),
                ac.isotropic(2e11, 0.0, shear_factor=ks),
                [ac.Clamp(0.0)],
                [cls(1.0, load3)],
            ),
            ac.Newton(),
        )
        ta, tb = a.tip()["displacement"], b.tip()["displacement"]
        np.testing.assert_allclose(tb[:2], ta, rtol=1e-6, atol=1e-10)  # Newton tolerance
        assert abs(tb[2]) < 1e-14


def test_where_planar_equivalence_cannot_hold():
    """With nu = 0.3, plane stress (free width) and ne3d (whose width strain cannot vary through the height)
    differ by the 3D Poisson locking: about 9 %."""
    ks = ac.paper_shear_factor(0.3)
    a = ac.solve_static(
        ac.Model(
            ac.Beam("ne", 1.0, 0.01, 0.01, 10),
            ac.plane_stress(2e11, 0.3, shear_factor=ks),
            [ac.Clamp(0.0, "paper")],
            [ac.PointForce(1.0, (0.0, -10.0))],
        ),
        ac.Newton(),
    )
    b = ac.solve_static(spatial_cantilever("ne3d", 10, (0.0, -10.0, 0.0)), ac.Newton())
    ratio = b.tip()["displacement"][1] / a.tip()["displacement"][1]
    assert 0.89 < ratio < 0.93


def test_ne3d_locks_and_the_eas_element_does_not():
    """Done-when: 20 elements, Table 1 beam in 3D, both load directions."""
    ref = ac.analytic.cantilever_elastica(10.0 * 12 / (2e11 * 0.01**4)).uy  # the exact elastica, EI of 0.01^2
    assert ref == pytest.approx(-0.019991, abs=1e-6)
    for force, axis in (((0.0, -10.0, 0.0), 1), ((0.0, 0.0, -10.0), 2)):
        locked = ac.solve_static(spatial_cantilever("ne3d", 20, force), ac.Newton()).tip()["displacement"][axis]
        eas = ac.solve_static(spatial_cantilever("ne3d_eas", 20, force), ac.Newton()).tip()["displacement"][axis]
        assert 0.08 < abs(locked - ref) / abs(ref) < 0.10
        assert abs(eas - ref) / abs(ref) < 1e-3
    assert ac.get_element("ne3d_eas").n_dofs == 36


def test_eas_keeps_the_thick_beam_behaviour():
    """Table 5's thick beam in 3D (5 elements): NE-3D-EAS within 0.1 % of Shen (complete quadratic section),
    where NE-3D is about 7 % stiff."""

    def tip(e):
        model = spatial_cantilever(e, 5, (0.0, -1e8, 0.0), 0.5, 0.1, symmetric=True)
        return ac.solve_static(model, ac.Newton()).tip()["displacement"][1]

    shen, ne3d, eas = tip("shen"), tip("ne3d"), tip("ne3d_eas")
    assert abs(eas - shen) / abs(shen) < 1e-3
    assert 0.05 < abs(ne3d - shen) / abs(shen) < 0.09


SCENE3D = """
[beam]
element = "{element}"
length = 1.0
height = 0.01
width = 0.01
elements = 4

[material]
law = "isotropic"
E = 2.0e11
nu = 0.3
density = 7800.0

[[constraint]]
kind = "clamp"
at = 0.0
preset = "paper"

[[load]]
kind = "force"
at = 1.0
value = [0.0, 0.0, -10.0]

[[load]]
kind = "gravity"
value = [0.0, -9.81, 0.0]

[analysis]
kind = "static"
"""


@pytest.mark.parametrize("element", [e.name for e in SPATIAL])
def test_every_spatial_element_runs_from_a_scene(element, tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE3D.format(element=element))
    res = run_cli("solve", scene, "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    tip = json.loads((tmp_path / "o" / "result.json").read_text())["tip"]["displacement"]
    assert -0.03 < tip[2] < -0.01 and tip[1] < 0  # bends out of the plane, and sags under gravity


def test_spherical_joint_and_spatial_moment_eq22():
    """A pinned (spherical) spatial beam with the paper's Eq. 22 moment about Z, against the rotation
    potential: the two agree at small rotation (Newton), and the joint keeps the root in place."""
    tips = []
    for form in ("eq22", "rotation"):
        m = ac.Model(
            ac.Beam("ne3d_eas", 1.0, 0.01, 0.01, 4),
            ac.isotropic(2e11, 0.3),
            [ac.Clamp(0.0, "paper")],
            [ac.PointMoment(1.0, (0.0, 0.0, -10.0), form)],
        )
        sol = ac.solve_static(m, ac.Newton())
        tips.append(sol.tip()["displacement"])
        assert np.allclose(sol.point(0.0)["displacement"], 0.0)
    np.testing.assert_allclose(tips[0], tips[1], atol=1e-8)
