"""Exact rods by shooting (``ancf_casadi.analytic``) against closed forms, and the planar cables against them
under both strain measures."""

import math

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi import analytic as an
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi.kernels.materials import Measure

# ---- the shooting solver against closed forms ----------------------------------------------------------
# RK4 with 1000 steps: error O((kappa L / 1000)^4) ~ 1e-11 at kappa L ~ 3; shooting Newton to 1e-13.


def test_small_load_is_euler_bernoulli_and_timoshenko():
    """P L^3 / 3EI (shear-rigid) and P L^3 / 3EI + P L / GA (shear-deformable), linear theory; the
    nonlinear correction is O(alpha^2) ~ 1e-12 at alpha = 1e-6."""
    P, L, EI, GA = 1e-6, 2.0, 3.0, 50.0
    rigid = an.solve_rod(an.Rod(L, EA=1e12, EI_z=EI), force=(0.0, -P))
    assert rigid.tip_displacement[1] == pytest.approx(-an.euler_bernoulli_force(P, L, EI), rel=1e-9)
    shear = an.solve_rod(an.Rod(L, EA=1e12, EI_z=EI, GA=GA), force=(0.0, -P))
    assert shear.tip_displacement[1] == pytest.approx(-(P * L**3 / (3 * EI) + P * L / GA), rel=1e-9)


def test_pure_bending_is_a_circle_of_radius_EI_over_M():
    """Reissner: n = 0, so no stretch and constant curvature M / EI; every station lies on the circle."""
    L, EI, EA, M = 1.0, 2.0, 1e3, 4.0
    sol = an.solve_rod(an.Rod(L, EA=EA, EI_z=EI), moment=M)
    ux, uy, rot = an.circular_arc_tip(M * L / EI)
    np.testing.assert_allclose(sol.tip_displacement[:2], [ux, uy], rtol=0, atol=1e-11)
    assert sol.tip_rotation == pytest.approx(rot, abs=1e-11)
    radius = EI / M
    dist = np.linalg.norm(sol.positions[:, :2] - [0.0, radius], axis=1)
    np.testing.assert_allclose(dist, radius, rtol=1e-11)
    np.testing.assert_allclose(sol.strains[:, 0], 1.0, atol=1e-14)


def test_green_rod_stretches_under_pure_bending():
    """Green rod: n1 = 0 gives lambda^2 = 1 + 2 M^2 / (EI EA) and curvature per reference length
    lambda^2 M / EI: a circle of radius EI / (lambda M) over the arc length lambda L (closed form)."""
    L, EI, EA, M = 1.0, 2.0, 1e3, 4.0
    sol = an.solve_rod(an.Rod(L, EA=EA, EI_z=EI, measure="green"), moment=M)
    lam = math.sqrt(1 + 2 * M**2 / (EI * EA))
    assert sol.tip_stretch == pytest.approx(lam, rel=1e-13)
    radius = EI / (lam * M)
    angle = lam * L / radius
    tip = [radius * math.sin(angle), radius * (1 - math.cos(angle))]
    np.testing.assert_allclose(sol.tip[:2], tip, rtol=0, atol=1e-11)


@pytest.mark.parametrize("alpha", [0.5, 3.0, 10.0])
def test_inextensible_limit_is_the_elastica(alpha):
    """EA / EI = 1e12: axial strain ~ alpha 1e-12, far below the 1e-9 tolerance."""
    sol = an.solve_rod(an.Rod(1.0, EA=1e12, EI_z=1.0), force=(0.0, -alpha))
    ref = an.cantilever_elastica(alpha)
    np.testing.assert_allclose(sol.tip_displacement[:2], [ref.ux, ref.uy], rtol=0, atol=1e-9)
    assert sol.tip_rotation == pytest.approx(ref.rotation, abs=1e-9)


def test_axial_stretch():
    """Reissner: u = P L / EA exactly; Green: EA lambda (lambda^2 - 1) / 2 = P."""
    L, EA, P = 1.5, 100.0, 7.0
    r = an.solve_rod(an.Rod(L, EA=EA, EI_z=1.0), force=(P, 0.0))
    assert r.tip_displacement[0] == pytest.approx(P * L / EA, rel=1e-12)
    g = an.solve_rod(an.Rod(L, EA=EA, EI_z=1.0, measure="green"), force=(P, 0.0))
    lam = g.tip_stretch
    assert EA * lam * (lam**2 - 1) / 2 == pytest.approx(P, rel=1e-12)
    assert g.tip_displacement[0] == pytest.approx((lam - 1) * L, rel=1e-12)


