"""Second-order backward differences (BDF2) on positions and velocities: L-stable, strongly dissipative.

The first step is backward Euler.  On a step h after a step h_old the variable-step coefficients
((1 + 2w)/(1 + w), -(1 + w), w^2/(1 + w)) with w = h / h_old keep second order when the step changes
(a shortened last step, a halved or adapted step); for w = 1 they are the constant-step (3/2, -2, 1/2).
The local error estimate for step control is (2/9) h^2 |a_{n+1} - a_n|, from BDF2's truncation error
-(2/9) h^3 x''' with x''' ~ (a_{n+1} - a_n) / h."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import casadi as ca
import numpy as np

from ancf_casadi.solvers.dynamics.base import Newton, NewtonFunctions, State, Step
from ancf_casadi.status import Status

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import StepSystem

BACKWARD_EULER = (1.0, -1.0, 0.0)


def coefficients(w: float) -> tuple[float, float, float]:
    """BDF2 coefficients of (y_{n+1}, y_n, y_{n-1}) for the step ratio w = h_n / h_{n-1}."""
    return (1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w)


def update(x1, x0, xm, v0, vm, h, c):
    """(v_{n+1}, a_{n+1}) from x_{n+1}: the same code on casadi symbols and numpy arrays."""
    v1 = (c[0] * x1 + c[1] * x0 + c[2] * xm) / h
    a1 = (c[0] * v1 + c[1] * v0 + c[2] * vm) / h
    return v1, a1


class BDF2Stepper:
    def __init__(self, system: StepSystem):
        self.system = system
        n, npf, S = system.n, system.n_fixed, ca.MX.sym
        x1, x0, xm, v0, vm = S("x1", n), S("x0", n), S("xm", n), S("v0", n), S("vm", n)
        h, c, mat, t1, p = S("h"), S("c", 3), S("mat", 3), S("t1"), S("p", system.n_params)
        up1, ap1 = S("up1", npf), S("ap1", npf)
        R1 = system.residual(x1, up1, mat, t1, p)
        K1 = system.tangent(x1, up1, mat, t1, p)
        Mff = ca.MX(system.M_ff)
        vb, ab = update(x1, x0, xm, v0, vm, h, c)
        res = Mff @ ab + R1
        jac = (c[0] ** 2 / h**2) * Mff + K1
        if npf:
            res += ca.MX(system.M_fp) @ ap1
        if system.C is not None:
            C = ca.MX(system.C)
            res += C @ vb
            jac += c[0] / h * C
        names = ["x1", "x0", "xm", "v0", "vm", "h", "c", "up1", "ap1", "mat", "t1", "p"]
        inputs = [x1, x0, xm, v0, vm, h, c, up1, ap1, mat, t1, p]
        self.functions = NewtonFunctions("bdf2_step", inputs, names, res, jac, system.step_compile)
        self.function = self.functions.function

    def initial(self, t: float, x: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> State:
        return State(t, x, v, self.system.acceleration(x, v, t, p))

    def step(self, state: State, h: float, newton: Newton, p: np.ndarray | None = None) -> Step:
        s = self.system
        t1 = state.t + h
        up1, _, ap1 = s.support(t1)
        x, v, a, prev = state.x, state.v, state.a, state.previous
        if prev is None:
            c, xm, vm = BACKWARD_EULER, x, v
        else:
            c, xm, vm = coefficients(h / state.h), prev.x, prev.v
        self.functions.set_all(None, x, xm, v, vm, h, c, up1, ap1, s.mat, t1, s.p_default if p is None else p)
        x1, it, status = newton.solve(self.functions, x + h * v + 0.5 * h**2 * a, s.scale, (h, c[0]))
        if status is not Status.CONVERGED:
            return Step(None, status, it, detail=f"Newton failed at t = {t1:g} (h = {h:g})")
        v1, a1 = update(x1, x, xm, v, vm, h, c)
        est = float(np.max(np.abs(h**2 * (2.0 / 9.0) * (a1 - a) / s.scale)))
        # the previous state keeps no history of its own: the chain stops at one step back
        back = State(state.t, x, v, a, None, state.h)
        return Step(State(t1, x1, v1, a1, None, h, back), status, it, est)


@dataclass(frozen=True)
class BDF2:
    """Second-order backward differences on positions and velocities (L-stable), variable step."""

    name = "bdf2"
    order = 2
    compiles_step: ClassVar[bool] = True  # with model.compiled, the whole step is compiled
    chunkable: ClassVar[bool] = False
    ocp_blocks: ClassVar[str | None] = None  # no optimal-control block scheme
    dissipative = True
    estimates_error = True
    options = ()

    def stepper(self, system: StepSystem) -> BDF2Stepper:
        return BDF2Stepper(system)
