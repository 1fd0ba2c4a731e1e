"""Three-stage Radau IIA (order 5, L-stable, stiffly accurate) on the first-order form.

The Newton unknowns are the stage accelerations A_1..A_3 (3 n), with the exact sparse Jacobian from AD;
the stage states are X_i = x_n + h c_i v_n + h^2 (A^2)_ik A_k and V_i = v_n + h A_ik A_k, and the last
stage is the step's end."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import casadi as ca
import numpy as np

from ancf_casadi.solvers.dynamics.base import Newton, NewtonFunctions, State, Step
from ancf_casadi.status import Status

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import StepSystem

S6 = 6**0.5
C = ((4 - S6) / 10, (4 + S6) / 10, 1.0)
A = (
    ((88 - 7 * S6) / 360, (296 - 169 * S6) / 1800, (-2 + 3 * S6) / 225),
    ((296 + 169 * S6) / 1800, (88 + 7 * S6) / 360, (-2 - 3 * S6) / 225),
    ((16 - S6) / 36, (16 + S6) / 36, 1 / 9),
)
_RA = np.array(A)
_AA = _RA @ _RA


def stage(i: int, acc, x0, v0, h):
    """(X_i, V_i) of stage i from the stage accelerations ``acc`` (three vectors): the same code on casadi
    symbols and numpy arrays."""
    X = x0 + h * C[i] * v0 + h**2 * sum(_AA[i, k] * acc[k] for k in range(3))
    V = v0 + h * sum(_RA[i, k] * acc[k] for k in range(3))
    return X, V


class RadauStepper:
    def __init__(self, system: StepSystem):
        self.system = system
        n, npf, S = system.n, system.n_fixed, ca.MX.sym
        acc = [S(f"A{i}", n) for i in range(3)]
        up_st = [S(f"up{i}", npf) for i in range(3)]
        ap_st = [S(f"ap{i}", npf) for i in range(3)]
        x0, v0, h, mat, t0, p = S("x0", n), S("v0", n), S("h"), S("mat", 3), S("t0", 1), S("p", system.n_params)
        Mff, Mfp = ca.MX(system.M_ff), ca.MX(system.M_fp)
        Cd = None if system.C is None else ca.MX(system.C)
        res, blocks = [], []
        for i in range(3):
            Xi, Vi = stage(i, acc, x0, v0, h)
            ti = t0 + C[i] * h
            ri = Mff @ acc[i] + system.residual(Xi, up_st[i], mat, ti, p)
            if npf:
                ri += Mfp @ ap_st[i]
            if Cd is not None:
                ri += Cd @ Vi
            res.append(ri)
            Ki = system.tangent(Xi, up_st[i], mat, ti, p)
            row = []
            for k in range(3):
                blk = h**2 * _AA[i, k] * Ki + (Mff if i == k else 0)
                if Cd is not None:
                    blk = blk + h * _RA[i, k] * Cd
                row.append(blk)
            blocks.append(row)
        res = ca.vertcat(*res)
        names = ["A", "x0", "v0", "h", "up", "ap", "mat", "t0", "p"]
        inputs = [ca.vertcat(*acc), x0, v0, h, ca.vertcat(*up_st), ca.vertcat(*ap_st), mat, t0, p]
        jac = ca.blockcat(blocks)
        self.functions = NewtonFunctions("radau_step", inputs, names, res, jac, system.step_compile)
        self.function = self.functions.function

    def initial(self, t: float, x: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> State:
        return State(t, x, v, self.system.acceleration(x, v, t, p))

    def step(self, state: State, h: float, newton: Newton, p: np.ndarray | None = None) -> Step:
        s = self.system
        t1 = state.t + h
        stages = [s.support(state.t + c * h) for c in C]
        up = np.concatenate([st[0] for st in stages])
        ap = np.concatenate([st[2] for st in stages])
        self.functions.set_all(None, state.x, state.v, h, up, ap, s.mat, state.t, s.p_default if p is None else p)
        scale = np.tile(s.scale, 3) / h**2
        z, it, status = newton.solve(self.functions, np.tile(state.a, 3), scale, (h,))
        if status is not Status.CONVERGED:
            return Step(None, status, it, detail=f"Newton failed at t = {t1:g} (h = {h:g})")
        acc = z.reshape(3, s.n)
        x1, v1 = stage(2, acc, state.x, state.v, h)
        return Step(State(t1, x1, v1, acc[2].copy(), None, h), status, it)


@dataclass(frozen=True)
class RadauIIA:
    """Three-stage Radau IIA (order 5, L-stable, stiffly accurate) on the first-order form; the stage
    accelerations are the Newton unknowns (3 n), with the exact sparse Jacobian from AD.  Fixed step
    (no error estimate: ``Adaptive`` is refused)."""

    name = "radau_iia"
    order = 5
    dissipative = True
    estimates_error = False
    compiles_step: ClassVar[bool] = (
        True  # with model.compiled, the whole step (stages, Jacobian, sparse QR) is compiled
    )
    chunkable: ClassVar[bool] = False
    ocp_blocks: ClassVar[str | None] = "radau"  # the optimal control's block scheme for Radau IIA
    options = ()
    c = C
    a = A

    def stepper(self, system: StepSystem) -> RadauStepper:
        return RadauStepper(system)
