"""Double precision on long slender cable meshes: the element kernel against an independent evaluation in
extended precision, and the Newton step refined against the tangent in extended precision.

The scene is the slender cantilever of the speed benchmarks (L = 1, h = w = 0.01, E = 2e11, tip force 10 N,
P L^2 / EI = 0.06); its deformed state is taken from the linear Euler–Bernoulli solution (tip 0.02 m), which
the cubic Hermite cable represents exactly at the nodes, plus the inextensible shortening."""

from __future__ import annotations

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.diagnostics import MAX_FLOOR, MAX_FLOOR_REFINED, check_precision, roundoff_estimate
from ancf_casadi.diagnostics.extended import cable_element, covers
from ancf_casadi.elements.cable import CABLE
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi.solvers.refine import SWEEP_TOL, RefinedStep, _gmres, refined_step

E, H, P = 2e11, 0.01, 10.0
EI = E * H**4 / 12
MAT = ac.plane_stress(E=E, nu=0.3, shear_factor=ac.paper_shear_factor(0.3))


def cantilever(n: int, element: str = "cable") -> ac.Model:
    beam = ac.Beam(element, 1.0, H, H, n)
    return ac.Model(beam, MAT, [ac.Clamp(at=0.0)], [ac.PointForce(at=1.0, value=(0.0, -P))])


def linear_state(n: int) -> np.ndarray:
    """(n + 1, 4) nodal displacements [u_x, u_y, du_x/dX, du_y/dX] of the linear cantilever, shortened so that
    the centreline keeps its length to second order."""
    X = np.linspace(0.0, 1.0, n + 1)
    c = -P / (2 * EI)
    w, slope = c * X**2 * (3 - X) / 3, c * X * (2 - X)
    ux = -(c**2) * (4 * X**3 / 3 - X**4 + X**5 / 5) / 2  # -1/2 int w'^2
    return np.stack([ux, w, -(slope**2) / 2, slope], axis=1)


def element_displacements(n: int, last: int) -> np.ndarray:
    nodes = linear_state(n)
    return np.hstack([nodes[:-1], nodes[1:]])[-last:]


def test_the_extended_reference_is_the_cable_kernel():
    """The hand-written numpy cable (evaluated in double) and the casadi kernel agree to round-off at random
    large deformations: the reference is the same energy."""
    k = element_kernel(CABLE, MAT.law)
    rng = np.random.default_rng(1)
    geom = [0.1, H, H]
    for u in rng.normal(size=(4, 8)) * 0.05:
        U, g = k.gradient(u, geom, MAT.params)
        e, g_np, h_np = cable_element(u[None], geom, MAT.params, np.float64)
        assert float(U) == pytest.approx(e[0], rel=1e-13, abs=0)
        assert np.abs(np.array(g).ravel() - g_np[0]).max() <= 1e-13 * np.abs(g_np).max()
        assert np.abs(np.array(k.hessian(u, geom, MAT.params)) - h_np[0]).max() <= 1e-13 * np.abs(h_np).max()


def test_the_cable_gradient_keeps_its_digits_on_short_elements():
    """The 20 tip elements of a 10^4-element mesh (l_e = 1e-4, positions of 2e-2, curvature from differences
    of 1e-6): the double kernel's gradient against the extended evaluation.  With the centreline formed from
    the nodal positions (terms of |p| / l_e^2 = 2e6 cancelling to curvatures below 0.06) it was off by up to
    4.3e-4 of the element's largest entry (measured); formed from the chords p2 - p1, 7e-8.  Bound 1e-6."""
    ue = element_displacements(10_000, 20)
    geom = [1e-4, H, H]
    k = element_kernel(CABLE, MAT.law)
    _, g = k.gradient.map(len(ue))(ue.T, geom, MAT.params)
    _, g_ld, h_ld = cable_element(ue, geom, MAT.params, np.longdouble)
    g = np.array(g).T
    err = np.abs(g - g_ld).max(axis=1) / np.abs(g_ld).max(axis=1)
    assert float(err.max()) < 1e-6
    h = np.array(k.hessian.map(len(ue))(ue.T, geom, MAT.params)).reshape(8, len(ue), 8).transpose(1, 2, 0)
    herr = np.abs(h - h_ld).reshape(len(ue), -1).max(axis=1) / np.abs(h_ld).reshape(len(ue), -1).max(axis=1)
    assert float(herr.max()) < 1e-14  # the Hessian entries to round-off (measured 8e-16)


def test_the_axial_strain_of_a_stretched_cable_is_exact_to_round_off():
    """A uniform stretch of 1e-9 on a straight element: the Green strain 1e-9 (1 + 1e-9 / 2), the energy to
    round-off.  Formed as (|r_X|^2 - 1) / 2, the rounding of 1 + 1e-9 (1.1e-16) left 5.5e-8 relative error in
    the strain, 1.1e-7 in the energy."""
    k = element_kernel(CABLE, MAT.law)
    stretch = 1e-9
    length = 0.01
    u = np.array([0, 0, stretch, 0, stretch * length, 0, stretch, 0])
    U = float(k.energy(u, [length, H, H], MAT.params))
    eps = stretch + stretch**2 / 2
    assert U == pytest.approx(0.5 * E * eps**2 * length * H * H, rel=1e-12, abs=0)


def test_the_refined_step_applies_to_the_planar_cable_only():
    assert covers(cantilever(10))
    assert not covers(cantilever(10, "cable5"))
    assert not covers(cantilever(10, "ne"))
    model = cantilever(10)
    call = object()
    assert refined_step(model, call, floor=0.01) is call  # below the floor the plain step is kept
    assert isinstance(refined_step(model, call, floor=1.0), RefinedStep)


