"""Curved and rotated reference geometry (ancf_casadi.model.geometry): rigid-motion invariance, rotated straight
beams, convergence of a curved cantilever to the exact curved rod, and input validation."""

import math
import warnings

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.analytic.rod import Rod, solve_rod
from ancf_casadi.model.geometry import Arc, Curve, Straight


def _rotation(axis, angle: float) -> np.ndarray:
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _material(el, **kw):
    return ac.plane_stress(1e7, 0.3, **kw) if el.dim == 2 else ac.isotropic(1e7, 0.3, **kw)


def _rigid(model, Q, c) -> np.ndarray:
    """The free displacements of the rigid motion q -> Q q (+ c on the positions) of the reference."""
    el = model.beam.element
    q0 = model.q_ref.reshape(model.beam.n_nodes, el.coords_per_node, el.dim)
    q = np.einsum("ij,nkj->nki", Q, q0)
    for k, coord in enumerate(el.parsed):
        if coord.order == 0:
            q[:, k, :] += c
    return (q.ravel() - model.q_ref)[model.free]


FAST = ["omsh", "patsh", "ne", "ne_ans", "cable", "cable5", "omsh3d", "cable3d"]
SLOW = ["ne3d", "ne3d_eas", "shen"]


@pytest.mark.parametrize("name", FAST + [pytest.param(n, marks=pytest.mark.slow) for n in SLOW])
def test_ring_under_rigid_motion_has_zero_energy_and_residual(name):
    el = ac.get_element(name)
    if el.dim == 2:
        geometry, Q = Arc(1.0, 2 * math.pi), _rotation((0, 0, 1), 0.7)[:2, :2]
    else:
        geometry, Q = Arc(1.0, 1.5 * math.pi, tangent=(1, 0, 1), normal=(0, 1, 0)), _rotation((1, 2, 3), 0.9)
    model = ac.Model(ac.Beam(name, None, 0.05, 0.04, 6, geometry=geometry), _material(el))
    f = model.functions
    x = _rigid(model, Q, np.arange(el.dim) + 0.3)
    K = np.asarray(f.tangent(np.zeros(model.n_free), 1.0, model.mat, 0.0, model.p_default).full())
    U = float(f.strain_energy(x, 1.0, model.mat, 0.0, model.p_default))
    R = np.abs(np.asarray(f.residual(x, 1.0, model.mat, 0.0, model.p_default))).max()
    scale = np.abs(K).max()  # the residual of a unit deformation; round-off of R is ~1e-16 of it
    assert abs(U) < 1e-14 * scale
    assert R < 1e-14 * scale
    # and a deformation is not free: the test could fail
    assert float(f.strain_energy(0.01 * np.ones(model.n_free), 1.0, model.mat, 0.0, model.p_default)) > 1e-8 * scale


@pytest.mark.parametrize("name", ["ne", "cable", "omsh3d", "cable3d"])
def test_straight_beam_along_another_direction_is_the_x_beam_rotated(name):
    el = ac.get_element(name)
    if el.dim == 2:
        Q = _rotation((0, 0, 1), 0.6)
        geometry = Straight(origin=(0.2, -0.1), direction=Q[:2, 0])
    else:
        Q = _rotation((1, -2, 0.5), 1.1)
        geometry = Straight(origin=(0.2, -0.1, 0.3), direction=Q[:, 0], normal=Q[:, 1])
    force = np.array([0.0, -40.0, 25.0])[: el.dim]
    mat, Qd = _material(el), Q[: el.dim, : el.dim]
    straight = ac.Model(ac.Beam(name, 1.0, 0.02, 0.02, 4), mat, [ac.Clamp(0.0)], [ac.PointForce(at=1.0, value=force)])
    beam = ac.Beam(name, 1.0, 0.02, 0.02, 4, geometry=geometry)
    rotated = ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointForce(at=1.0, value=Qd @ force)])
    a = ac.solve_static(straight, ac.Newton(), steps=2)
    with warnings.catch_warnings():  # a turned straight cable about its own axis is no free motion
        warnings.simplefilter("error")
        b = ac.solve_static(rotated, ac.Newton(), steps=2)
    ua, ub = np.array(a.tip()["displacement"]), np.array(b.tip()["displacement"])
    assert np.linalg.norm(ua) > 1e-3  # a real deflection
    np.testing.assert_allclose(ub, Qd @ ua, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name, finest", [("cable", 2e-4), ("cable5", 2e-6)])
def test_curved_cantilever_converges_to_the_exact_curved_rod(name, finest):
    # quarter circle R = 1 clamped at the root, tip force -2 EI / R^2 along x; exact: the Reissner rod by
    # shooting (analytic.solve_rod, 1000 RK4 steps: error far below the finest mesh's)
    R, h, w, E = 1.0, 0.02, 0.02, 1e7
    EI = E * w * h**3 / 12
    force = (-2 * EI / R**2, 0.0)
    rod = Rod.arc(R, math.pi / 2, EA=E * w * h, EI_z=EI)
    exact = solve_rod(rod, force=(*force, 0.0)).positions[-1][:2]
    mat = ac.Material(E=E, nu=0.0, law=ac.Law.PLANE_STRESS, measure="reissner")
    errors = []
    for n in (4, 8, 16):
        beam = ac.Beam(name, None, h, w, n, geometry=Arc(R, math.pi / 2))
        model = ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointForce(at=beam.length, value=force)])
        tip = np.array(ac.solve_static(model, ac.Newton(), steps=4).tip()["position"])
        errors.append(np.linalg.norm(tip - exact) / R)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < finest


