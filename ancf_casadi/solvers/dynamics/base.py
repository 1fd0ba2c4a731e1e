"""What every integrator shares: the state of a run, the outcome of a step, the protocol, the Newton loop
and the buffered evaluation of a casadi Function on numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import casadi as ca
import numpy as np

from ...solution import Status

if TYPE_CHECKING:
    from .system import System


@dataclass(frozen=True)
class State:
    """The state at time ``t`` reached by a step of size ``h`` (0 at the start): positions ``x`` and
    velocities ``v`` of the free coordinates, the acceleration ``a``, the residual force ``f`` where the
    scheme keeps it, and the state before (multistep schemes)."""

    t: float
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    f: np.ndarray | None = None
    h: float = 0.0
    previous: State | None = None


@dataclass(frozen=True)
class Step:
    """The outcome of one attempted step: the new state (None when it failed), the Newton iterations
    spent, and the scaled local error estimate (None for a scheme that has none)."""

    state: State | None
    status: Status
    iterations: int = 0
    error: float | None = None
    detail: str = ""


class Stepper(Protocol):
    """Advances the state of one system by one step; holds the built Functions, no state of a run."""

    def initial(self, t: float, x: np.ndarray, v: np.ndarray) -> State: ...

    def step(self, state: State, h: float, tol: float, max_iter: int) -> Step: ...


class Integrator(Protocol):
    """An integrator: frozen options with a name, an order and a stepper built for one system.
    ``estimates_error`` says whether it supports ``Adaptive`` step control."""

    name: str
    order: int
    dissipative: bool
    estimates_error: bool

    def stepper(self, system: System) -> Stepper: ...


class NumericFunction:
    """Evaluates a casadi Function on preallocated numpy buffers: ``set`` the inputs, call, read the
    outputs (overwritten by the next call; copy what you keep).  No DM conversion per call."""

    def __init__(self, f: ca.Function):
        self.function = f
        self._buf, self._eval = f.buffer()
        self.args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self.res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        for i, a in enumerate(self.args):
            if f.nnz_in(i) != f.numel_in(i):
                raise ValueError(f"{f.name()}: input {i} is not dense")
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            if f.nnz_out(i) != f.numel_out(i):
                raise ValueError(f"{f.name()}: output {i} is not dense")
            self._buf.set_res(i, memoryview(r))

    def set(self, i: int, value) -> None:
        self.args[i][...] = value

    def __call__(self, *args) -> list[np.ndarray]:
        for i, value in enumerate(args):
            if value is not None:
                self.args[i][...] = value
        self._eval()
        return self.res


def newton(fn: NumericFunction, unknown: int, increment: int, z0: np.ndarray, scale, tol: float, max_iter: int):
    """Newton on input ``unknown`` of ``fn``, whose output ``increment`` is the Newton increment; the other
    inputs are set by the caller.  Stops when max |dz / scale| < tol.  Returns (z, iterations, status)."""
    z = np.array(z0, dtype=float)
    for it in range(1, max_iter + 1):
        fn.set(unknown, z)
        dz = fn()[increment]
        if not np.all(np.isfinite(dz)):
            return z, it, Status.NEWTON_FAILED
        z += dz
        if float(np.max(np.abs(dz / scale), initial=0.0)) < tol:
            return z, it, Status.CONVERGED
    return z, max_iter, Status.NEWTON_FAILED