def test_the_refined_step_keeps_an_accurate_plain_step():
    """On 3000 elements at the state after the first Newton step the plain LDL^T step is accurate: its
    preconditioned residual against the tangent applied in extended precision is below SWEEP_TOL (measured
    1e-6), so it is returned as it is, and it agrees with the sparse LU's step to 1e-5 of the step (measured
    2.5e-6: the LU's own error)."""
    model = cantilever(3000)
    step = RefinedStep(model)
    args = (1.0, model.mat, 0.0, model.p_default)
    _, dx0 = step(np.zeros(model.n_free), *args)
    _, dx = step(dx0, *args)
    assert len(step.history[-1]) == 1 and step.history[-1][0] < SWEEP_TOL
    lu = np.array(model.functions.newton_step(dx0, *args)[1]).ravel()
    assert np.abs(lu - dx).max() < 1e-5 * np.abs(dx).max()


def test_the_refined_step_runs_on_one_blas_thread(monkeypatch):
    """The Krylov vectors' dot products woke a second BLAS thread that spun beside the work: 12.3 s of CPU for
    8.5 s wall at 10^5 elements, 8.6 s single-threaded for the same wall time."""
    from ancf_casadi.kernels import blas
    from ancf_casadi.solvers import refine

    setter, getter = blas._openblas()
    if setter is None or getter is None:
        pytest.skip("no OpenBLAS found to ask for its thread count")
    counts: list[int] = []
    gmres = refine._gmres

    def counting(*args, **kwargs):
        counts.append(int(getter()))
        return gmres(*args, **kwargs)

    monkeypatch.setattr(refine, "_gmres", counting)
    before = int(getter())
    setter(2)
    try:
        model = cantilever(3000)
        step = RefinedStep(model)
        args = (1.0, model.mat, 0.0, model.p_default)
        step.krylov = 2
        # GMRES runs where the plain step's preconditioned residual is above SWEEP_TOL: zero forces it here
        monkeypatch.setattr(refine, "SWEEP_TOL", 0.0)
        step(np.zeros(model.n_free), *args)
        assert counts and set(counts) == {1}
        assert int(getter()) == 2  # restored after the step
    finally:
        setter(before)


def test_gmres_corrects_a_preconditioner_that_refinement_cannot():
    """A preconditioner off by more than the system in two directions (iteration matrix I - M^-1 A with
    eigenvalues -3 and -1.5): plain refinement diverges, GMRES on M^-1 A solves to 1e-10 in a few steps."""
    rng = np.random.default_rng(3)
    n = 60
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    lam = np.logspace(0, 4, n)
    A = (Q * lam) @ Q.T
    gain = np.ones(n)
    gain[:2] = [4.0, 2.5]  # M^-1 A = 4 and 2.5 in the two stiffest directions, 1 elsewhere
    M_inv = (Q / (lam / gain)) @ Q.T
    b = rng.normal(size=n)
    exact = np.linalg.solve(A, b)
    x = M_inv @ b
    for _ in range(5):
        x = x + M_inv @ (b - A @ x)
    assert np.abs(x - exact).max() > np.abs(exact).max()  # refinement diverges
    e = _gmres(lambda v: M_inv @ (A @ v), M_inv @ b, m=10, tol=1e-12)
    assert np.abs(e - exact).max() < 1e-10 * np.abs(exact).max()


def test_the_refusal_boundary_follows_the_refined_step():
    """10^5 planar cables (estimate 10.7) solve with the refined Newton step (benchmarks/bench_static_scaling.py)
    and are accepted; 1.1 x 10^5 (14) are beyond what was measured and refused.  A solver that does not refine
    (IPOPT, Newton on the sparse LU) and another element keep the bound of plain double precision, 1.5 (refused
    at 7 x 10^4 elements, estimate 3.7)."""
    with pytest.warns(ac.diagnostics.SizeWarning):
        assert check_precision(cantilever(100_000)) == pytest.approx(10.66, rel=0.01)
    with pytest.raises(ValueError, match=r"^n_elements: "):
        check_precision(cantilever(110_000))
    with pytest.raises(ValueError, match=r"^n_elements: .*beyond 1.5 "):
        check_precision(cantilever(70_000), ac.Newton(linear_solver="csparse"))
    with pytest.raises(ValueError, match=r"^n_elements: .*beyond 1.5 "):
        check_precision(cantilever(70_000), ac.Ipopt())
    assert roundoff_estimate(cantilever(100_000)) < MAX_FLOOR_REFINED < roundoff_estimate(cantilever(110_000))
    assert MAX_FLOOR < roundoff_estimate(cantilever(70_000))


@pytest.mark.slow
def test_thirty_thousand_cables_converge_fast_to_the_tip_of_a_thousand():
    """3 x 10^4 elements (estimate 0.29: refined): Newton converges on the step in at most 6 iterations (plain
    LDL^T needed 13, converging linearly at its round-off) to the tip of 10^3 elements within 1e-9 relative
    (measured 2e-11 at 2 x 10^4)."""
    ref = ac.solve_static(cantilever(1000), ac.Newton())
    sol = ac.solve_static(cantilever(30_000), ac.Newton())
    assert sol.status.ok and sol.iterations <= 6
    tip = float(sol.tip()["displacement"][1])
    assert tip == pytest.approx(float(ref.tip()["displacement"][1]), rel=1e-9)