@pytest.mark.parametrize("measure", ["green", "reissner"])
def test_spatial_cable_on_a_planar_arc_bends_in_plane_as_the_planar_cable(measure):
    # in-plane bending of a planar curved reference: |k| - |k0| is the signed change while k keeps its sign;
    # the out-of-plane motion, which a cable without torsion cannot resist at first order, held by symmetry
    arc = Arc(1.0, math.pi / 2)
    out = []
    for name, law, force in (
        ("cable", ac.Law.PLANE_STRESS, (-0.5, 0.0)),
        ("cable3d", ac.Law.ISOTROPIC, (-0.5, 0.0, 0.0)),
    ):
        beam = ac.Beam(name, None, 0.02, 0.02, 6, geometry=arc)
        mat = ac.Material(E=1e7, nu=0.0, law=law, measure=measure)
        supports = [ac.Clamp(0.0)] + ([ac.Symmetry()] if name == "cable3d" else [])
        model = ac.Model(beam, mat, supports, [ac.PointForce(at=beam.length, value=force)])
        out.append(np.array(ac.solve_static(model, ac.Newton(), steps=2).tip()["position"])[:2])
    assert np.linalg.norm(out[0] - arc.station(arc.length).position[:2]) > 0.05
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-10)


def test_reference_coordinates_follow_the_arc():
    beam = ac.Beam("ne", None, 0.1, 0.1, 4, geometry=Arc(2.0, math.pi))
    q = beam.reference_coordinates()  # (node, coordinate, xy)
    np.testing.assert_allclose(q[-1, 0], [0.0, 4.0], atol=1e-15)  # half circle: the end at (0, 2R)
    np.testing.assert_allclose(q[-1, 1], [-1.0, 0.0], atol=1e-15)  # tangent turned by pi
    np.testing.assert_allclose(q[-1, 2], [0.0, -1.0], atol=1e-15)  # r_Y- = d2 = e_z x t
    assert beam.length == pytest.approx(2 * math.pi)


def test_curve_through_arc_points_matches_the_arc_reference():
    arc = Arc(1.0, math.pi / 2)
    n = 8
    st = [arc.station(s) for s in np.linspace(0, arc.length, n + 1)]
    curve = Curve([s.position for s in st], [s.tangent for s in st])
    q_arc = ac.Beam("cable", None, 0.01, 0.01, n, geometry=arc).reference_coordinates()
    q_curve = ac.Beam("cable", None, 0.01, 0.01, n, geometry=curve).reference_coordinates()
    np.testing.assert_allclose(q_curve, q_arc, atol=1e-14)


def test_straight_default_geometry_is_the_plain_beam_bit_for_bit():
    a = ac.Model(ac.Beam("ne", 1.0, 0.1, 0.1, 3), ac.plane_stress(1e7, 0.3), [ac.Clamp(0.0)])
    b = ac.Model(ac.Beam("ne", 1.0, 0.1, 0.1, 3, geometry=Straight()), a.material, [ac.Clamp(0.0)])
    assert b.beam.plain
    x = np.linspace(-0.01, 0.02, a.n_free)
    assert np.array_equal(
        np.asarray(a.functions.residual(x, 1.0, a.mat, 0.0, a.p_default)),
        np.asarray(b.functions.residual(x, 1.0, b.mat, 0.0, b.p_default)),
    )


@pytest.mark.parametrize(
    "make, key",
    [
        (lambda: Arc(-1.0, 1.0), "radius"),
        (lambda: Arc(1.0, 7.0), "angle"),
        (lambda: Arc(1.0, 1.0, tangent=(1, 0), normal=(2, 0)), "normal"),
        (lambda: Straight(direction=(0, 0)), "direction"),
        (lambda: Straight(origin="a"), "origin"),
        (lambda: Curve([(0, 0)]), "points"),
        (lambda: ac.Beam("ne", 2.0, 0.1, 0.1, 4, geometry=Arc(1.0, 1.0)), "length"),
        (lambda: ac.Beam("ne", None, 0.1, 0.1, 4, geometry=Arc(1.0, 1.0, normal=(0, 0, 1))), "geometry"),
        (lambda: ac.Beam("ne", None, 0.1, 0.1, 4, geometry="arc"), "geometry"),
        (lambda: ac.Beam("ne", None, 0.1, 0.1, 3, geometry=Curve([(0, 0), (1, 0)])), "n_elements"),
    ],
)
def test_bad_geometry_names_the_key(make, key):
    with pytest.raises(ValueError, match=f"^{key}:"):
        make()


