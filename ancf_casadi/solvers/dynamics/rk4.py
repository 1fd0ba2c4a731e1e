"""Classical explicit Runge–Kutta (order 4) on the first-order form, with M^-1 factorised once; stable
only for h omega_max below about 2.8.  For contrast in stability studies; fixed step."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ancf_casadi.solvers.dynamics.base import Newton, State, Step
from ancf_casadi.status import Status

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import StepSystem


class RK4Stepper:
    def __init__(self, system: StepSystem):
        self.system = system

    def initial(self, t: float, x: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> State:
        return State(t, x, v, self.system.acceleration(x, v, t, p))

    def step(self, state: State, h: float, newton: Newton, p: np.ndarray | None = None) -> Step:
        del newton  # explicit

        def acc(x, v, t):
            return self.system.acceleration(x, v, t, p)

        t, x, v = state.t, state.x, state.v
        k1x, k1v = v, state.a
        k2x, k2v = v + h / 2 * k1v, acc(x + h / 2 * k1x, v + h / 2 * k1v, t + h / 2)
        k3x, k3v = v + h / 2 * k2v, acc(x + h / 2 * k2x, v + h / 2 * k2v, t + h / 2)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v, t + h)
        x1 = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v1 = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t1 = t + h
        if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(v1))) or np.max(np.abs(x1 / self.system.scale)) > 1e6:
            return Step(None, Status.DIVERGED, detail=f"non-finite state at t = {t1:g}")
        return Step(State(t1, x1, v1, acc(x1, v1, t1), None, h), Status.CONVERGED)


@dataclass(frozen=True)
class RK4:
    """Classical explicit Runge–Kutta (order 4) on the first-order form, with M^-1 factorised once;
    stable only for h * omega_max below about 2.8.  Fixed step (``Adaptive`` is refused)."""

    name = "rk4"
    order = 4
    dissipative = False
    estimates_error = False
    compiles_step: ClassVar[bool] = False
    chunkable: ClassVar[bool] = False
    ocp_blocks: ClassVar[str | None] = None  # no optimal-control block scheme
    options = ()

    def stepper(self, system: StepSystem) -> RK4Stepper:
        return RK4Stepper(system)
