"""The structure references of ``ancf_casadi.analytic`` (Lee's frame, the 215-degree arch, the 45-degree bend,
and the planar rod chains they are built of) against closed forms, linear frame theory and published numbers.

Tolerances: RK4 with 200-400 steps integrates these rods to about 1e-7 relative (the limit loads at 200 and
400 steps agree to 1.4e-7, see ``test_limit_points_are_converged_in_the_steps``); the shooting Newton and the
limit-point refinement stop at 1e-12.  Published numbers are compared within the digits they are quoted to.
"""

import math

import numpy as np
import pytest

from ancf_casadi import analytic as an
from ancf_casadi.analytic import structures as st
from ancf_casadi.analytic.arclength import PathOptions, solve_point

FAST_LEE = PathOptions(ds=0.1, ds_max=1.0, lam_min=-12.0, lam_max=20.0)
# Lee's frame, limit points of the rod variants (``st.lee_frame_chain``), 400 RK4 steps, as in studies/data
CONTINUUM_LIMITS = (18.6038, -9.3028)
EFFECTS = {
    "inextensible": ({"inextensible": True}, (18.5587, -9.4213)),
    "shear": ({"shear": True}, (18.5445, -9.3925)),
    "rigid_block": ({"corner": "rigid_block"}, (18.6714, -9.2922)),
    "load_on_top": ({"load_on_top": True}, (18.5047, -9.4453)),
}
FAST_ARCH = PathOptions(ds=0.1, ds_max=1.0, lam_min=-30.0, lam_max=30.0)


@pytest.fixture(scope="module")
def lee_dead():
    return st.lee_frame_path(steps=200, options=FAST_LEE)


def _small_load_displacement(chain: an.PlanarChain, junction: int, lam: float) -> np.ndarray:
    g = an.chain_graphs(chain)
    y = solve_point(g.residual, [0.0, 0.0, 0.0, lam])
    ref = chain.reference()[0][junction + 1]
    return np.asarray(g.shape(y))[:2, g.junction_stations[junction]] - ref


# ---- the chain machinery against closed forms (linear theory; the nonlinear correction is O(lam) ~ 1e-6) -----


@pytest.mark.parametrize(("support", "factor"), [("hinge", 1 / 48), ("clamp", 1 / 192)])
def test_straight_beam_between_two_supports(support, factor):
    """Central load P on a beam hinged (clamped) at both ends: deflection P L^3 / 48 EI (P L^3 / 192 EI)."""
    L, EI = 2.0, 3.0
    seg = an.Rod(L / 2, EA=1e9, EI_z=EI)
    chain = an.PlanarChain((seg, seg), (an.Junction(load=(0.0, -1.0)),), support, support, L, EI, steps=200)
    lam = 1e-6  # P = lam EI / L^2
    d = _small_load_displacement(chain, 0, lam)
    assert d[1] == pytest.approx(-factor * lam * EI / L**2 * L**3 / EI, rel=1e-5)


def _frame_element(x0, x1, EA, EI):
    """Linear Euler-Bernoulli frame element (axial + cubic bending, exact for end loads) in global axes."""
    d = np.asarray(x1) - np.asarray(x0)
    le = float(np.linalg.norm(d))
    c, s = d / le
    a, b = EA / le, EI / le**3
    k = np.array(
        [
            [a, 0, 0, -a, 0, 0],
            [0, 12 * b, 6 * b * le, 0, -12 * b, 6 * b * le],
            [0, 6 * b * le, 4 * b * le**2, 0, -6 * b * le, 2 * b * le**2],
            [-a, 0, 0, a, 0, 0],
            [0, -12 * b, -6 * b * le, 0, 12 * b, -6 * b * le],
            [0, 6 * b * le, 2 * b * le**2, 0, -6 * b * le, 4 * b * le**2],
        ]
    )
    t = np.zeros((6, 6))
    rot = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    t[:3, :3] = t[3:, 3:] = rot
    return t.T @ k @ t