@pytest.mark.parametrize("name, finest", [("ne", 1e-3), ("cable", 2e-7), ("cable5", 1e-10), ("omsh3d", 1e-3)])
def test_mass_and_gravity_integrate_over_the_curved_reference(name, finest):
    # a rigid translation t: t^T M t is the mass of the interpolated reference, gravity's work on it that
    # mass times g . t; it converges to the arc's rho A L: the section elements interpolate r_Y linearly
    # (|r_Y| ~ cos(dtheta / 2) inside an element), an error of order dtheta^2 (4x smaller per halving)
    el = ac.get_element(name)
    rho, g = 2700.0, np.array([0.3, -9.81, 1.2])[: el.dim]
    geometry = Arc(2.0, 2.5) if el.dim == 2 else Arc(2.0, 2.5, tangent=(1, 0, 1), normal=(0, 1, 0))
    errors = []
    for n in (6, 12, 24):
        beam = ac.Beam(name, None, 0.05, 0.04, n, geometry=geometry)
        model = ac.Model(beam, _material(el, density=rho), loads=[ac.Gravity(tuple(g))])
        mass = rho * beam.area * beam.length
        M = np.asarray(model.mass.full())
        f = ac.Gravity(tuple(g)).generalized_force(model.dofs, rho)
        for axis in range(el.dim):
            t = np.zeros(model.dofs.n_dofs)
            for node in range(beam.n_nodes):
                t[model.dofs.index(node, "r", axis)] = 1.0
            m_t = t @ M @ t
            assert f @ t == pytest.approx(m_t * g[axis], rel=1e-12)
        errors.append(abs(m_t / mass - 1))
    assert errors[0] > 3.5 * errors[1] > 3.5**2 * errors[2]
    assert errors[2] < finest


@pytest.mark.slow
def test_curved_shear_deformable_cantilever_converges_to_the_shear_deformable_rod():
    # the continuum kernel on a curved reference: NE against the extensible, shear-deformable rod
    # (GA = k_s G A with k_s = 5/6, nu = 0); thin curved elements lock (membrane and shear), so the error
    # falls fast only once the mesh resolves them
    R, h, w, E = 1.0, 0.02, 0.02, 1e7
    EI = E * w * h**3 / 12
    force = (-2 * EI / R**2, 0.0)
    rod = Rod.arc(R, math.pi / 2, EA=E * w * h, EI_z=EI, GA=E / 2 * w * h * 5 / 6)
    exact = solve_rod(rod, force=(*force, 0.0)).positions[-1][:2]
    errors = []
    for n in (16, 32, 64):
        beam = ac.Beam("ne", None, h, w, n, geometry=Arc(R, math.pi / 2))
        mat = ac.plane_stress(E, 0.0, shear_factor=5 / 6)
        model = ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointForce(at=beam.length, value=force)])
        tip = np.array(ac.solve_static(model, ac.Newton(), steps=4).tip()["position"])
        errors.append(np.linalg.norm(tip - exact) / R)
    assert errors[0] > 10 * errors[1] > 100 * errors[2]
    assert errors[2] < 5e-4


@pytest.mark.parametrize("name, moment", [("omsh3d", (0.3, -0.5, 0.4)), ("cable3d", (0.0, 0.0, 0.4))])
def test_point_moment_on_a_turned_spatial_beam_is_the_x_beam_turned(name, moment):
    # the rotation formulation is taken in the reference section frame at the point: the turned problem
    # (beam, moment) is the X beam's turned; before, the global planes mixed the components (8 % off)
    Q = _rotation((1, -2, 0.5), 1.1)
    mat, M = ac.isotropic(1e7, 0.3), 1e-2 * np.array(moment)
    straight = ac.Model(ac.Beam(name, 1.0, 0.02, 0.02, 4), mat, [ac.Clamp(0.0)], [ac.PointMoment(1.0, tuple(M))])
    beam = ac.Beam(name, 1.0, 0.02, 0.02, 4, geometry=Straight(direction=Q[:, 0], normal=Q[:, 1]))
    turned = ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointMoment(1.0, tuple(Q @ M))])
    ua = np.array(ac.solve_static(straight, ac.Newton()).tip()["displacement"])
    ub = np.array(ac.solve_static(turned, ac.Newton()).tip()["displacement"])
    assert np.linalg.norm(ua) > 1e-3
    np.testing.assert_allclose(ub, Q @ ua, rtol=0, atol=1e-12)
