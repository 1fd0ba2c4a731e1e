"""Follower forces: the load stiffness in the tangent, the cantilever under a force that stays normal to its
tip against an independent shooting reference, continuation, the section frame, and the scene kind."""

import math
from functools import cache

import casadi as ca
import numpy as np
import pytest
from models import cable_cantilever

import ancf_casadi as ac
from ancf_casadi.app.scene import SceneError, scene_from_dict
from ancf_casadi.model.frames import section_rotation

# A stocky cantilever (h / L = 0.1: axial strain ~1e-3, so the rod's extensibility shows) with the rod's clamp
# (position and direction; the stretch r_X.x and, for cable5, r_XX free), Reissner measure.
L, H, W, E = 1.0, 0.1, 0.1, 1.0e6
EA, EI = E * H * W, E * W * H**3 / 12


def cantilever(alpha: float, kind=ac.FollowerForce, element: str = "cable5", n: int = 8) -> ac.Model:
    """The cantilever under a tip force ``(0, -alpha EI / L^2)`` (in the reference: normal to the axis)."""
    return ac.Model(
        ac.Beam(element, L, H, W, n),
        ac.Material("plane_stress", E, 0.0, measure="reissner"),
        [ac.Clamp(0.0, "paper", free=("r_X.x",))],
        [kind(L, (0.0, -alpha * EI / L**2))],
    )


# ---- the independent reference: the extensible shear-rigid (Kirchhoff) rod by shooting ------------------
# Clamped at the origin along +X, X the reference arc length: n constant (no distributed load) and equal to
# the tip force, which the follower turns with the tip: n = P (sin theta_L, -cos theta_L) for the reference
# value (0, -P).  r' = (1 + n1 / EA) (cos theta, sin theta), n1 = n . (cos theta, sin theta) (axial force
# EA (|r'| - 1)), theta' = m / EI (the curvature per reference length), m' = -(r' x n)_z.  Unknowns: the root
# moment m(0) and the tip angle theta_L; conditions m(L) = 0 and theta(L) = theta_L.  Classical RK4 with
# 2000 steps (error O((kappa L / 2000)^4) ~ 1e-12 for kappa L ~ 2.5), Newton (casadi AD) to 1e-14, the load
# applied in ten increments.
STEPS = 2000


