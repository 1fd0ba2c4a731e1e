"""The three transcriptions of :class:`~.ocp.OptimalControl` on the integrator's own step.

Each sets the problem's symbolic states at the control nodes, ``ocp.Z`` (3 n x N+1, unscaled: x, v, a),
and its scaled state variables ``ocp._Zs`` (None for single shooting):

* :func:`single`: the states a ``mapaccum`` chain of the interval Function (rootfinder steps);
* :func:`shooting`: the states at the interval ends as variables, continuity as equality constraints;
* :func:`direct`: the states at every step as variables, the alpha family's step residual and Newmark
  update as sparse equality constraints (the alpha family only).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ancf_casadi.control.steps import StepBlocks

if TYPE_CHECKING:
    from ancf_casadi.control.ocp import OptimalControl


def interval_inputs(ocp: OptimalControl, U):
    """(uf, ua, ub) of the intervals: the controls for the force at the start, at the start and end
    (piecewise-constant controls: interval k's value; free load parameters are constant rows)."""
    N, lin = ocp.N, ocp.linear_rows
    Uprev = ca.horzcat(U[:, 0], U[:, : N - 1])
    uf = ca.vertcat(*[U[i, :N] if lin[i] else Uprev[i, :] for i in range(len(lin))])
    ub = ca.vertcat(*[U[i, 1:] if lin[i] else U[i, :N] for i in range(len(lin))])
    return uf, U[:, :N], ub


def _start(ocp: OptimalControl):
    x0, v0 = ca.DM(ocp._x0), ca.DM(ocp._v0)
    a0 = ocp.blocks.initial_acceleration(x0, v0, ocp.pvec(ocp.Uall[:, 0]), ocp.mat)
    return ca.vertcat(x0, v0, a0)


def single(ocp: OptimalControl) -> None:
    N = ocp.N
    z0 = _start(ocp)
    h_int = ocp.T / N
    t0 = ca.DM(np.arange(N)).T * h_int
    Z = ocp.F.mapaccum("chain", N)(z0, *interval_inputs(ocp, ocp.Uall), h_int / ocp.m, t0, ocp.mat)
    ocp.Z, ocp._Zs = ca.horzcat(z0, Z), None


def shooting(ocp: OptimalControl) -> None:
    N, n, opti = ocp.N, ocp.n, ocp.opti
    ocp._Zs = opti.variable(3 * n, N)  # scaled states at the nodes 1..N
    Z = ca.repmat(ocp._zsc, 1, N) * ocp._Zs
    ocp.Z = ca.horzcat(_start(ocp), Z)  # nodes 0..N, unscaled
    h_int = ocp.T / N
    t0 = ca.DM(np.arange(N)).T * h_int
    Znext = ocp.F.map(N, "serial")(ocp.Z[:, :N], *interval_inputs(ocp, ocp.Uall), h_int / ocp.m, t0, ocp.mat)
    opti.subject_to(ca.vec((Znext - Z) / ca.repmat(ocp._zsc, 1, N)) == 0)


def _step_weights(N: int, m: int, linear: bool) -> np.ndarray:
    """(N+1, K+1): controls at the step nodes from those at the control nodes (step-end convention)."""
    W = np.zeros((N + 1, N * m + 1))
    if linear:
        for j in range(N * m + 1):
            k, r = divmod(j, m)
            W[min(k, N), j] += 1.0 - r / m
            if r:
                W[k + 1, j] += r / m
        return W
    W[0, 0] = 1.0
    for j in range(1, N * m + 1):
        W[(j - 1) // m, j] += 1.0  # constant: interval k's value on (t_k, t_k+1]
    return W


def direct(ocp: OptimalControl) -> None:
    N, m, n, opti, b = ocp.N, ocp.m, ocp.n, ocp.opti, ocp.blocks
    assert isinstance(b, StepBlocks)  # the alpha family (checked when the problem is built)
    K = N * m
    ocp._Zs = opti.variable(3 * n, K)  # scaled states at the step nodes 1..K
    Zall = ca.repmat(ocp._zsc, 1, K) * ocp._Zs
    W = {lin: ca.DM(_step_weights(N, m, lin)) for lin in (True, False)}
    rows = [ocp.Uall[i, :] @ W[lin] for i, lin in enumerate(ocp.linear_rows)]
    P = ocp.pvec(ca.vertcat(*rows))  # parameters at the step nodes 0..K
    x0, v0 = ca.DM(ocp._x0), ca.DM(ocp._v0)
    a0 = b.initial_acceleration(x0, v0, P[:, 0], ocp.mat)
    Z = ca.horzcat(ca.vertcat(x0, v0, a0), Zall)
    X, V, A = Z[:n, :], Z[n : 2 * n, :], Z[2 * n :, :]
    h = ocp.T / K
    t = ca.DM(np.arange(K + 1)).T * h
    S = ca.MX.sym
    xs, ts, ps, ms = S("x", n), S("t"), S("p", ocp.system.n_params), S("mat", 3)
    force = ca.Function("force", [xs, ts, ps, ms], [b.force(xs, ts, ps, ms)]).map(K + 1, "serial")
    R = force(X, t, P, ocp.mat)
    x1, x0s, v0s, a0s, f0s, hs, t1 = S("x1", n), S("x0", n), S("v0", n), S("a0", n), S("f0", n), S("h"), S("t1")
    rfun = ca.Function(
        "res", [x1, x0s, v0s, a0s, f0s, hs, t1, ps, ms], [b.residual(x1, x0s, v0s, a0s, f0s, hs, t1, ps, ms)]
    )
    res = rfun.map(K, "serial")(X[:, 1:], X[:, :K], V[:, :K], A[:, :K], R[:, :K], h, t[:, 1:], P[:, 1:], ocp.mat)
    a_new, v_new = b.update(X[:, 1:], X[:, :K], V[:, :K], A[:, :K], h)
    ocp._rsc = opti.parameter(n)  # the residual rows' scales (mass times acceleration)
    opti.set_value(ocp._rsc, np.ones(n))
    opti.subject_to(ca.vec(res / ca.repmat(ocp._rsc, 1, K)) == 0)
    opti.subject_to(ca.vec((a_new - A[:, 1:]) / ca.repmat(ocp._zsc[2 * n :], 1, K)) == 0)
    opti.subject_to(ca.vec((v_new - V[:, 1:]) / ca.repmat(ocp._zsc[n : 2 * n], 1, K)) == 0)
    ocp._Zsteps = Z
    ocp.Z = Z[:, ::m]  # the control nodes 0..N


TRANSCRIPTIONS = {"single": single, "shooting": shooting, "direct": direct}
