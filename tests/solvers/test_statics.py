"""Assembly, solver agreement, equivalences and the paper's static tables."""

import casadi as ca
import numpy as np
import pytest
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi_studies.static_tables import paper_values  # the paper's printed values (reference data)

# Tip displacements converge to ~1e-10 m at the solvers' tolerances (scaled gradient 1e-10 ~ 1.7e-8 N on
# the slender beam, whose softest stiffness is 3EI/L^3 = 500 N/m); the paper prints 8 decimals (+-5e-9 m).
TABLE_TOL = 5e-8


def slender_ne(n=4, load=None, clamp="paper"):
    beam = ac.Beam("ne", 1.0, 0.01, 0.01, n)
    mat = ac.plane_stress(2e11, 0.3, shear_factor=ac.paper_shear_factor(0.3))
    return ac.Model(beam, mat, [ac.Clamp(0.0, clamp)], [load or ac.PointForce(1.0, (0.0, -10.0))])


def test_mapped_assembly_equals_element_loop(rng):
    model = slender_ne(n=3)
    x = 1e-3 * rng.normal(size=model.n_free)
    f = model.functions
    R = np.array(f.residual(x, 0.0, model.mat, 0.0, model.p_default)).ravel()
    K = np.array(ca.densify(f.tangent(x, 0.0, model.mat, 0.0, model.p_default)))
    k = element_kernel(model.beam.element, model.material.law)
    u = model.full(x) - model.q_ref
    g_full = np.zeros(model.dofs.n_dofs)
    K_full = np.zeros((model.dofs.n_dofs,) * 2)
    for idx in model.dofs.element_dofs():
        _, g = k.gradient(u[idx], model.beam.geom, model.mat)
        g_full[idx] += np.array(g).ravel()
        K_full[np.ix_(idx, idx)] += np.array(k.hessian(u[idx], model.beam.geom, model.mat))
    np.testing.assert_allclose(R, g_full[model.free], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(K, K_full[np.ix_(model.free, model.free)], rtol=1e-12, atol=1e-6)
    # the tangent is banded: coordinates couple only within an element (two nodes)
    dpn = model.beam.element.dofs_per_node
    rows, cols = np.nonzero(K)
    node_r, node_c = model.free[rows] // dpn, model.free[cols] // dpn
    assert np.max(np.abs(node_r - node_c)) == 1


def test_tangent_is_jacobian_of_residual(rng):
    model = slender_ne(n=2, load=ac.PointMoment(1.0, -10.0))
    f = model.functions
    x = 1e-3 * rng.normal(size=model.n_free)
    K = np.array(ca.densify(f.tangent(x, 1.0, model.mat, 0.0, model.p_default)))
    d = 1e-7
    fd = np.column_stack(
        [
            (
                np.array(f.residual(x + d * e, 1.0, model.mat, 0.0, model.p_default)).ravel()
                - np.array(f.residual(x - d * e, 1.0, model.mat, 0.0, model.p_default)).ravel()
            )
            / (2 * d)
            for e in np.eye(model.n_free)
        ]
    )
    np.testing.assert_allclose(K, fd, rtol=1e-5, atol=1e-5 * np.abs(K).max())


def test_ipopt_and_newton_agree():
    for case in ("slender_force", "slender_moment", "thick_force"):
        model = build_model(CASES[case], "ne", 5)
        a = ac.solve_static(model, ac.Ipopt())
        b = ac.solve_static(model, ac.Newton())
        assert a.status is ac.Status.CONVERGED and b.status is ac.Status.CONVERGED
        np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_ne_and_patsh_identical_under_equivalent_constraints():
    """Same polynomial space: fully clamped, NE (r_Y+- fixed) and Pat-Sh (r_Y, r_YY fixed) coincide."""
    for case in ("slender_force", "thick_force"):
        tips = [
            ac.solve_static(build_model(CASES[case], e, 5, ac.ClampPreset.FULL)).tip()["position"]
            for e in ("ne", "patsh")
        ]
        np.testing.assert_allclose(tips[0], tips[1], atol=1e-10)


def test_ne_and_patsh_energies_map_onto_each_other(rng):
    """r_Y(+-h/2) = r_Y +- (h/2) r_YY maps any NE configuration to a Pat-Sh one with the same energy."""
    geom, mat = [0.25, 0.05, 0.02], [2e11, 0.3, 0.85]
    ne, ps = (element_kernel(ac.get_element(n), ac.Law.PLANE_STRESS) for n in ("ne", "patsh"))
    h = geom[1]
    u_ne = 0.02 * rng.normal(size=16).reshape(2, 4, 2)  # node, coordinate, component
    u_ps = u_ne.copy()
    u_ps[:, 2] = (u_ne[:, 2] + u_ne[:, 3]) / 2  # r_Y = mean of corners (reference (0,1) maps to (0,1))
    u_ps[:, 3] = (u_ne[:, 3] - u_ne[:, 2]) / h  # r_YY = difference / h
    a = float(ne.energy(u_ne.ravel(), geom, mat))
    b = float(ps.energy(u_ps.ravel(), geom, mat))
    assert abs(a - b) <= 1e-10 * a


def test_graphs_are_built_once_for_a_load_path(monkeypatch):
    model = slender_ne(n=4)
    model.functions  # noqa: B018 - build the model graphs first
    calls = {"nlpsol": 0}
    real = ca.nlpsol

    def counting(*args, **kw):
        calls["nlpsol"] += 1
        return real(*args, **kw)

    monkeypatch.setattr(ca, "nlpsol", counting)
    fns = model.functions
    sol = ac.solve_static(model, ac.Ipopt(), steps=5)
    assert len(sol.load_steps) == 5 and sol.status.ok
    assert calls["nlpsol"] == 1
    assert model.functions is fns


def test_load_steps_halve_until_the_full_load_is_reached():
    model = build_model(CASES["thick_force"], "ne", 5)
    direct = ac.solve_static(model, ac.Newton())
    stepped = ac.solve_static(model, ac.Newton(max_iter=3), steps=1)
    assert stepped.status.ok and stepped.lam == 1.0 and len(stepped.load_steps) > 1
    np.testing.assert_allclose(stepped.q, direct.q, atol=1e-9)


def test_failed_solve_raises_with_its_status():
    model = build_model(CASES["thick_force"], "ne", 5)
    with pytest.raises(ac.SolveError) as err:
        ac.solve_static(model, ac.Newton(max_iter=1), max_halvings=0)
    assert err.value.status is ac.Status.STEP_TOO_SMALL
    assert err.value.solution.lam == 0.0
    sol = ac.solve_static(model, ac.Newton(max_iter=1), max_halvings=0, raise_on_failure=False)
    assert not sol.status.ok


def test_ipopt_refuses_a_non_conservative_moment():
    model = slender_ne(load=ac.PointMoment(1.0, -10.0, "eq22"))
    with pytest.raises(ValueError, match="loads"):
        ac.solve_static(model, ac.Ipopt())


def test_moment_formulations_agree_at_small_rotation():
    """Eq. 22 (Newton) and the exact rotation potential (IPOPT) differ by < 1e-8 m on Table 3
    (studies/data/REPRODUCTION.md)."""
    tips = []
    for form, solver in (("eq22", ac.Newton()), ("rotation", ac.Ipopt())):
        model = slender_ne(n=5, load=ac.PointMoment(1.0, -10.0, form))
        tips.append(ac.solve_static(model, solver).tip()["displacement"][1])
    assert abs(tips[0] - tips[1]) < 1e-8
    assert abs(tips[1] - paper_values()[("slender_moment", "ne", 5)]) < TABLE_TOL


def test_thick_beam_buckles_sideways_in_full_3d():
    """Table 5's Shen value is the in-plane equilibrium; in 3D (w = 0.1 < h = 0.5) it is unstable and IPOPT,
    which only accepts minima, finds a lateral-torsional equilibrium of lower energy."""
    case = CASES["thick_force"]
    sym = build_model(case, "shen", 3, symmetry=True)
    full = build_model(case, "shen", 3, symmetry=False)
    planar = ac.solve_static(full, ac.Newton())  # from the straight beam, Newton stays in the plane
    assert abs(planar.tip()["position"][2]) < 1e-12
    np.testing.assert_allclose(planar.tip()["position"], ac.solve_static(sym).tip()["position"], atol=1e-9)
    K = np.array(ca.densify(full.functions.tangent(planar.x, 1.0, full.mat, 0.0, full.p_default)))
    d = full.x_scale
    assert np.linalg.eigvalsh(K * d[:, None] * d[None, :]).min() < 0  # unstable in 3D
    buckled = ac.solve_static(full, ac.Ipopt())
    assert abs(buckled.tip()["position"][2]) > 0.05
    pi = full.functions.potential
    assert float(pi(x=buckled.x, lam=1.0, mat=full.mat)["Pi"]) < float(pi(x=planar.x, lam=1.0, mat=full.mat)["Pi"])


def test_tip_moment_bends_into_circular_arc_with_mesh_convergence():
    """Pure bending: M = k EI / L bends an inextensible beam into an arc (analytical).  At k = 1 rad the
    cubic-Hermite centreline approximates the arc with an error that falls faster than h^3."""
    k = 1.0
    ux, uy, _ = ac.analytic.circular_arc_tip(k)
    errors = []
    for n in (20, 40):
        beam = ac.Beam("ne", 1.0, 0.01, 0.01, n)
        EI = 2e11 * beam.second_moment
        model = ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0, "paper")], [ac.PointMoment(1.0, k * EI)])
        tip = ac.solve_static(model, ac.Newton(), steps=4).tip()
        errors.append(np.hypot(tip["displacement"][0] - ux, tip["displacement"][1] - uy))
    assert errors[1] < 1e-4
    assert errors[0] / errors[1] > 8


def _table_cases(meshes):
    return [(c, e, n) for c in CASES for e in ("omsh", "shen", "patsh", "ne") for n in meshes]


def _check_entry(case, element, n):
    sol = ac.solve_static(build_model(CASES[case], element, n))
    assert sol.status is ac.Status.CONVERGED
    assert sol.iterations < 60  # scaled: IPOPT never runs to max_iter
    ref = paper_values()[(case, element, n)]
    assert abs(sol.tip()["displacement"][1] - ref) < TABLE_TOL


@pytest.mark.parametrize(("case", "element", "n"), _table_cases((5, 10)))
def test_paper_tables_coarse_meshes(case, element, n):
    _check_entry(case, element, n)


@pytest.mark.slow
@pytest.mark.parametrize(("case", "element", "n"), _table_cases((20, 50, 100)))
def test_paper_tables_fine_meshes(case, element, n):
    _check_entry(case, element, n)