def test_integration_converges_at_fourth_order():
    ref = an.cantilever_elastica(5.0)
    errs = [
        abs(an.solve_rod(an.Rod(1.0, EA=1e12, EI_z=1.0), force=(0.0, -5.0), steps=n).tip_displacement[1] - ref.uy)
        for n in (100, 200)
    ]
    assert 12 < errs[0] / errs[1] < 20  # 2^4 = 16


def test_curved_reference_arc():
    """Unloaded: the arc itself.  Under an end moment an arc stays an arc, of curvature 1/R + M/EI."""
    R, angle, EI = 2.0, math.pi / 2, 3.0
    rod = an.Rod.arc(R, angle, EA=1e4, EI_z=EI)
    free = an.solve_rod(rod)
    np.testing.assert_allclose(free.tip, [R, R, 0.0], atol=1e-12)
    np.testing.assert_allclose(an.reference_centreline(rod, 4)[-1], [R, R, 0.0], atol=1e-12)
    M = 1.5
    k = 1 / R + M / EI
    bent = an.solve_rod(rod, moment=M)
    L = R * angle
    np.testing.assert_allclose(bent.tip[:2], [math.sin(k * L) / k, (1 - math.cos(k * L)) / k], atol=1e-11)


def test_quarter_circle_out_of_plane_small_load():
    """Curved reference with torsion: a quarter-circle cantilever under an out-of-plane tip force deflects by
    P R^3 / EI pi/4 + P R^3 / GJ (3 pi/4 - 2) (linear theory, Castigliano)."""
    R, EI, GJ, P = 2.0, 3.0, 1.3, 1e-7
    sol = an.solve_rod(an.Rod.arc(R, math.pi / 2, EA=1e13, EI_z=EI, GJ=GJ), force=(0.0, 0.0, P))
    ref = P * R**3 / EI * math.pi / 4 + P * R**3 / GJ * (3 * math.pi / 4 - 2)
    assert sol.tip_displacement[2] == pytest.approx(ref, rel=1e-9)


def test_end_moment_in_space_makes_a_helix():
    """n = 0 and isotropic bending: d1' = (m x d1) / EI with m constant, so d1 turns about m at the rate
    |m| / EI whatever GJ: the centreline is a helix about m (closed form), unstretched."""
    EI, GJ, L = 2.0, 0.7, 1.5
    m = np.array([0.3, -0.5, 0.9])
    sol = an.solve_rod(an.Rod(L, EA=1e3, EI_z=EI, GJ=GJ), moment=m)
    k = np.linalg.norm(m) / EI
    a, e1 = m / np.linalg.norm(m), np.array([1.0, 0.0, 0.0])
    par = a * a[0]
    tip = par * L + ((e1 - par) * math.sin(k * L) + np.cross(a, e1) * (1 - math.cos(k * L))) / k
    np.testing.assert_allclose(sol.tip, tip, rtol=0, atol=1e-12)


def test_spatial_rod_anisotropic_bending_and_torsion():
    """Small loads: deflections P L^3 / 3EI about each axis; a pure torque twists a straight rod by
    M L / GJ about its axis and leaves it straight (closed forms)."""
    L, EIy, EIz, GJ, P = 1.0, 2.0, 5.0, 0.7, 1e-6
    rod = an.Rod(L, EA=1e12, EI_z=EIz, EI_y=EIy, GJ=GJ)
    sol = an.solve_rod(rod, force=(0.0, P, P))
    assert sol.tip_displacement[1] == pytest.approx(P * L**3 / (3 * EIz), rel=1e-8)
    assert sol.tip_displacement[2] == pytest.approx(P * L**3 / (3 * EIy), rel=1e-8)
    T = 0.3
    twist = an.solve_rod(rod, moment=(T, 0.0, 0.0))
    d2 = twist.frames[-1][:, 1]
    assert math.atan2(d2[2], d2[1]) == pytest.approx(T * L / GJ, abs=1e-12)
    np.testing.assert_allclose(twist.tip_displacement, 0.0, atol=1e-14)