@cache
def _shooting() -> ca.Function:
    s, p = ca.SX.sym("s", 4), ca.SX.sym("p", 2)  # state (x, y, theta, m); p = (P, theta_L)
    n = ca.vertcat(p[0] * ca.sin(p[1]), -p[0] * ca.cos(p[1]))

    def rhs(u):
        c, sn = ca.cos(u[2]), ca.sin(u[2])
        stretch = 1 + (n[0] * c + n[1] * sn) / EA
        dx, dy = stretch * c, stretch * sn
        return ca.vertcat(dx, dy, u[3] / EI, -(dx * n[1] - dy * n[0]))

    h = L / STEPS
    k1 = rhs(s)
    k2 = rhs(s + h / 2 * k1)
    k3 = rhs(s + h / 2 * k2)
    k4 = rhs(s + h * k3)
    step = ca.Function("rk4", [s, p], [s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    tip = step.mapaccum(STEPS)
    z, P = ca.MX.sym("z", 2), ca.MX.sym("P")  # z = (m(0), theta_L)
    end = ca.Function("end", [z, P], [tip(ca.vertcat(0, 0, 0, z[0]), ca.repmat(ca.vertcat(P, z[1]), 1, STEPS))[:, -1]])
    e = end(z, P)
    rf = ca.rootfinder("rf", "newton", ca.Function("g", [z, P], [ca.vertcat(e[3], e[2] - z[1])]), {"abstol": 1e-14})
    root = rf(z, P)
    return ca.Function("follower_rod", [z, P], [root, end(root, P)])


def rod_tip(alpha: float) -> tuple[np.ndarray, float]:
    """(tip displacement (ux, uy), tip angle) of the rod under the follower force P = alpha EI / L^2."""
    z = ca.DM.zeros(2)
    for k in range(1, 11):
        z, end = _shooting()(z, alpha * EI / L**2 * k / 10)
    end = np.asarray(end).ravel()
    return np.array([end[0] - L, end[1]]), float(end[2])


def ancf_tip(model: ac.Model, steps: int = 10) -> tuple[np.ndarray, float]:
    sol = ac.solve_static(model, ac.Newton(), steps=steps)
    return np.array(sol.tip()["displacement"]), model.rotation(model.full(sol.x), L)


# ---- the load stiffness ----------------------------------------------------------------------------------


def _fd_check(model: ac.Model, x: np.ndarray, h: float = 1e-6):
    """(K, central differences of R, K_load, their differences): at lam = 1 and, for the load part alone,
    K(lam = 1) - K(lam = 0) against the differences of R(lam = 1) - R(lam = 0)."""
    f, mat, p = model.functions, model.mat, model.p_default
    K = np.array(ca.densify(f.tangent(x, 1.0, mat, 0.0, p)))
    K_load = K - np.array(ca.densify(f.tangent(x, 0.0, mat, 0.0, p)))
    fd, fd_load = np.zeros_like(K), np.zeros_like(K)
    scale = model.x_scale
    for j in range(x.size):
        dx = np.zeros(x.size)
        dx[j] = h * scale[j]
        r = [np.asarray(f.residual(x + s * dx, lam, mat, 0.0, p)).ravel() for s in (1, -1) for lam in (1.0, 0.0)]
        fd[:, j] = (r[0] - r[2]) / (2 * dx[j])
        fd_load[:, j] = ((r[0] - r[1]) - (r[2] - r[3])) / (2 * dx[j])
    return K, fd, K_load, fd_load


@pytest.mark.parametrize("element", ["cable5", "ne", "ne3d"])
def test_tangent_is_the_derivative_of_the_residual_with_the_load_stiffness(element):
    """Central differences (step 1e-6 of each coordinate's scale: truncation ~1e-12 relative, round-off
    ~eps |R| / h ~ 1e-10 of the largest entry) against the AD tangent, in a deformed state (the equilibrium
    under the follower load, perturbed).  The load stiffness alone (K(1) - K(0)) is compared too: it is
    non-symmetric (no potential) and large enough that a tangent without it fails the full check."""
    dim = ac.get_element(element).dim
    value = (0.0, -3.0 * EI / L**2, 0.0)[:dim]
    law = "plane_stress" if dim == 2 else "isotropic"
    model = ac.Model(
        ac.Beam(element, L, H, W, 2),
        ac.Material(law, E, 0.3 if element != "cable5" else 0.0),
        [ac.Clamp(0.0)],
        [ac.FollowerForce(L, value)],
        threads=1,
    )
    x = ac.solve_static(model, ac.Newton(), steps=5).x
    x = x + 1e-3 * np.random.default_rng(1).standard_normal(x.size) * model.x_scale
    K, fd, K_load, fd_load = _fd_check(model, x)
    tol = 1e-7 * np.abs(K).max()
    np.testing.assert_allclose(K, fd, rtol=0, atol=tol)
    np.testing.assert_allclose(K_load, fd_load, rtol=0, atol=1e-6 * np.abs(K_load).max())
    assert np.abs(K_load).max() > 100 * tol  # a tangent without it would miss the first check by 100x
    assert np.abs(K_load - K_load.T).max() > 0.1 * np.abs(K_load).max()


# ---- the cantilever under a force normal to its tip --------------------------------------------------------


@pytest.mark.parametrize("alpha", [1.0, 5.0])
def test_cantilever_follower_force_matches_the_shooting_reference(alpha):
    """cable5, 8 elements, Newton to 1e-10: the tip within 1e-6 relative of the rod (measured at alpha = 5:
    1.6e-4, 9.4e-7, 2.4e-9 at 2, 4, 8 elements; the shooting reference itself is good to ~1e-12)."""
    ref, ref_angle = rod_tip(alpha)
    u, angle = ancf_tip(cantilever(alpha))
    assert np.linalg.norm(u - ref) / np.linalg.norm(ref) < 1e-6
    assert angle == pytest.approx(ref_angle, rel=1e-6)


def test_shooting_reference_small_load_is_linear_theory():
    """The reference itself: at alpha = 1e-6 the follower is a dead load up to O(alpha^2), so the tip deflects
    by P L^3 / 3EI and turns by -P L^2 / 2EI (Euler-Bernoulli; the force is normal to the axis, no stretch)."""
    u, angle = rod_tip(1e-6)
    assert u[1] == pytest.approx(-1e-6 * L / 3, rel=1e-6)
    assert angle == pytest.approx(-1e-6 / 2, rel=1e-6)


def test_follower_turns_the_tip_past_a_right_angle():
    """A dead load only turns the tip towards -pi/2 (the force direction); the follower force at
    P L^2 / EI = 5 turns it to -2.10 rad (the shooting reference), beyond -pi/2."""
    _, dead = ancf_tip(cantilever(5.0, ac.PointForce))
    _, follower = ancf_tip(cantilever(5.0))
    assert -math.pi / 2 < dead < -1.0
    assert follower < -math.pi / 2 - 0.4
    assert follower == pytest.approx(rod_tip(5.0)[1], rel=1e-6)


# ---- continuation ------------------------------------------------------------------------------------------


def test_arc_length_and_load_control_agree_on_the_path():
    """Both reach the same state at lam = 1 (Newton to 1e-9 on the scaled residual: agreement ~1e-9), and
    every arc-length point is the load-controlled equilibrium at its own load factor."""
    model = cantilever(5.0, n=4)
    arc = ac.continue_path(model, ac.ArcLength(ds=0.2), lam_end=1.0)
    load = ac.continue_path(model, ac.LoadControl(steps=10), lam_end=1.0)
    assert arc.status is ac.Status.CONVERGED and load.status is ac.Status.CONVERGED
    assert arc.lams[-1] == pytest.approx(1.0, abs=1e-12) and len(arc.points) >= 4
    scale = model.x_scale
    np.testing.assert_allclose(arc.points[-1].x / scale, load.points[-1].x / scale, rtol=0, atol=1e-7)
    for pt in arc.points[1:-1]:
        sol = ac.solve_static(model, ac.Newton(), lam=pt.lam, steps=4)
        np.testing.assert_allclose(pt.x / scale, sol.x / scale, rtol=0, atol=1e-7)
    tip_angle = [model.rotation(model.full(pt.x), L) for pt in arc.points]
    assert np.all(np.diff(tip_angle) < 0)  # the tip turns on monotonically, past -pi/2
    assert tip_angle[-1] < -math.pi / 2


# ---- the section frame ---------------------------------------------------------------------------------------


def _rotated_reference(model: ac.Model, Q: np.ndarray) -> np.ndarray:
    """The reference turned rigidly by Q (positions and every gradient are vectors)."""
    dim = model.beam.dim
    return (model.q_ref.reshape(-1, dim) @ Q.T).ravel()


@pytest.mark.parametrize("element", ["cable5", "ne", "ne3d", "shen"])
def test_section_rotation_of_a_rigid_rotation_is_that_rotation(element):
    """Frame check: turning the whole beam by Q turns every section by Q, so the follower force is Q value."""
    dim = ac.get_element(element).dim
    if dim == 2:
        c, s = math.cos(2.5), math.sin(2.5)
        Q = np.array([[c, -s], [s, c]])
    else:
        k = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
        Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        Q = np.eye(3) + math.sin(2.0) * Kx + (1 - math.cos(2.0)) * Kx @ Kx
    law = "plane_stress" if dim == 2 else "isotropic"
    model = ac.Model(ac.Beam(element, L, H, W, 3), ac.Material(law, E, 0.3), [ac.Clamp(0.0)], [])
    R = np.array(section_rotation(model.dofs, _rotated_reference(model, Q), 0.8))
    np.testing.assert_allclose(R, Q, atol=1e-14)


def test_spatial_cable_is_refused_and_input_is_validated():
    beam = ac.Beam("cable3d", L, H, W, 2)
    with pytest.raises(ValueError, match="^kind: element 'cable3d' has no section frame"):
        ac.Model(beam, ac.Material("isotropic", E, 0.3), [ac.Clamp(0.0)], [ac.FollowerForce(L, (0.0, -1.0, 0.0))])
    with pytest.raises(ValueError, match="^value: needs 2 components"):
        cantilever(1.0, lambda at, v: ac.FollowerForce(at, (0.0, -1.0, 0.0)))
    with pytest.raises(ValueError, match="^at: "):
        cantilever(1.0, lambda at, v: ac.FollowerForce(2.0, v))
    with pytest.raises(ValueError, match="^value: give either value or history"):
        ac.FollowerForce(L)
    assert not ac.FollowerForce(L, (0.0, -1.0)).conservative


def test_ipopt_refuses_a_follower_force():
    with pytest.raises(ValueError, match="^loads: a non-conservative load"):
        ac.solve_static(cantilever(1.0), ac.Ipopt())


def test_follower_history_and_parameter_scale_the_force():
    """A history (t, value) and a parameter multiply the same graph: at t = 1 of a ramp 0 -> (0, -P) over
    [0, 2] the generalised force is half that of the value, and the parameter p = 3 triples it."""
    P = EI / L**2
    hist = ac.FollowerForce(L, history=[(0.0, (0.0, 0.0)), (2.0, (0.0, -P))], param="s")
    beam, mat = ac.Beam("cable5", L, H, W, 2), ac.Material("plane_stress", E, 0.0)
    m_hist = ac.Model(beam, mat, [ac.Clamp(0.0)], [hist])
    m_val = ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.FollowerForce(L, (0.0, -P))])
    x = 0.05 * np.random.default_rng(2).standard_normal(m_val.n_free) * m_val.x_scale
    r = [
        np.asarray(m.functions.residual(x, lam, m.mat, t, p)).ravel()
        for m, t, p in ((m_hist, 1.0, [3.0]), (m_val, 0.0, []))
        for lam in (1.0, 0.0)
    ]
    np.testing.assert_allclose(r[0] - r[1], 1.5 * (r[2] - r[3]), rtol=1e-12, atol=1e-12 * P)
    assert np.abs(r[2] - r[3]).max() > 0.1 * P