def test_lee_frame_small_load_is_linear_frame_theory():
    """Slope of the path at zero load against an independent linear frame analysis (direct stiffness with three
    exact frame elements: column, beam to the load, rest of the beam; hinges at both supports)."""
    L, EA, EI = st.LEE_LENGTH, st.LEE_E * st.LEE_AREA, st.LEE_E * st.LEE_INERTIA
    nodes = [(0.0, 0.0), (0.0, L), (L / 5, L), (L, L)]
    K = np.zeros((12, 12))
    for i in range(3):
        idx = list(range(3 * i, 3 * i + 6))
        K[np.ix_(idx, idx)] += _frame_element(nodes[i], nodes[i + 1], EA, EI)
    lam = 1e-5
    f = np.zeros(12)
    f[7] = -lam * EI / L**2
    free = [2, 3, 4, 5, 6, 7, 8, 11]  # pinned: A and B keep their positions, all rotations free
    u = np.zeros(12)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    d = _small_load_displacement(st.lee_frame_chain(steps=200), 1, lam)
    assert d[1] == pytest.approx(u[7], rel=1e-5)
    # u is the column's shortening, 4e-4 of v: round-off in the positions (L = 120) limits it to about 1e-3
    assert d[0] == pytest.approx(u[6], rel=3e-3)


def test_lee_frame_limit_points_against_table_11(lee_dead):
    """Leahu-Aluas & Abed-Meraim (2011), Table 11: 18.59 and -9.51.  The extensible rod gives 18.557 and
    -9.414 (the inextensible rod 18.559 and -9.421): the first within 0.2 %, the second 1.0 % short of the
    published value (their reference is not a rod model), so 0.3 % and 1.1 %."""
    first, second = lee_dead.limits[:, 0]
    assert first == pytest.approx(st.LEE_TABLE11_LIMITS[0], rel=3e-3)
    assert second == pytest.approx(st.LEE_TABLE11_LIMITS[1], rel=1.1e-2)
    assert first == pytest.approx(18.5567, abs=1e-4)  # this reference, as recorded in studies/data
    assert second == pytest.approx(-9.4144, abs=1e-4)


def test_a_load_off_the_centreline_adds_its_couple():
    """A horizontal load F at mid-span of a beam hinged at both ends, acting d above the centreline: in linear
    theory the couple d F (clockwise) at mid-span, which lifts the quarter point by d F L^2 / (128 EI) and
    lowers the three-quarter point as much (each half a hinged beam with the end moment d F / 2 at mid-span:
    w(l / 2) = M l^2 / (16 EI), l = L / 2).  Nonlinear terms are O(lam) ~ 1e-6 relative; without the offset the
    beam stays straight."""
    L, EI, d, lam = 2.0, 3.0, 0.1, 1e-6
    seg = an.Rod(L / 4, EA=1e9, EI_z=EI)

    def quarter_points(offset):
        joints = (an.Junction(), an.Junction(load=(1.0, 0.0), offset=offset), an.Junction())
        g = an.chain_graphs(an.PlanarChain((seg,) * 4, joints, "hinge", "hinge", L, EI, steps=200))
        shape = np.asarray(g.shape(solve_point(g.residual, [0.0, 0.0, 0.0, lam])))
        return shape[1, g.junction_stations[0]], shape[1, g.junction_stations[2]]

    w = d * lam * EI / L**2 * L**2 / (128 * EI)
    up, down = quarter_points((0.0, d))
    assert up == pytest.approx(w, rel=1e-5)
    assert down == pytest.approx(-w, rel=1e-5)
    assert max(abs(v) for v in quarter_points((0.0, 0.0))) < 1e-15


@pytest.fixture(scope="module")
def lee_continuum():
    return st.lee_frame_path(steps=200, options=FAST_LEE, corner="rigid_block", shear=True, load_on_top=True)


