"""Long meshes: the Newton step criterion where the residual's round-off floor exceeds the tolerance, the
refusal boundary of double precision, and the block-wise scatter that keeps 10^5 elements in memory."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from models import slender_cantilever

import ancf_casadi as ac
from ancf_casadi.assembly import functions as assembly
from ancf_casadi.assembly import scatter
from ancf_casadi.diagnostics import MAX_FLOOR, SizeWarning, check_precision, roundoff_estimate
from ancf_casadi.solvers.statics import PreparedNewton


def cantilever(n: int, compiled: bool = False) -> ac.Model:
    """The slender cantilever of the speed benchmarks in cables (P L^2/EI = 0.06)."""
    return slender_cantilever("cable", n, compiled)


def tip_uy(sol) -> float:
    return float(sol.tip()["displacement"][1])


def test_a_residual_tolerance_below_reach_is_met_on_the_step():
    """tol = 1e-300 lies below any residual: Newton accepts on the step criterion, says so, and reports the
    residual and the floor; the tip equals the one accepted on the residual (tol 1e-10) to 1e-12 relative
    (both end within xtol = 1e-10 scaled of the same point)."""
    model = cantilever(100)
    ref = ac.solve_static(model, ac.Newton())
    forced = ac.solve_static(model, ac.Newton(tol=1e-300))
    assert ref.criterion == "residual" and ref.residual <= 1e-10
    assert forced.criterion == "step" and forced.status.ok
    assert forced.residual > 1e-300 and forced.residual <= 1e-6
    assert forced.residual_floor == pytest.approx(roundoff_estimate(model))
    assert tip_uy(forced) == pytest.approx(tip_uy(ref), rel=1e-12)


def test_a_small_step_far_from_equilibrium_is_not_accepted():
    """xtol = 1e300 makes every step "small": the first (linear) step must not be accepted while the residual
    is far above its round-off floor (it was: the linear tip -0.02 m for the nonlinear -0.0199918 m)."""
    model = cantilever(10)
    sol = ac.solve_static(model, ac.Newton(xtol=1e300))
    ref = ac.solve_static(model, ac.Newton())
    assert sol.iterations > 1
    assert tip_uy(sol) == pytest.approx(tip_uy(ref), rel=1e-9)


def test_ldl_and_lu_steps_end_on_the_same_tip():
    model = cantilever(100)
    a = ac.solve_static(model, ac.Newton(linear_solver="ldl"))
    b = ac.solve_static(model, ac.Newton(linear_solver="csparse"))
    assert ac.Newton().prepare(model).linear_solver == "ldl"  # "auto" on conservative loads
    assert tip_uy(a) == pytest.approx(tip_uy(b), rel=1e-12)  # both converged on the residual, tol 1e-10


def test_linear_solver_is_checked():
    with pytest.raises(ValueError, match=r"^linear_solver: "):
        ac.Newton(linear_solver="mumps")


def test_a_stalled_step_is_recognised():
    prepared = PreparedNewton(ac.Newton(), cantilever(4))
    x = np.ones(prepared.model.n_free) * prepared.d  # scaled coordinates of 1
    assert prepared._stalled([1e-3, 2e-12, 1.5e-12, 2.5e-12, 2e-12], x)  # three steps without shrinking
    assert not prepared._stalled([1e-3, 1e-6, 1e-9, 1e-12, 1e-15], x)  # still shrinking
    assert not prepared._stalled([1e-3, 2e-7, 1.5e-7, 2.5e-7, 2e-7], x)  # not round-off of the coordinates
    assert not prepared._stalled([2e-12, 1.5e-12, 2.5e-12], x)  # too few steps


def test_the_refusal_boundary_of_double_precision():
    """Measured: 5 x 10^4 cables (estimate 1.33) still converge on the step to the tip of 10^3 elements
    (2e-10); 7 x 10^4 (3.7) do not without the refined step (tests/diagnostics/test_precision_cable.py for
    the bound with it).  The first is accepted with a warning, the second refused for a solver that does not
    refine, before any graph is built."""
    with pytest.warns(SizeWarning, match="accepted on the Newton step"):
        assert check_precision(cantilever(50_000)) == pytest.approx(1.33, rel=0.01)
    with pytest.raises(ValueError, match=r"^n_elements: .*Newton step is round-off"):
        check_precision(cantilever(70_000), ac.Newton(linear_solver="csparse"))
    assert roundoff_estimate(cantilever(50_000)) < MAX_FLOOR < roundoff_estimate(cantilever(70_000))


@pytest.mark.slow
def test_ten_thousand_cables_converge_on_the_step_to_the_tip_of_a_thousand():
    """10^4 elements: the residual floor (1.1e-2 estimated, about 1.5e-4 measured) is far above tol = 1e-10, so
    the solve is accepted on the step; its tip equals that of 10^3 elements to 1e-9 relative (measured 2e-11:
    the cubic cable's tip has converged at 10^3 elements, and the step criterion xtol = 1e-10 bounds the rest)."""
    ref = ac.solve_static(cantilever(1000, compiled=True), ac.Newton())
    sol = ac.solve_static(cantilever(10_000, compiled=True), ac.Newton())
    assert sol.criterion in ("step", "stalled step") and sol.residual > 1e-10
    assert tip_uy(sol) == pytest.approx(tip_uy(ref), rel=1e-9)


@pytest.mark.parametrize("n", [3, 40])
def test_the_scatter_built_in_blocks_equals_the_one_block(monkeypatch, n):
    model = cantilever(n)
    args = (model.dofs.element_dofs(), model.free_index, model.n_free)
    one = assembly.Scatter.build(*args)
    monkeypatch.setattr(scatter, "_CCS_BLOCK", 7)
    monkeypatch.setattr(scatter, "_ELEMENT_BLOCK", 2)
    blocks = assembly.Scatter.build(*args)
    assert blocks.sparsity == one.sparsity
    for a, b in ((blocks.grad, one.grad), (blocks.hess, one.hess)):
        assert a.sparsity() == b.sparsity() and float(ca.norm_inf(a - b)) == 0.0
    # every element-Hessian entry of free coordinates lands on exactly one tangent entry
    assert one.hess.nnz() == int(np.sum(model.free_index[model.dofs.element_dofs()] >= 0, axis=1).__pow__(2).sum())