# ---- scenes ----------------------------------------------------------------------------------------------------


def _scene(**analysis) -> dict:
    return {
        "beam": {"element": "cable5", "length": L, "height": H, "width": W, "elements": 4},
        "material": {"law": "plane_stress", "E": E, "nu": 0.0},
        "constraint": [{"kind": "clamp", "at": 0.0, "preset": "paper", "free": ["r_X.x"]}],
        "load": [{"kind": "follower", "at": L, "value": [0.0, -5.0 * EI / L**2]}],
        "analysis": {"kind": "static", **analysis},
    }


def test_scene_follower_solves_with_newton():
    """The scene builds the model of the API (the default strain measure) and solves it with Newton: the
    same tip to the solver tolerance (1e-10 on the residual, ~1e-12 m here)."""
    scene = scene_from_dict(_scene(solver="newton", steps=10))
    assert isinstance(scene.model.loads[0], ac.FollowerForce)
    sol = ac.solve_static(scene.model, scene.analysis.solver, steps=scene.analysis.steps)
    api = ac.Model(
        ac.Beam("cable5", L, H, W, 4),
        ac.Material("plane_stress", E, 0.0),
        [ac.Clamp(0.0, "paper", free=("r_X.x",))],
        [ac.FollowerForce(L, (0.0, -5.0 * EI / L**2))],
    )
    ref = ac.solve_static(api, ac.Newton(), steps=10)
    np.testing.assert_allclose(sol.tip()["displacement"], ref.tip()["displacement"], rtol=0, atol=1e-10)
    assert scene.model.rotation(scene.model.full(sol.x), L) < -math.pi / 2


