"""Several members in one model (ancf_casadi.model.structure): rigid joints equal one beam, an L-frame against
linear frame theory, a hinge transmits no moment, and the validation of members and joints."""

import math

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.kernels.shapes import shape_derivative
from ancf_casadi.model.geometry import Arc, Straight
from ancf_casadi.model.structure import Joint, Member, Structure

E, H, W = 1e7, 0.02, 0.02
EI, EA = E * W * H**3 / 12, E * W * H


def _material(el):
    return ac.plane_stress(E, 0.3) if el.dim == 2 else ac.isotropic(E, 0.3)


@pytest.mark.parametrize("name", ["ne", "cable", "cable5", "omsh3d", pytest.param("shen", marks=pytest.mark.slow)])
def test_two_collinear_members_joined_rigidly_equal_one_beam(name):
    el = ac.get_element(name)
    mat, force = _material(el), np.array([0.0, -20.0, 10.0])[: el.dim]
    one = ac.Model(ac.Beam(name, 1.0, H, W, 6), mat, [ac.Clamp(0.0)], [ac.PointForce(at=1.0, value=force)])
    a = ac.Member("a", ac.Beam(name, 0.5, H, W, 3))
    b = ac.Member("b", ac.Beam(name, 0.5, H, W, 3, geometry=Straight(origin=(0.5, 0.0))))
    two = ac.Model(
        Structure((a, b), (Joint("rigid", "a", "b"),)),
        mat,
        [ac.Clamp(0.0, member="a")],
        [ac.PointForce(at=0.5, value=force, member="b")],
    )
    assert two.n_free == one.n_free  # the joint leaves exactly one beam's unknowns
    sa = ac.solve_static(one, ac.Newton(), steps=2)
    sb = ac.solve_static(two, ac.Newton(), steps=2)
    tip_one, tip_two = one.point(sa.q, 1.0)[0], two.point(sb.q, 0.5, member="b")[0]
    assert np.linalg.norm(tip_one - one.point(one.q_ref, 1.0)[0]) > 0.1  # a large deflection
    np.testing.assert_allclose(tip_two, tip_one, rtol=0, atol=1e-12)


def _l_frame(name: str, kind: str = "rigid", n: int = 2):
    L = 1.0
    up = ac.Member("column", ac.Beam(name, L, H, W, n, geometry=Straight(direction=(0.0, 1.0))))
    across = ac.Member("beam", ac.Beam(name, L, H, W, n, geometry=Straight(origin=(0.0, L))))
    return Structure((up, across), (Joint(kind, "column", "beam"),)), L


@pytest.mark.parametrize("name", ["cable", "ne", "omsh3d"])
def test_l_frame_corner_and_tip_match_linear_frame_theory(name):
    # column along +Y clamped at the base, beam along +X from its top, tip load -P along y; linear theory
    # (Euler–Bernoulli, axial strain of the column): corner moves by u = P L^3 / (2 EI) along x and
    # -P L / EA along y; tip deflection v = -(P L^3 / (3 EI) + P L^3 / EI) - P L / EA.  The load is small
    # (v / L ~ 1e-5), so the geometric nonlinearity is ~1e-5 of v; shear of the shear-deformable
    # elements adds ~ (E/G) (h/L)^2 ~ 1e-3 of v.
    el = ac.get_element(name)
    structure, L = _l_frame(name, n=4)
    P = 1e-5 * EI / L**2
    force = np.array([0.0, -P, 0.0])[: el.dim]
    mat = ac.Material(E=E, nu=0.0, law=ac.Law.PLANE_STRESS if el.dim == 2 else ac.Law.ISOTROPIC)
    model = ac.Model(
        structure, mat, [ac.Clamp(0.0, member="column")], [ac.PointForce(at=L, value=force, member="beam")]
    )
    sol = ac.solve_static(model, ac.Newton())
    corner = model.point(sol.q, L, member="column")[0] - model.point(model.q_ref, L, member="column")[0]
    tip = model.point(sol.q, L, member="beam")[0] - model.point(model.q_ref, L, member="beam")[0]
    u_corner, v_tip = P * L**3 / (2 * EI), -(4 * P * L**3 / (3 * EI)) - P * L / EA
    tol = 5e-3 if el.has_section else 1e-4  # 4 shear-deformable elements of h / L = 0.02 lock by ~0.3 %
    assert corner[0] == pytest.approx(u_corner, rel=tol)
    assert tip[0] == pytest.approx(u_corner, rel=tol)
    assert tip[1] == pytest.approx(v_tip, rel=tol)