def test_spatial_rod_under_an_oblique_force_is_the_planar_rod_turned():
    """Isotropic bending: the rod deforms in the plane of e_x and the force (symmetry)."""
    rod = an.Rod(1.0, EA=50.0, EI_z=1.0)
    a = an.solve_rod(rod, force=(0.4, -2.0))
    c, s = math.cos(0.7), math.sin(0.7)
    b = an.solve_rod(rod, force=(0.4, -2.0 * c, -2.0 * s))
    np.testing.assert_allclose(b.tip_displacement, [a.tip_displacement[0], c * a.tip_displacement[1],
                                                    s * a.tip_displacement[1]], atol=1e-12)  # fmt: skip


def test_rod_input_is_validated():
    with pytest.raises(ValueError, match="^measure"):
        an.Rod(1.0, EA=1.0, EI_z=1.0, measure="cauchy")
    with pytest.raises(ValueError, match="^GA"):
        an.Rod(1.0, EA=1.0, EI_z=1.0, GA=1.0, measure="green")
    with pytest.raises(ValueError, match="^EA"):
        an.Rod(1.0, EA=-1.0, EI_z=1.0)
    with pytest.raises(ValueError, match="^curvature"):
        an.Rod(1.0, EA=1.0, EI_z=1.0, curvature=(0.0, 1.0))
    with pytest.raises(ValueError, match="^steps"):
        an.solve_rod(an.Rod(1.0, EA=1.0, EI_z=1.0), steps=0)
    with pytest.raises(ValueError, match="^force"):
        an.solve_rod(an.Rod(1.0, EA=1.0, EI_z=1.0), force=(1.0, 2.0, 3.0, 4.0))


# ---- the planar cables against the exact rods ----------------------------------------------------------
# A stocky cantilever (h / L = 0.1, so the axial strain, ~1e-3, is visible) under a tip force with an axial
# and a transverse component and a tip moment.  The rod's clamp fixes position and direction, not the
# stretch: the cables' clamp leaves r_X.x free (and, for cable5, r_XX: the paper preset).
L, H, W, E = 1.0, 0.1, 0.1, 1.0e6
EA, EI = E * H * W, E * W * H**3 / 12
FORCE, MOMENT = (0.5 * EI / L**2, -2.0 * EI / L**2), 1.0 * EI / L


def cable_tip(element: str, n: int, measure: str, force=FORCE, moment=MOMENT, height=H) -> np.ndarray:
    model = ac.Model(
        ac.Beam(element, L, height, W, n),
        ac.Material("plane_stress", E, 0.0, measure=measure),
        [ac.Clamp(0.0, "paper", free=("r_X.x",))],
        [ac.PointForce(L, force), ac.PointMoment(L, moment)],
    )
    return np.array(ac.solve_static(model, ac.Newton()).tip()["displacement"])


def rod_tip(measure: str, force=FORCE, moment=MOMENT, height=H) -> np.ndarray:
    ea, ei = E * height * W, E * W * height**3 / 12
    return an.solve_rod(an.Rod(L, EA=ea, EI_z=ei, measure=measure), force, moment, steps=2000).tip_displacement[:2]


def _errors(element, meshes, measure):
    ref = rod_tip(measure)
    return [np.linalg.norm(cable_tip(element, n, measure) - ref) / np.linalg.norm(ref) for n in meshes]


@pytest.mark.parametrize("measure", ["reissner", "green"])
def test_cable_converges_to_its_rod(measure):
    """Cubic Hermite: the tip error falls at least at the fourth order (measured: about 5.5), 4 -> 16
    elements; under Green to the Green rod, under Reissner to the Reissner rod."""
    e4, e8, e16 = _errors("cable", (4, 8, 16), measure)
    assert e4 < 1e-3 and e4 / e8 > 16 and e8 / e16 > 16 and e16 < 3e-7


@pytest.mark.parametrize("measure", ["reissner", "green"])
def test_cable5_converges_to_its_rod(measure):
    """Quintic Hermite: eighth order (measured 7.8-8.0), and below 1e-9 at 8 elements."""
    e2, e4, e8 = _errors("cable5", (2, 4, 8), measure)
    assert e2 / e4 > 100 and e4 / e8 > 100 and e8 < 1e-9


@pytest.mark.slow
def test_cable_reaches_1e9_against_the_reissner_rod():
    (e64,) = _errors("cable", (64,), "reissner")
    assert e64 < 1e-9  # measured 4.8e-11