def test_lee_frame_continuum_variant_against_its_reference_and_table_11(lee_continuum):
    """The rod with what a continuum frame of depth h = 2 in adds (a rigid h x h corner block, shear with
    nu = 0.3, the load on the top surface; ``st.lee_frame_chain``): 18.6038 and -9.3028 (this reference at
    400 steps, recorded in studies/data; 200 steps agree to 1e-6).  Against Table 11 (18.59, -9.51) the first
    limit point is within 0.1 %, the second 2.2 % short: the continuum features widen the 1.0 % gap of the
    centreline rod, they do not explain it (asserted: more than 2 %, which no solver tolerance here reaches)."""
    first, second = lee_continuum.limits[:2, 0]
    assert first == pytest.approx(CONTINUUM_LIMITS[0], abs=1e-4)
    assert second == pytest.approx(CONTINUUM_LIMITS[1], abs=1e-4)
    t1, t2 = st.LEE_TABLE11_LIMITS
    assert abs(first - t1) / t1 < 2e-3
    assert abs(second - t2) / abs(t2) > 2e-2


@pytest.mark.slow
@pytest.mark.parametrize("effect", sorted(EFFECTS))
def test_lee_frame_each_continuum_effect(effect):
    """Each effect alone, against this reference at 400 steps (studies/data; 200 steps agree to 1e-6): shear
    lowers both limit points, the rigid corner block raises the first (+0.6 %) and lowers the second (-1.3 %
    in magnitude), the load on the top surface lowers the first (-0.3 %) and raises the second (+0.3 %)."""
    p = st.lee_frame_path(steps=200, options=FAST_LEE, **EFFECTS[effect][0])
    np.testing.assert_allclose(p.limits[:2, 0], EFFECTS[effect][1], atol=1e-4)


def test_lee_frame_path_is_stable_until_the_first_limit_and_after_the_second(lee_dead):
    lam, stable = lee_dead.load, lee_dead.stable
    turns = np.flatnonzero(np.diff(np.sign(np.diff(lam))))  # lam turns after points turns + 1
    assert len(turns) == 2
    i1, i2 = turns + 1
    assert lam[i1] > 18 and lam[i2] < -9
    assert stable[:i1].all() and not stable[i1 + 1 : i2].any() and stable[i2 + 1 :].all()
    assert lee_dead.u.max() > 0.7  # the load point travels far to the right (snap-back in u)


def test_limit_points_are_converged_in_the_steps(lee_dead):
    finer = st.lee_frame_path(steps=400, options=FAST_LEE)
    np.testing.assert_allclose(finer.limits, lee_dead.limits, rtol=1e-6)


def test_follower_load_agrees_with_dead_load_to_first_order():
    """The follower force turns with the section: at small loads it is the dead load plus O(lam^2)."""
    lam = 1e-3
    dead = _small_load_displacement(st.lee_frame_chain(steps=200), 1, lam)
    fol = _small_load_displacement(st.lee_frame_chain(follower=True, steps=200), 1, lam)
    np.testing.assert_allclose(fol, dead, rtol=0, atol=1e-5 * np.abs(dead).max())
    assert not np.allclose(fol, dead, rtol=0, atol=1e-12)  # but not identical


def test_arch_limit_load_is_dadeppo_schmidt():
    """DaDeppo & Schmidt (1975): P R^2 / EI = 8.97 (inextensible); R / r = 500 gives 8.9725."""
    p = st.arch_path(steps=200, v_end=1.2, options=FAST_ARCH)
    assert p.limits[0, 0] == pytest.approx(st.ARCH_LIMIT_DADEPPO, abs=0.005)
    i = int(np.argmax(p.load))
    assert p.stable[:i].all() and not p.stable[i + 1 :].any()


def test_bend45_against_bathe_bolourchi():
    """Bathe & Bolourchi (1979), 8 elements, 600 lb: tip (47.2, 15.9, 53.4) in the axes here (their
    displacements (-13.4, 53.4, -23.5) are (u_y, u_z, u_x)).  A coarse mesh: the exact rod is within 1 % of the
    displacement magnitude (60 in) of it."""
    tip = st.bend45_tip(600.0, steps=400)
    ref_tip = np.array([st.BEND45_RADIUS * math.sin(math.pi / 4), st.BEND45_RADIUS * (1 - math.cos(math.pi / 4)), 0])
    published = ref_tip + np.array([-23.5, -13.4, 53.4])
    disp = tip - ref_tip
    assert np.linalg.norm(tip - published) < 0.01 * np.linalg.norm(disp)
    np.testing.assert_allclose(tip, [46.894, 15.558, 53.604], atol=2e-3)  # this reference, in studies/data