def _curvature(model, q, x, member):
    dofs = model.dofs.member(member)
    beam = dofs.beam
    e, xi = beam.locate(x)
    qe = np.asarray(q)[dofs.element_dofs()[e]].reshape(-1, beam.dim)
    d1 = np.asarray(shape_derivative(beam.element, (1, 0, 0))(xi, 0, 0, beam.geom)).ravel() @ qe
    d2 = np.asarray(shape_derivative(beam.element, (2, 0, 0))(xi, 0, 0, beam.geom)).ravel() @ qe
    return (d1[0] * d2[1] - d1[1] * d2[0]) / np.linalg.norm(d1) ** 3


@pytest.mark.parametrize("kind", ["hinge", "rigid"])
def test_a_hinge_transmits_no_moment(kind):
    # cantilever a (clamped at 0) joined at X = L to b, b pinned at its far end, load at the middle of b:
    # with a hinge the moment at the joint vanishes on both sides; the rigid joint carries one.  A small load
    # (deflection ~1e-5 L): the cubic cable is nodally exact in the linear range, the geometric
    # nonlinearity leaves ~1e-5 of the peak curvature at the hinge
    L = 1.0
    a = ac.Member("a", ac.Beam("cable", L, H, W, 4))
    b = ac.Member("b", ac.Beam("cable", L, H, W, 4, geometry=Straight(origin=(L, 0.0))))
    model = ac.Model(
        Structure((a, b), (Joint(kind, "a", "b"),)),
        ac.plane_stress(E, 0.0),
        [ac.Clamp(0.0, member="a"), ac.Pin(L, member="b")],
        [ac.PointForce(at=L / 2, value=(0.0, -1e-4 * EI / L**2), member="b")],
    )
    sol = ac.solve_static(model, ac.Newton())
    k_peak = abs(_curvature(model, sol.q, 0.0, "a"))
    k_a, k_b = abs(_curvature(model, sol.q, L, "a")), abs(_curvature(model, sol.q, 0.0, "b"))
    assert k_peak > 1e-5 / L
    if kind == "hinge":
        assert max(k_a, k_b) < 1e-3 * k_peak
        # the rotation jumps at the hinge
        assert abs(model.rotation(sol.q, L, "a") - model.rotation(sol.q, 0.0, "b")) > 1e-6
    else:
        assert min(k_a, k_b) > 0.05 * k_peak


def test_rigid_corner_keeps_the_angle_and_a_ring_of_members_has_no_rigid_energy():
    structure, L = _l_frame("cable")  # a cable's section is its tangent
    model = ac.Model(
        structure,
        ac.plane_stress(E, 0.3),
        [ac.Clamp(0.0, member="column")],
        [ac.PointForce(at=L, value=(0.0, -0.5 * EI / L**2), member="beam")],
    )
    sol = ac.solve_static(model, ac.Newton(), steps=2)
    turn = model.rotation(sol.q, 0.0, "beam") - model.rotation(sol.q, L, "column")
    assert turn == pytest.approx(-math.pi / 2, abs=1e-9)  # the corner stays a right angle
    # two half rings joined rigidly at both ends (a loop of joints onto member 'a')
    top = ac.Member("top", ac.Beam("ne", None, H, W, 4, geometry=Arc(1.0, math.pi)))
    bottom = ac.Member(
        "bottom",
        ac.Beam(
            "ne", None, H, W, 4, geometry=Arc(1.0, math.pi, origin=(0.0, 2.0), tangent=(-1.0, 0.0), normal=(0.0, -1.0))
        ),
    )
    ring = ac.Model(
        Structure((top, bottom), (Joint("rigid", "top", "bottom"), Joint("rigid", "top", "bottom", "start", "end"))),
        ac.plane_stress(E, 0.3),
    )
    f = ring.functions
    x = np.zeros(ring.n_free)
    x[::2] = 0.3  # not a rigid motion in general: the energy is positive
    assert float(f.strain_energy(x, 1.0, ring.mat, 0.0, ring.p_default)) > 0
    q0 = ring.q_ref.reshape(-1, 4, 2)
    c, s = math.cos(0.4), math.sin(0.4)
    q = np.einsum("ij,nkj->nki", np.array([[c, -s], [s, c]]), q0)
    x = (q.ravel() - ring.q_ref)[ring.free]
    assert abs(float(f.strain_energy(x, 1.0, ring.mat, 0.0, ring.p_default))) < 1e-20
    assert np.allclose(ring.full(x), q.ravel(), atol=1e-14)  # the joints carry the motion onto 'bottom'


