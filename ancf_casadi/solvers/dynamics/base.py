"""What every integrator shares: the state of a run, the outcome of a step, the Newton loop and the
buffered evaluation of a casadi Function on numpy arrays (the protocols are in :mod:`.protocols`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ancf_casadi.kernels.blas import single_threaded
from ancf_casadi.kernels.compiled import COMPILED, INTERPRETED, CompileOptions, compile_functions
from ancf_casadi.status import Status

# the linear solve of a compiled step: code-generatable (csparse is not); see benchmarks/README.md
COMPILED_LINSOL = "qr"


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


class NumericFunction:
    """Evaluates a casadi Function on preallocated numpy buffers: ``set`` the inputs, call, read the
    outputs (overwritten by the next call; copy what you keep).  No DM conversion per call.  Functions
    with the same inputs can share their input buffers (``args``)."""

    def __init__(self, f: ca.Function, args: list[np.ndarray] | None = None):
        self.function = f
        self._buf, self._eval = f.buffer()
        self.args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())] if args is None else args
        self.res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        for i, a in enumerate(self.args):
            if f.nnz_in(i) != f.numel_in(i) or a.size != f.nnz_in(i):
                raise ValueError(f"{f.name()}: input {i} is not a dense vector of {a.size} values")
            self._buf.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]
        for i, r in enumerate(self.res):
            if f.nnz_out(i) != f.numel_out(i):
                raise ValueError(f"{f.name()}: output {i} is not dense")
            self._buf.set_res(i, memoryview(r))  # type: ignore[call-arg, arg-type]

    def set(self, i: int, value) -> None:
        self.args[i][...] = value

    def set_all(self, *args) -> None:
        """Set the inputs in order; ``None`` leaves one as it is."""
        for i, value in enumerate(args):
            if value is not None:
                self.args[i][...] = value

    def __call__(self, *args) -> list[np.ndarray]:
        self.set_all(*args)
        self._eval()
        return self.res


class NewtonFunctions:
    """An implicit step on one input list: the step Function ``(res, dx)`` with K dx = -res, and, for
    modified Newton, the residual alone and the dense Jacobian, sharing the input buffers.  Input 0 is the
    unknown.

    With ``compiled`` (the model's :class:`~ancf_casadi.kernels.compiled.CompileOptions`) the three Functions are
    generated as C in one library (cached on disk) and the linear solve is ``linsol``, by default casadi's
    sparse QR (``csparse`` cannot be generated; ``ldl`` needs a symmetric Jacobian); where compiling fails
    they run interpreted with the sparse LU.  ``path`` says which ran, ``compile_s`` what compiling cost
    (0 on a cache hit)."""

    def __init__(
        self,
        name: str,
        inputs: list,
        names: list[str],
        res: ca.MX,
        jac: ca.MX,
        compiled: CompileOptions | None = None,
        linsol: str = COMPILED_LINSOL,
    ):
        self.n = int(res.numel())
        self.path, self.compile_s, self.reason = INTERPRETED, 0.0, ""
        fns = self._functions(name, inputs, names, res, jac, "csparse" if compiled is None else linsol)
        self._interpreted_residual = fns[1]  # for graphs that differentiate the residual (residual_function)
        if compiled is not None:
            parts = compile_functions(list(fns), compiled)
            if parts[0].compiled:
                fns = tuple(p.function for p in parts)  # type: ignore[assignment]
                self.path, self.compile_s = COMPILED, parts[0].compile_s
            else:
                self.reason = parts[0].reason
                fns = self._functions(name, inputs, names, res, jac, "csparse")
        self.function, self._residual, self.jacobian_function = fns
        self.full = NumericFunction(self.function)
        self._res: NumericFunction | None = None
        self._jac: NumericFunction | None = None

    @staticmethod
    def _functions(name, inputs, names, res, jac, linsol: str) -> tuple[ca.Function, ca.Function, ca.Function]:
        dx = -ca.solve(jac, res, linsol)
        return (
            ca.Function(name, inputs, [res, dx], names, ["res", "dx"]),
            ca.Function(f"{name}_residual", inputs, [res], names, ["res"]),
            ca.Function(f"{name}_jacobian", inputs, [ca.densify(jac)], names, ["jac"]),
        )

    @property
    def residual_function(self) -> ca.Function:
        """The residual Function for graphs that differentiate it (rootfinders, optimal control): the
        interpreted one, compiled or not.  The compiled library ships no derivatives, and wrapped with the
        interpreted derivatives (:func:`~ancf_casadi.kernels.compiled.with_derivatives`) every derivative goes
        through the full Jacobian w.r.t. every input, which an optimal control's exact Hessians pay at every
        directional derivative."""
        return self._interpreted_residual

    def set_all(self, *args) -> None:
        self.full.set_all(*args)

    def residual(self, z: np.ndarray) -> np.ndarray:
        if self._res is None:
            self._res = NumericFunction(self._residual, self.full.args)
        self._res.set(0, z)
        return self._res()[0]

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        if self._jac is None:
            self._jac = NumericFunction(self.jacobian_function, self.full.args)
        self._jac.set(0, z)
        return self._jac()[0].reshape(self.n, self.n, order="F")


SAFE_STEPS = 20  # solves after a restart that start at the fallback, then the extrapolation is tried again


def safe_start(z0: np.ndarray, fallback: np.ndarray | None, scale) -> float:
    """The scaled distance max |z0 - fallback| / scale that the first Newton increment from ``z0`` must stay
    below for ``z0`` to be kept (0: no fallback, or none needed).

    The alpha family predicts x_{n+1} = x + h v + h^2 a / 2: exact to O(h^3) on a smooth motion, but on a
    fine mesh the consistent accelerations carry the stiff (axial, element-scale) modes that the step does
    not resolve (omega h >> 1), and their extrapolated part h^2 a / 2 can throw Newton out of its basin
    (1000 cable elements of the pendulum at dt = 1e-3 diverge from the second step on).  A first increment
    at least as large as that extrapolated part says so; Newton then restarts from x + h v, which costs one
    iteration where it happens and nothing elsewhere.  After a restart the next :data:`SAFE_STEPS` solves
    of the run start at the fallback (the stiff content stays a while; each restart costs an iteration)."""
    if fallback is None:
        return 0.0
    d = float(abs((z0 - fallback) / scale).max(initial=0.0))
    return d if math.isfinite(d) else 0.0


class Newton:
    """The Newton iteration of one run: full Newton (the exact Jacobian and its sparse LU every iteration,
    in the step Function), or modified Newton (the inverse of a dense Jacobian kept across iterations and
    steps while the increments contract by at least ``contraction`` per iteration, refreshed otherwise and
    whenever the step's coefficients change).  Stops when max |dz / scale| < tol.  Holds the kept Jacobian:
    one per run."""

    def __init__(self, tol: float, max_iter: int, modified: bool = False, contraction: float = 0.25):
        self.tol, self.max_iter, self.modified, self.contraction = tol, max_iter, modified, contraction
        self._inv: np.ndarray | None = None
        self._key: tuple | None = None
        self.jacobians = 0
        self._safe_left = 0  # solves left that start at the fallback after a restart (as the chunks do)

    def solve(
        self, fns: NewtonFunctions, z0: np.ndarray, scale, key: tuple, fallback: np.ndarray | None = None
    ) -> tuple[np.ndarray, int, Status]:
        """Solve for input 0 of ``fns`` (its other inputs set by the caller); ``key`` identifies the
        coefficients of the step's Jacobian (a kept Jacobian with another key is refreshed).

        ``fallback`` is a safer start than ``z0`` (a predictor without its extrapolated part): where the
        first increment from ``z0`` is not smaller than the distance from ``z0`` to ``fallback``, the
        extrapolation did more harm than good and the iteration starts again from ``fallback``
        (:func:`safe_start`)."""
        z = np.array(z0 if fallback is None or self._safe_left <= 0 else fallback, dtype=float)
        self._safe_left -= 1
        jump = safe_start(z, fallback, scale)
        if not self.modified:
            for it in range(1, self.max_iter + 1):
                fns.full.set(0, z)
                dz = fns.full()[1]
                # nan or inf for a non-finite dz (the ndarray method, without np.max's dispatch)
                size = float(abs(dz / scale).max(initial=0.0))
                if jump and it == 1 and not size < jump:
                    z[...] = fallback
                    self._safe_left = SAFE_STEPS
                    continue
                if not math.isfinite(size):
                    return z, it, Status.NEWTON_FAILED
                z += dz
                if size < self.tol:
                    return z, it, Status.CONVERGED
            return z, self.max_iter, Status.NEWTON_FAILED
        with single_threaded():  # a dense matrix-vector product of this size must not wake BLAS threads
            return self._solve_modified(fns, z, scale, key, fallback, jump)

    def _solve_modified(
        self, fns: NewtonFunctions, z: np.ndarray, scale, key: tuple, fallback, jump: float
    ) -> tuple[np.ndarray, int, Status]:
        fresh = False
        if self._inv is None or key != self._key:
            self._refresh(fns, z, key)
            fresh = True
        last = math.inf
        for it in range(1, self.max_iter + 1):
            dz = -(self._inv @ fns.residual(z))
            size = float(abs(dz / scale).max(initial=0.0))
            if jump and it == 1 and not size < jump:
                z[...] = fallback
                self._safe_left = SAFE_STEPS
                continue
            if not math.isfinite(size):
                self._inv = None  # keep no Jacobian of a failed iteration
                return z, it, Status.NEWTON_FAILED
            z += dz
            if size < self.tol:
                return z, it, Status.CONVERGED
            if size > self.contraction * last and not fresh:
                self._refresh(fns, z, key)  # slow: a new Jacobian at the current iterate
                fresh = True
                last = math.inf
            else:
                fresh = False
                last = size
        self._inv = None
        return z, self.max_iter, Status.NEWTON_FAILED

    def _refresh(self, fns: NewtonFunctions, z: np.ndarray, key: tuple) -> None:
        J = fns.jacobian(z)
        self._inv = np.linalg.inv(J) if np.all(np.isfinite(J)) else np.full_like(J, np.nan)
        self._key = key
        self.jacobians += 1
