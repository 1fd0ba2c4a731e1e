"""Pseudo-arc-length continuation of a small dense system ``F(z, lam) = 0`` (``n`` equations, ``n`` unknowns and
the load ``lam``): the equilibrium paths of the shooting references (:mod:`.chain`), through limit points.

Independent of the ANCF continuation (:mod:`ancf_casadi.solvers.continuation`): the unknowns here are the few
shooting unknowns of a rod, not the coordinates of a mesh.  ``y = (z, lam)`` is continued in the Euclidean arc
length (the caller scales z and lam to order one).  The predictor is the unit tangent (the null vector of
``dF/dy``, oriented along the previous one), the corrector Newton on ``[F(y); t . (y - y_pred)] = 0``, and the
step grows when the corrector needs at most ``target_iterations`` and halves when it fails.  A limit point
(``lam`` turns: the lam-component of the tangent changes sign) is refined by Newton on ``[F; det F_z] = 0``.

``det F_z`` vanishes where the linearised problem has a non-trivial solution, which for a conservative rod is
where its tangent stiffness is singular; ``stable`` marks the points where it has the sign it has in the
unloaded state (the unloaded structure is stable and each limit point passes one eigenvalue through zero, so
this holds along paths whose only singular points are limit points, as in the structures of :mod:`.structures`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class PathOptions:
    """Step control of :func:`trace` (arc length in the scaled ``y = (z, lam)``); the path stops when lam leaves
    ``[lam_min, lam_max]``, after ``max_steps`` points, or when the caller's ``stop(y)`` says so."""

    ds: float = 0.05
    ds_min: float = 1e-7
    ds_max: float = 0.25
    lam_min: float = -math.inf
    lam_max: float = math.inf
    max_steps: int = 4000
    tol: float = 1e-12
    max_iter: int = 12
    target_iterations: int = 4

    def __post_init__(self) -> None:
        for name in ("ds", "ds_min", "ds_max", "tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a positive number, got {v!r}")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise ValueError(f"ds: must lie in [ds_min, ds_max] = [{self.ds_min}, {self.ds_max}], got {self.ds}")
        if not self.lam_min < self.lam_max:
            raise ValueError(f"lam_min: must be below lam_max, got {self.lam_min} >= {self.lam_max}")


@dataclass(frozen=True)
class SmallPath:
    """Points ``y = (z, lam)`` (rows) along the path, their stability, and the refined limit points (rows of
    ``limits``, in path order)."""

    y: np.ndarray
    stable: np.ndarray
    limits: np.ndarray

    @property
    def lam(self) -> np.ndarray:
        return self.y[:, -1]


def _det(a):
    """Determinant by cofactors (casadi's det of an MX is not differentiable; n is small)."""
    n = a.shape[0]
    if n == 1:
        return a[0, 0]
    rest = list(range(1, n))
    return sum((-1) ** j * a[0, j] * _det(a[rest, [k for k in range(n) if k != j]]) for j in range(n))


