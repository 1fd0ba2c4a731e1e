"""Statics: minimise the total potential energy with IPOPT (exact sparse Hessian), or Newton on R = 0.

Both work in scaled variables ``z = x / d`` (``d`` = beam length for positions, 1 for
gradients) on the scaled objective ``s * Pi`` with ``s = L / (E I)``: a scaled gradient of 1 is then a
generalised force of ``E I / L^2``, the force that bends the beam by about its length.  Raw ANCF energies
(E = 2e11 Pa) leave IPOPT far from its tolerances; scaled, it stops on ``tol`` in a few iterations
(:mod:`ancf_casadi.diagnostics.scaling`).  The Newton step Function is built in :mod:`.newton_step`.

A solver is a frozen options object; ``prepare(model)`` builds its casadi objects once, and the
prepared solver is reused for every load step (the load factor is a parameter of the graphs).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ancf_casadi import diagnostics
from ancf_casadi.assembly.model import Model
from ancf_casadi.diagnostics.scaling import scaled_norm, scaling
from ancf_casadi.kernels.compiled import FastCall
from ancf_casadi.results.solution import StaticSolution
from ancf_casadi.solvers.ipopt import Ipopt, PreparedIpopt, roundoff_floor
from ancf_casadi.solvers.newton_step import early_linsol, step_function
from ancf_casadi.solvers.refine import refined_step
from ancf_casadi.status import SolveError, Status, StepResult

__all__ = ["Ipopt", "Newton", "PreparedIpopt", "PreparedNewton", "Stepping", "roundoff_floor", "solve_static"]


LINEAR_SOLVERS = ("auto", "ldl", "csparse", "qr")
# a step may accept where the residual is above tol but at most this (scaled), this fraction of the initial
# residual (the load: round-off grows with the forces), or the round-off floor estimate of the mesh
STEP_RESIDUAL_BOUND, STEP_RESIDUAL_RELATIVE = 1e-6, 1e-8
# the step has stalled at its own round-off: this many steps in a row that shrink by less than STALL_RATIO,
# each below STALL_RELATIVE of the largest scaled coordinate
STALL_STEPS, STALL_RATIO, STALL_RELATIVE = 3, 0.5, 1e-8


@dataclass(frozen=True)
class Newton:
    """Newton's method on the residual with a sparse factorisation; optional backtracking on the residual norm.

    Converged (:attr:`StepResult.criterion`) on ``"residual"`` when the scaled residual ``s * d * R`` (the quantity
    IPOPT's ``tol`` bounds) is below ``tol``; on ``"step"`` when the scaled Newton step ``dx / d`` is below
    ``xtol``, or on ``"stalled step"`` when it has stopped shrinking at its own round-off level (below 1e-8 of the
    largest scaled coordinate) — both only where the residual is within ``max(tol, 1e-6)``, 1e-8 of the initial
    residual or the round-off floor of the mesh (:func:`ancf_casadi.diagnostics.roundoff_estimate`). On long slender
    meshes the floor exceeds ``tol``: the residual cannot verify the solution, the step can (measured: 10^4 to 5 x
    10^4 ``cable`` elements end on the tip of 10^3 elements to 1e-10).

    ``linear_solver``: ``"ldl"`` (sparse LDL^T, no pivoting: for the symmetric tangent of conservative loads;
    it exploits the symmetry and skips the LU's pivoting, see ``benchmarks/bench_static_scaling.py``; accurate
    to 5 x 10^4 ``cable`` elements, where the LU's pivoting leaves a step of noise beyond 10^4), ``"csparse"``
    (sparse LU), ``"qr"``; ``"auto"`` is ``"ldl"`` for conservative loads and ``"csparse"`` otherwise.  A solve
    on ``"ldl"`` that fails is repeated on ``"csparse"`` (an indefinite tangent, e.g. past a limit point).
    """

    tol: float = 1e-10
    xtol: float = 1e-10
    max_iter: int = 50
    line_search: bool = False
    record_history: bool = False
    linear_solver: str = "auto"

    def __post_init__(self) -> None:
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver: must be one of {', '.join(LINEAR_SOLVERS)}, got {self.linear_solver!r}")

    def prepare(self, model: Model) -> PreparedNewton:
        return PreparedNewton(self, model)


@dataclass
class PreparedNewton:
    options: Newton
    model: Model
    d: np.ndarray = field(init=False)
    s: float = field(init=False)

    def __post_init__(self):
        self.d, self.s = scaling(self.model)
        solver = self.options.linear_solver
        if solver == "auto":
            solver = "ldl" if self.model.conservative else "csparse"
        self.linear_solver = solver
        linsol = early_linsol(self.model, solver)
        self.residual = self.model.functions.residual
        # numpy in, numpy out through casadi's buffers: no DM conversion per iteration
        self.step = FastCall(step_function(self.model, solver, linsol))
        self._fallback: FastCall | None = None
        try:
            self.floor = diagnostics.roundoff_estimate(self.model)
        except (AttributeError, ValueError, RuntimeError, IndexError):  # a model the one-element estimate cannot read
            self.floor = 0.0
        self._accept = max(self.options.tol, STEP_RESIDUAL_BOUND, self.floor)
        if (
            solver == "ldl"
        ):  # long slender cable meshes: the step refined in extended precision (ancf_casadi.solvers.refine)
            self.step = refined_step(self.model, self.step, self.floor)

    def _norm(self, r) -> float:
        return scaled_norm(r, self.d, self.s)

    def solve(self, x0: np.ndarray, lam: float) -> StepResult:
        res = self._solve(self.step, x0, lam)
        if res.status.ok or self.linear_solver != "ldl":
            return res
        if self._fallback is None:
            self._fallback = FastCall(self.model.functions.newton_step)
        again = self._solve(self._fallback, x0, lam)
        return again if again.status.ok else res

    def _solve(self, call, x0: np.ndarray, lam: float) -> StepResult:
        opt, mat = self.options, self.model.mat
        x = np.asarray(x0, dtype=float).copy()
        history = [x.copy()] if opt.record_history else []
        tm, p = 0.0, self.model.p_default  # statics: time 0, the parameters at their defaults

        def result(status, it, detail, criterion="", norm=math.nan):
            return StepResult(x, status, it, detail, tuple(history), criterion, norm)

        try:
            r, dx = call(x, lam, mat, tm, p)
        except RuntimeError as exc:
            return result(Status.SOLVER_ERROR, 0, f"singular tangent ({_first_line(exc)})")
        norm = self._norm(r)
        accept = max(self._accept, STEP_RESIDUAL_RELATIVE * norm) if math.isfinite(norm) else self._accept
        steps: list[float] = []
        for it in range(opt.max_iter + 1):
            if not math.isfinite(norm):
                return result(Status.DIVERGED, it, "non-finite residual", norm=norm)
            if norm <= opt.tol:
                return result(Status.CONVERGED, it, f"scaled residual {norm:.2e}", "residual", norm)
            if it == opt.max_iter:
                break
            dx = np.array(dx, dtype=float).ravel()  # a copy: the call's buffers are reused by the next call
            if not np.all(np.isfinite(dx)):
                return result(Status.DIVERGED, it, "singular tangent", norm=norm)
            step = float(np.max(np.abs(dx / self.d), initial=0.0))
            steps.append(step)
            if norm <= accept and (step <= opt.xtol or self._stalled(steps, x)):
                criterion = "step" if step <= opt.xtol else "stalled step"
                x = x + dx
                if opt.record_history:
                    history.append(x.copy())
                detail = f"{criterion} {step:.2e}, scaled residual {norm:.2e} (round-off floor about {self.floor:.1e})"
                return result(Status.CONVERGED, it + 1, detail, criterion, norm)
            t = 1.0
            while True:
                x_new = x + t * dx
                try:
                    r_new, dx_new = call(x_new, lam, mat, tm, p)
                except RuntimeError as exc:
                    return result(Status.SOLVER_ERROR, it + 1, f"singular tangent ({_first_line(exc)})", norm=norm)
                norm_new = self._norm(r_new)
                if not opt.line_search or norm_new < norm or t < 1e-3 or norm < 1e3 * opt.tol:
                    break
                t /= 2
            x, r, dx, norm = x_new, r_new, dx_new, norm_new
            if opt.record_history:
                history.append(x.copy())
        return result(Status.MAX_ITERATIONS, opt.max_iter, f"scaled residual {norm:.2e}", norm=norm)

    def _stalled(self, steps: list[float], x: np.ndarray) -> bool:
        """The last steps no longer shrink and are round-off of the coordinates."""
        if len(steps) <= STALL_STEPS:
            return False
        scale = float(np.max(np.abs(x / self.d), initial=0.0))
        recent = steps[-STALL_STEPS - 1 :]
        shrinking = any(b < STALL_RATIO * a for a, b in zip(recent, recent[1:], strict=False))
        return not shrinking and max(recent[1:]) <= STALL_RELATIVE * scale


def _first_line(exc: Exception) -> str:
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1] if lines else type(exc).__name__


@dataclass(frozen=True)
class Stepping:
    """Load-step control of :func:`solve_static`: every solve ends in bounded time.

    Args:
        min_increment: the smallest load increment, relative to the load span ``|lam - lam0|`` (default
            1e-6); a failed step whose halved increment falls below it ends the solve (``step_too_small``).
        max_steps: at most this many corrector solves, accepted and rejected together (default 1000).
        max_time: wall-time bound in seconds for the whole load path (default 600), checked between
            solves; ``None`` for no bound.  One IPOPT solve is bounded by :attr:`Ipopt.max_time`, one
            Newton solve by its ``max_iter``.
        grow: after two accepted steps in a row the increment grows by this factor (default 2), up to
            the initial ``(lam - lam0) / steps``, so that one hard step does not slow the rest of the path.
    """

    min_increment: float = 1e-6
    max_steps: int = 1000
    max_time: float | None = 600.0
    grow: float = 2.0

    def __post_init__(self) -> None:
        if not (_is_number(self.min_increment) and 0 < self.min_increment < 1):
            raise ValueError(f"min_increment: must lie in (0, 1), got {self.min_increment!r}")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ValueError(f"max_steps: must be a positive integer, got {self.max_steps!r}")
        if self.max_time is not None and not (_is_number(self.max_time) and self.max_time > 0):
            raise ValueError(f"max_time: must be a positive number of seconds or None, got {self.max_time!r}")
        if not (_is_number(self.grow) and self.grow >= 1):
            raise ValueError(f"grow: must be a number >= 1, got {self.grow!r}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_call(model, solver, lam, lam0, steps, max_halvings, x0, prepared) -> None:
    if not isinstance(solver, (Ipopt, Newton)):
        hint = " (e.g. ac.Ipopt() or ac.Newton())" if isinstance(solver, str) else ""
        raise ValueError(f"solver: expected an Ipopt or Newton options object{hint}, got {solver!r}")
    for name, v in (("lam", lam), ("lam0", lam0)):
        if not _is_number(v):
            raise ValueError(f"{name}: must be a finite number, got {v!r}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps: must be >= 1, got {steps}")
    if isinstance(max_halvings, bool) or not isinstance(max_halvings, int) or max_halvings < 0:
        raise ValueError(f"max_halvings: must be a non-negative integer, got {max_halvings!r}")
    if x0 is not None:
        x = np.asarray(x0, dtype=float)
        if x.shape != (model.n_free,) or not np.all(np.isfinite(x)):
            raise ValueError(f"x0: must be {model.n_free} finite free displacements, got shape {x.shape}")
    if prepared is not None and getattr(prepared, "model", None) is not model:
        raise ValueError("prepared: was prepared for another model")


def solve_static(
    model: Model,
    solver: Ipopt | Newton | None = None,
    lam: float = 1.0,
    x0=None,
    steps: int = 1,
    max_halvings: int = 10,
    raise_on_failure: bool = True,
    prepared=None,
    lam0: float = 0.0,
    stepping: Stepping | None = None,
) -> StaticSolution:
    """Equilibrium of ``model`` at load factor ``lam``, starting from the equilibrium ``x0`` at ``lam0``
    (default: the unloaded reference).

    The load is applied in ``steps`` equal increments from ``lam0``; an increment whose solve fails is halved (at most
    ``max_halvings`` times in a row, and never below ``stepping.min_increment``) and grows again after easy
    steps, so large loads reach their full value; ``stepping`` (:class:`Stepping`) bounds the number of solves
    and the wall time.  Before any graph is built the supports are checked for free rigid-body motions and the
    size of the problem against this machine (:mod:`ancf_casadi.diagnostics`).  Returns a
    :class:`StaticSolution`; raises :class:`SolveError` (carrying the partial solution) on failure unless
    ``raise_on_failure`` is false.  ``prepared`` reuses a solver prepared for this model.
    """
    solver = Ipopt() if solver is None else solver
    stepping = Stepping() if stepping is None else stepping
    if not isinstance(stepping, Stepping):
        raise ValueError(f"stepping: expected a Stepping options object, got {stepping!r}")
    _check_call(model, solver, lam, lam0, steps, max_halvings, x0, prepared)
    t0 = time.perf_counter()
    if prepared is None:
        diagnostics.check_size(model, load_steps=steps)
        diagnostics.check_supports(model)
        floor = diagnostics.check_precision(model, solver)
        prepared = solver.prepare(model)
    else:
        floor = getattr(prepared, "floor", math.nan)
    build_s = time.perf_counter() - t0
    x = np.zeros(model.n_free) if x0 is None else np.asarray(x0, dtype=float).copy()
    t0 = time.perf_counter()
    span = abs(lam - lam0)
    inc0 = (lam - lam0) / steps
    min_inc = stepping.min_increment * span
    lam_c, inc, halvings, successes, iters, solves = float(lam0), inc0, 0, 0, 0, 0
    accepted: list[float] = []
    history: list[np.ndarray] = []
    status, detail = Status.CONVERGED, ""
    criterion, residual = "", math.nan
    while abs(lam - lam_c) > 1e-14 * max(1.0, abs(lam)):
        if solves >= stepping.max_steps:
            status, detail = Status.MAX_ITERATIONS, f"max_steps: {solves} load steps without reaching the load"
            break
        if stepping.max_time is not None and time.perf_counter() - t0 > stepping.max_time:
            status, detail = Status.MAX_ITERATIONS, f"max_time: wall-time bound of {stepping.max_time:g} s reached"
            break
        target = lam_c + inc
        if (inc > 0 and target > lam - 0.5 * min_inc) or (inc < 0 and target < lam + 0.5 * min_inc):
            target = lam
        res = prepared.solve(x, target)
        solves += 1
        iters += res.iterations
        history.extend(res.history)
        if res.status.ok:
            x, lam_c, halvings = res.x, target, 0
            criterion, residual = res.criterion, res.residual
            accepted.append(target)
            successes += 1
            if successes >= 2:
                inc = math.copysign(min(abs(inc) * stepping.grow, abs(inc0)), inc0)
            continue
        successes = 0
        halvings += 1
        inc = (target - lam_c) / 2  # half the step that failed (the last one may have been shortened)
        if halvings > max_halvings or abs(inc) < min_inc:
            why = f"{max_halvings} halvings in a row" if halvings > max_halvings else "the minimum increment"
            status = Status.STEP_TOO_SMALL
            detail = f"{why}; last failure at lam = {target:g}: {res.status.value} ({res.detail})"
            break
    sol = StaticSolution(
        model,
        x,
        lam_c,
        status,
        iters,
        build_s,
        time.perf_counter() - t0,
        tuple(accepted),
        tuple(history),
        detail,
        criterion,
        residual,
        floor,
    )
    if not status.ok and raise_on_failure:
        raise SolveError(status, f"reached lam = {lam_c:g} of {lam:g}; {detail}", sol)
    return sol
