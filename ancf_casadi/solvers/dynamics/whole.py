"""The whole trajectory as one casadi Function: each step a casadi rootfinder on the step residual, the
steps chained by ``mapaccum``.  No Python per step, and differentiable (the rootfinder's sensitivities
follow from the implicit function theorem) — the building block for optimal control.  The alpha family
only (an integrator that declares ``chunkable``), fixed step, supports that do not move."""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ancf_casadi.solvers.dynamics.protocols import alpha_scheme

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import RunSystem


def trajectory_function(
    system: RunSystem, steps: int, dt: float, tol: float = 1e-10, max_iter: int = 25
) -> ca.Function:
    """``(x0, v0, P) -> (X, V)``: ``steps`` steps of size ``dt`` from (x0, v0) at t = 0, with ``P``
    (n_params x steps) the parameter vector of each step; ``X``, ``V`` (n x steps) the states at the step
    ends.  Each step solves its residual by Newton to ``tol`` on the step (scaled by the coordinates'
    scales) within ``max_iter`` iterations."""
    stepper = alpha_scheme(system, "the whole-trajectory Function")
    if system.model.moving_supports:
        raise ValueError("constraints: the whole-trajectory Function needs supports that do not move")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps: must be a positive integer, got {steps!r}")
    if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a positive number, got {dt!r}")
    n, npar = system.n, system.n_params
    up_np, _, _ = system.support(0.0)
    up, zf = ca.DM(up_np), ca.DM.zeros(system.n_fixed)
    mat = ca.DM(system.mat)
    h = float(dt)
    z, t1, p, x1 = ca.MX.sym("z", 4 * n), ca.MX.sym("t1"), ca.MX.sym("p", npar), ca.MX.sym("x1", n)
    x0, v0, a0, f0 = ca.vertsplit(z, [0, n, 2 * n, 3 * n, 4 * n])
    d = ca.DM(system.scale)
    # the unknown scaled by the coordinates' scales, so the rootfinder's step tolerance is the simulate one
    y = ca.MX.sym("y", n)
    res = stepper.functions.residual_function(d * y, x0, v0, a0, f0, h, stepper.coefficients, up, zf, zf, mat, t1, p)
    G = ca.Function("step_residual", [y, ca.vertcat(z, t1, p)], [res])
    opts = {"abstol": 0.0, "abstolStep": tol, "max_iter": max_iter, "error_on_fail": True}
    rf = ca.rootfinder("step", "newton", G, opts)
    pred = (x0 + h * v0 + 0.5 * h**2 * a0) / d
    x1 = d * rf(pred, ca.vertcat(z, t1, p))
    a1, v1 = stepper.update(x1, x0, v0, a0, h)
    f1 = system.residual(x1, up, mat, t1, p)
    F = ca.Function("alpha_accumulate", [z, t1, p], [ca.vertcat(x1, v1, a1, f1)])
    chain = F.mapaccum("steps", steps)
    # the initial acceleration: M_ff a = -(R + C v) (no moving supports)
    xs, vs, P = ca.MX.sym("x0", n), ca.MX.sym("v0", n), ca.MX.sym("P", npar, steps)
    R0 = system.residual(xs, up, mat, 0.0, P[:, 0])
    rhs = -(R0 + (ca.MX(system.C) @ vs if system.C is not None else 0))
    acc0 = ca.solve(ca.MX(system.M_ff), rhs, "csparse")
    Z = chain(ca.vertcat(xs, vs, acc0, R0), ca.DM(h * np.arange(1, steps + 1)).T, P)
    return ca.Function("trajectory", [xs, vs, P], [Z[:n, :], Z[n : 2 * n, :]], ["x0", "v0", "P"], ["X", "V"])