class _System:
    """F, its Jacobian, and the limit-point system, from one casadi Function ``y -> F`` (built once)."""

    def __init__(self, residual: ca.Function) -> None:
        expanded = residual.expand()  # the RK4 loops unrolled: a scalar graph, without MX's per-node dispatch
        y = ca.SX.sym("y", residual.size1_in(0))
        f = expanded(y)
        self.n = f.size1()
        self.fj = ca.Function("fj", [y], [f, ca.jacobian(f, y)])
        self._limit: ca.Function | None = None
        self._y, self._f = y, f

    def limit(self, y: np.ndarray):
        if self._limit is None:  # built on the first limit point only (second derivatives)
            jac = ca.jacobian(self._f, self._y)
            g = ca.vertcat(self._f, _det(jac[:, : self.n]))
            self._limit = ca.Function("limit", [self._y], [g, ca.jacobian(g, self._y)])
        return self._limit(y)

    def eval(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f, j = self.fj(y)
        return np.asarray(f).ravel(), np.asarray(j)

    def det(self, y: np.ndarray) -> float:
        return float(np.linalg.det(self.eval(y)[1][:, : self.n]))

    def tangent(self, y: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
        j = self.eval(y)[1]
        t = np.linalg.svd(j)[2][-1]
        if previous is None:
            return t if t[-1] >= 0 else -t
        return t if t @ previous >= 0 else -t

    def correct(self, y_pred: np.ndarray, t: np.ndarray, tol: float, max_iter: int) -> tuple[np.ndarray | None, int]:
        y = y_pred.copy()
        for it in range(1, max_iter + 1):
            f, j = self.eval(y)
            r = np.concatenate([f, [t @ (y - y_pred)]])
            dy = np.linalg.solve(np.vstack([j, t]), -r)
            y = y + dy
            if not np.all(np.isfinite(y)):
                return None, it
            if np.max(np.abs(dy)) <= tol:
                return y, it
        return None, max_iter

    def refine_limit(self, y: np.ndarray, tol: float, max_iter: int) -> np.ndarray | None:
        """Newton on [F; det F_z] = 0 from y (the unknowns are n + 1, the equations n + 1)."""
        for _ in range(max_iter):
            g, jg = self.limit(y)
            g, jg = np.asarray(g).ravel(), np.asarray(jg)
            scale = max(1.0, float(np.max(np.abs(jg[-1]))))  # det has its own units
            g[-1] /= scale
            jg[-1] /= scale
            dy = np.linalg.solve(jg, -g)
            y = y + dy
            if not np.all(np.isfinite(y)):
                return None
            if np.max(np.abs(dy)) <= tol:
                return y
        return None


def solve_point(residual: ca.Function, y0, tol: float = 1e-12, max_iter: int = 30) -> np.ndarray:
    """Newton on ``F(z, lam) = 0`` in z at the fixed lam of ``y0``; raises RuntimeError if it fails."""
    system = _System(residual)
    y = np.asarray(y0, dtype=float).copy()
    for _ in range(max_iter):
        f, j = system.eval(y)
        dz = np.linalg.solve(j[:, : system.n], -f)
        y[: system.n] += dz
        if np.max(np.abs(dz)) <= tol:
            return y
    raise RuntimeError("y0: Newton on the shooting unknowns did not converge")


def trace(
    residual: ca.Function,
    y0,
    options: PathOptions | None = None,
    stop: Callable[[np.ndarray], bool] | None = None,
) -> SmallPath:
    """Continue ``F(y) = 0`` from the equilibrium ``y0`` (with lam = ``y0[-1]``) in the direction of rising lam.

    ``residual`` is a casadi Function of one input ``y`` (n + 1) with one output ``F`` (n).  Raises
    RuntimeError when the step falls below ``ds_min``.
    """
    opt = options or PathOptions()
    system = _System(residual)
    y = np.asarray(y0, dtype=float).copy()
    if y.size != system.n + 1:
        raise ValueError(f"y0: needs {system.n + 1} entries (the unknowns and lam), got {y.size}")
    det0 = system.det(y)
    points, stable, limits = [y], [True], []
    t = system.tangent(y, None)
    ds = opt.ds
    while len(points) < opt.max_steps:
        new, its = system.correct(y + ds * t, t, opt.tol, opt.max_iter)
        if new is None or np.linalg.norm(new - y) > 2 * ds:
            ds /= 2
            if ds < opt.ds_min:
                raise RuntimeError(f"ds: the arc-length step fell below ds_min = {opt.ds_min} at lam = {y[-1]:.6g}")
            continue
        t_new = system.tangent(new, t)
        if t_new[-1] * t[-1] < 0:  # lam turned between y and new
            guess = y + (new - y) * t[-1] / (t[-1] - t_new[-1])
            lim = system.refine_limit(guess, opt.tol, opt.max_iter)
            if lim is not None:
                limits.append(lim)
        y, t = new, t_new
        points.append(y)
        stable.append(bool(np.sign(system.det(y)) == np.sign(det0)))
        if its <= opt.target_iterations:
            ds = min(1.5 * ds, opt.ds_max)
        if not opt.lam_min <= y[-1] <= opt.lam_max or (stop is not None and stop(y)):
            break
    return SmallPath(
        y=np.array(points),
        stable=np.array(stable),
        limits=np.array(limits).reshape(-1, system.n + 1),
    )