def test_scene_follower_with_ipopt_is_one_line_naming_the_load():
    with pytest.raises(SceneError, match=r"^load\[0\]\.kind: 'follower' is not conservative") as exc:
        scene_from_dict(_scene())
    assert "\n" not in str(exc.value) and "newton" in str(exc.value)
    with pytest.raises(SceneError, match=r"^load\[0\]\.kind: 'follower' is not conservative"):
        scene_from_dict(_scene(kind="path", method="load", solver="ipopt"))


def test_scene_refuses_a_follower_preload():
    """Preloads are solved by IPOPT: refused before any graph is built, not a traceback at run time."""
    data = _scene(solver="newton")
    data["preload"] = data.pop("load")
    with pytest.raises(SceneError, match=r"^preload\[0\]\.kind: 'follower' is not conservative; preloads"):
        scene_from_dict(data)


def test_scene_follower_on_the_spatial_cable_names_the_load():
    data = _scene(solver="newton")
    data["beam"]["element"] = "cable3d"
    data["material"]["law"] = "isotropic"
    data["load"][0]["value"] = [0.0, -1.0, 0.0]
    with pytest.raises(SceneError, match=r"^load\[0\]\.kind: element 'cable3d' has no section frame"):
        scene_from_dict(data)


# ---- dynamics ----------------------------------------------------------------------------------------------


def test_damped_ramp_settles_on_the_static_follower_solution():
    """A follower tip force ramped over 0.5 s with near-critical mass damping (omega_1 = 10.3 rad/s, modes
    decaying as exp(-10 t)): after 2.5 s the tip is at the static follower equilibrium (Newton, same mesh) to
    1e-6 of the deflection (measured 6e-12 m), and away from the dead-load one by far more."""
    from ancf_casadi.solvers.dynamics import GeneralizedAlpha, Rayleigh, simulate

    P = 20.0
    dyn = cable_cantilever(ac.FollowerForce(1.0, history=[[0.0, [0.0, 0.0]], [0.5, [0.0, -P]]]))
    tr = simulate(dyn, GeneralizedAlpha(0.8), t_end=2.5, dt=5e-3, damping=Rayleigh(mass=20.0), progress=False)
    assert tr.ok
    follower = ac.solve_static(cable_cantilever(ac.FollowerForce(1.0, (0.0, -P))), ac.Newton(), steps=5)
    dead = ac.solve_static(cable_cantilever(ac.PointForce(1.0, (0.0, -P))), ac.Newton(), steps=5)
    tip = tr.point_history()[-1]
    scale = abs(follower.tip()["displacement"][1])
    np.testing.assert_allclose(tip, follower.tip()["position"], rtol=0, atol=1e-6 * scale)
    assert np.linalg.norm(tip - np.asarray(dead.tip()["position"])) > 1e-2 * scale