def test_green_and_reissner_rods_differ_at_the_order_of_the_axial_strain():
    """Halving the height divides the axial strain at the same P L^2 / EI by 4: the difference between the
    two measures follows (ratio 4 within 10 %), and is a few times the strain itself."""
    diffs, strains = [], []
    for h in (H, H / 2):
        ei = E * W * h**3 / 12
        f, m = (0.5 * ei, -2.0 * ei), 1.0 * ei
        g, r = rod_tip("green", f, m, h), rod_tip("reissner", f, m, h)
        sol = an.solve_rod(an.Rod(L, EA=E * h * W, EI_z=ei), f, m)
        strains.append(np.max(np.abs(sol.strains[:, 0] - 1)))
        diffs.append(np.linalg.norm(g - r) / np.linalg.norm(r))
    assert diffs[0] / diffs[1] == pytest.approx(strains[0] / strains[1], rel=0.1)
    assert 0.3 < diffs[0] / strains[0] < 10
    # the cables see the same difference: Green cable against the Reissner rod is off by it, not less
    off = np.linalg.norm(cable_tip("cable5", 8, "green") - rod_tip("reissner")) / np.linalg.norm(rod_tip("reissner"))
    assert off == pytest.approx(diffs[0], rel=1e-3)


# ---- the measure as a material option -------------------------------------------------------------------


def test_measure_is_validated_and_defaults_to_green():
    assert ac.plane_stress(1.0, 0.3).measure is Measure.GREEN
    assert ac.Material("plane_stress", 1.0, 0.3, measure="reissner").measure is Measure.REISSNER
    with pytest.raises(ValueError, match="^measure: unknown strain measure 'exact'"):
        ac.Material("plane_stress", 1.0, 0.3, measure="exact")


@pytest.mark.parametrize("element", ["ne", "omsh", "ne3d_eas"])
def test_reissner_is_rejected_for_continuum_elements(element):
    el = ac.get_element(element)
    law = "isotropic" if el.dim == 3 else "plane_stress"
    with pytest.raises(ValueError, match="^measure: 'reissner' applies to the cable elements only"):
        ac.Model(ac.Beam(element, 1.0, 0.1, 0.1, 2), ac.Material(law, 1.0, 0.3, measure="reissner"), [ac.Clamp()])


def test_kernel_is_keyed_by_the_measure():
    """Stretch one cable element uniformly to |r_X| = 1.1: energy EA eps^2 L / 2 with eps = 0.105 (Green)
    or 0.1 (Reissner)."""
    law, cable = ac.Law.PLANE_STRESS, ac.get_element("cable")
    green = element_kernel(cable, law)
    reissner = element_kernel(cable, law, measure=Measure.REISSNER)
    assert green is not reissner
    assert element_kernel(cable, law, measure=Measure.GREEN) is green
    geom, mat = [2.0, 0.1, 0.1], [1.0, 0.0, 1.0]
    u = np.array([0.0, 0.0, 0.1, 0.0, 0.2, 0.0, 0.1, 0.0])  # r = 1.1 X, r_X = (1.1, 0)
    area = 0.01
    assert float(green.energy(u, geom, mat)) == pytest.approx(0.5 * area * 0.105**2 * 2.0, rel=1e-12)
    assert float(reissner.energy(u, geom, mat)) == pytest.approx(0.5 * area * 0.1**2 * 2.0, rel=1e-12)


def test_scene_material_measure_reaches_the_model(tmp_path):
    """``[material] measure = "reissner"`` in a scene gives the Reissner cable; on a continuum element it is
    refused with its key."""
    from ancf_casadi.app.scene import SceneError, scene_from_dict

    data = {
        "beam": {"element": "cable", "length": 1.0, "height": 0.1, "width": 0.1, "elements": 4},
        "material": {"law": "plane_stress", "E": 1e6, "nu": 0.0, "measure": "reissner"},
        "constraint": [{"kind": "clamp", "at": 0.0}],
        "load": [{"kind": "force", "at": 1.0, "value": [0.0, -1.0]}],
    }
    scene = scene_from_dict(data)
    assert scene.model.material.measure.value == "reissner"
    data["beam"]["element"] = "ne"
    with pytest.raises(SceneError, match=r"^material\.measure:"):
        scene_from_dict(data)
    data["beam"]["element"], data["material"]["measure"] = "cable", "true"
    with pytest.raises(SceneError, match=r"^material\.measure:"):
        scene_from_dict(data)