@pytest.mark.parametrize(
    "make, key",
    [
        (lambda: Structure(()), "members"),
        (lambda: Structure((Member("a", ac.Beam("ne", 1, H, W, 2)), Member("a", ac.Beam("ne", 1, H, W, 2)))), "name"),
        (
            lambda: Structure((Member("a", ac.Beam("ne", 1, H, W, 2)), Member("b", ac.Beam("cable", 1, H, W, 2)))),
            "element",
        ),
        (lambda: Joint("weld", "a", "b"), "kind"),
        (lambda: Joint("rigid", "a", "a"), "b"),
        (lambda: Structure((Member("a", ac.Beam("ne", 1, H, W, 2)),), (Joint("rigid", "a", "c"),)), "b"),
        (
            lambda: Structure(
                (Member("a", ac.Beam("ne", 1, H, W, 2)), Member("b", ac.Beam("ne", 1, H, W, 2))),
                (Joint("rigid", "a", "b"),),
            ),
            "at_b",
        ),
        (lambda: Member("", ac.Beam("ne", 1, H, W, 2)), "name"),
        (lambda: _clamped_structure(member="c"), "member"),
        (lambda: _clamped_structure(member=None), "member"),
        (lambda: _clamped_structure(member="beam", at=0.0), "member"),
    ],
)
def test_bad_members_and_joints_name_the_key(make, key):
    with pytest.raises(ValueError, match=f"^{key}:"):
        make()


def _clamped_structure(member, at=0.0):
    structure, _ = _l_frame("ne")
    return ac.Model(structure, ac.plane_stress(E, 0.3), [ac.Clamp(at, member=member)])


def test_a_frame_turned_in_space_is_the_frame_turned():
    # the L-frame of omsh3d in the X-Y plane and the same frame turned by a rotation Q: the joint's map
    # J0_a^-1 J0_b is then a general 3D rotation; tip displacements must be Q times the planar frame's
    k = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    Q = np.eye(3) + math.sin(1.1) * K + (1 - math.cos(1.1)) * K @ K
    force = np.array([0.0, -0.2 * EI, 0.1 * EI])

    def frame(R):
        up = ac.Member("column", ac.Beam("omsh3d", 1.0, H, W, 3, geometry=Straight(direction=R[:, 1], normal=-R[:, 0])))
        across = ac.Member(
            "beam",
            ac.Beam("omsh3d", 1.0, H, W, 3, geometry=Straight(origin=R[:, 1], direction=R[:, 0], normal=R[:, 1])),
        )
        structure = Structure((up, across), (Joint("rigid", "column", "beam"),))
        loads = [ac.PointForce(at=1.0, value=tuple(R @ force), member="beam")]
        model = ac.Model(structure, ac.isotropic(E, 0.3), [ac.Clamp(0.0, member="column")], loads)
        sol = ac.solve_static(model, ac.Newton(), steps=2)
        return np.array(sol.tip("beam")["displacement"])

    flat, turned = frame(np.eye(3)), frame(Q)
    assert np.linalg.norm(flat) > 0.05
    np.testing.assert_allclose(turned, Q @ flat, rtol=0, atol=1e-11)