def test_bend45_small_load_is_castigliano():
    """Out-of-plane force on a circular cantilever over the angle a: w = P R^3 / EI (a/2 - sin 2a / 4)
    + P R^3 / GJ (3a/2 - 2 sin a + sin 2a / 4) (linear theory)."""
    rod = st.bend45_rod()
    P, R, a = 1e-3, st.BEND45_RADIUS, math.pi / 4
    w = P * R**3 / rod.EI_z * (a / 2 - math.sin(2 * a) / 4)
    w += P * R**3 / rod.GJ * (3 * a / 2 - 2 * math.sin(a) + math.sin(2 * a) / 4)
    assert st.bend45_tip(P, steps=400)[2] == pytest.approx(w, rel=1e-6)


def test_chain_input_is_validated():
    seg = an.Rod(1.0, EA=1.0, EI_z=1.0)
    with pytest.raises(ValueError, match="^junctions"):
        an.PlanarChain((seg, seg), (), "hinge", "hinge", 1.0, 1.0)
    with pytest.raises(ValueError, match="^end_support"):
        an.PlanarChain((seg,), (), "hinge", "roller", 1.0, 1.0)
    with pytest.raises(ValueError, match="^segments"):
        an.PlanarChain((an.Rod(1.0, EA=1.0, EI_z=1.0, curvature=(0.0, 1.0, 0.0)),), (), "hinge", "hinge", 1.0, 1.0)
    with pytest.raises(ValueError, match="^slenderness"):
        st.arch_chain(slenderness=-1.0)
    with pytest.raises(ValueError, match="^ds"):
        PathOptions(ds=1.0, ds_max=0.5)
    with pytest.raises(ValueError, match="^offset"):
        an.Junction(offset=(0.0,))
    with pytest.raises(ValueError, match="^load"):
        an.Junction(load=(math.nan, 0.0))
    with pytest.raises(ValueError, match="^corner"):
        st.lee_frame_chain(corner="welded")
    with pytest.raises(ValueError, match="^load_at"):
        st.lee_frame_chain(load_at=0.5)


def test_lee_frame_follower_load_has_higher_limit_points():
    """The follower load (normal to the deformed beam at the load point) stiffens the path: its limit points
    lie near 35.44 and -13.91 (this reference, recorded in studies/data), each with a change of stability."""
    p = st.lee_frame_path(follower=True, steps=200, options=PathOptions(ds=0.1, ds_max=1.0, lam_min=-40, lam_max=40))
    np.testing.assert_allclose(p.limits[:, 0], [35.4380, -13.9084], atol=1e-4)
    turns = np.flatnonzero(np.diff(np.sign(np.diff(p.load)))) + 1
    assert p.stable[: turns[0]].all() and not p.stable[turns[0] + 1 : turns[1]].any()


def test_arc_length_finds_the_fold_of_a_cubic():
    """F(z, lam) = z^3 - 3 z + lam: lam = 3 z - z^3 has its maximum 2 at z = 1 (closed form); the path from
    (0, 0) passes it, and the sign of dF/dz (the stability marker) changes there."""
    import casadi as ca

    y = ca.SX.sym("y", 2)
    residual = ca.Function("cubic", [y], [y[0] ** 3 - 3 * y[0] + y[1]])
    p = an.trace(residual, [0.0, 0.0], PathOptions(ds=0.05, ds_max=0.2, lam_min=-1.0, lam_max=3.0))
    np.testing.assert_allclose(p.limits, [[1.0, 2.0]], atol=1e-10)
    z = p.y[:, 0]
    np.testing.assert_array_equal(p.stable, z < 1.0)
    assert p.lam[-1] < -1.0  # it went on past the fold until lam left the range
