"""Statics: minimise the total potential energy with IPOPT (exact sparse Hessian), or Newton on R = 0.

Both work in scaled variables ``z = x / d`` (``d`` = beam length for positions, 1 for
gradients) on the scaled objective ``s * Pi`` with ``s = L / (E I)``: a scaled gradient of 1 is then a
generalised force of ``E I / L^2``, the force that bends the beam by about its length.  Raw ANCF energies
(E = 2e11 Pa) leave IPOPT far from its tolerances; scaled, it stops on ``tol`` in a few iterations.

A solver is a frozen options object; ``prepare(model)`` builds its casadi objects once, and the
prepared solver is reused for every load step (the load factor is a parameter of the graphs).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..model import Model
from ..solution import SolveError, StaticSolution, Status, StepResult


def _scaling(model: Model) -> tuple[np.ndarray, float]:
    beam = model.beam
    d = model.x_scale
    s = beam.length / (model.material.E * beam.second_moment)
    return d, s


class _Recorder(ca.Callback):
    """IPOPT iteration callback that stores the iterates."""

    def __init__(self, name: str, nx: int, np_: int):
        ca.Callback.__init__(self)
        self.nx, self.np_ = nx, np_
        self.iterates: list[np.ndarray] = []
        self.construct(name, {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n == "lam_p":
            return ca.Sparsity.dense(self.np_)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.iterates.append(np.asarray(arg[0]).ravel().copy())
        return [0]


@dataclass(frozen=True)
class Ipopt:
    """IPOPT on the scaled total potential with the exact assembled Hessian.

    ``tol`` is IPOPT's (scaled) tolerance on the gradient; ``record_history`` stores every iterate.
    """

    tol: float = 1e-10
    max_iter: int = 200
    linear_solver: str = "mumps"
    print_level: int = 0
    record_history: bool = False

    def prepare(self, model: Model) -> PreparedIpopt:
        if not model.conservative:
            raise ValueError(
                "loads: a non-conservative load (moment formulation 'eq22') has no potential to "
                "minimise; use Newton() or the 'rotation' moment formulation"
            )
        return PreparedIpopt(self, model)


class PreparedIpopt:
    def __init__(self, options: Ipopt, model: Model):
        self.options, self.model = options, model
        f = model.functions
        d, s = _scaling(model)
        self.d, self.s = d, s
        z = ca.MX.sym("z", model.n_free)
        p = ca.MX.sym("p", 4)  # [lam, E, nu, k_s]
        lam, mat = p[0], p[1:]
        x = ca.DM(d) * z
        D = ca.diag(ca.DM(d))
        t, pm = 0.0, ca.DM(model.p_default)  # statics: t = 0, the parameters at their defaults
        obj = s * f.potential(x, lam, mat, t, pm)
        grad = s * (D @ f.residual(x, lam, mat, t, pm))
        hess = s * (D @ f.tangent(x, lam, mat, t, pm) @ D)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", 0)
        grad_f = ca.Function("nlp_grad_f", [z, p], [obj, grad], ["x", "p"], ["f", "grad_f_x"])
        hess_lag = ca.Function(
            "nlp_hess_l",
            [z, p, lam_f, lam_g],
            [ca.triu(lam_f * hess)],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )
        opts = {
            "grad_f": grad_f,
            "hess_lag": hess_lag,
            "print_time": False,
            "ipopt.tol": options.tol,
            "ipopt.acceptable_iter": 0,
            "ipopt.max_iter": options.max_iter,
            "ipopt.print_level": options.print_level,
            "ipopt.linear_solver": options.linear_solver,
            "ipopt.sb": "yes",
        }
        self.recorder = None
        if options.record_history:
            self.recorder = _Recorder("ipopt_history", model.n_free, 4)
            opts["iteration_callback"] = self.recorder
        self.solver = ca.nlpsol("statics", "ipopt", {"x": z, "p": p, "f": obj}, opts)  # type: ignore[dict-item,arg-type]

    def solve(self, x0: np.ndarray, lam: float) -> StepResult:
        m = self.model
        z0 = np.asarray(x0) / self.d
        if self.recorder is not None:
            self.recorder.iterates.clear()
        try:
            out = self.solver(x0=z0, p=[lam, *m.mat])
        except RuntimeError as exc:
            return StepResult(np.asarray(x0), Status.SOLVER_ERROR, 0, str(exc))
        stats = self.solver.stats()
        x = self.d * np.asarray(out["x"]).ravel()
        ret = stats.get("return_status", "")
        iters = int(stats.get("iter_count", 0))
        if stats.get("success", False) and np.all(np.isfinite(x)):
            status = Status.CONVERGED
        elif ret == "Maximum_Iterations_Exceeded":
            status = Status.MAX_ITERATIONS
        elif not np.all(np.isfinite(x)) or "Diverg" in ret:
            status = Status.DIVERGED
        else:
            status = Status.SOLVER_ERROR
        history = ()
        if self.recorder is not None:
            history = tuple(self.d * it for it in self.recorder.iterates)
        return StepResult(x, status, iters, f"IPOPT: {ret}", history)


@dataclass(frozen=True)
class Newton:
    """Newton's method on the residual with sparse LU; optional backtracking on the residual norm.

    Converged when the scaled residual ``s * d * R`` (the quantity IPOPT's ``tol`` bounds) is below ``tol``,
    or when the scaled Newton step ``dx / d`` is below ``xtol`` (the residual is then at its round-off floor).
    """

    tol: float = 1e-10
    xtol: float = 1e-10
    max_iter: int = 50
    line_search: bool = False
    record_history: bool = False

    def prepare(self, model: Model) -> PreparedNewton:
        return PreparedNewton(self, model)


@dataclass
class PreparedNewton:
    options: Newton
    model: Model
    d: np.ndarray = field(init=False)
    s: float = field(init=False)

    def __post_init__(self):
        self.d, self.s = _scaling(self.model)
        self.step = self.model.functions.newton_step
        self.residual = self.model.functions.residual

    def _norm(self, r) -> float:
        return float(np.max(np.abs(self.s * self.d * np.asarray(r).ravel()), initial=0.0))

    def solve(self, x0: np.ndarray, lam: float) -> StepResult:
        opt, mat = self.options, self.model.mat
        x = np.asarray(x0, dtype=float).copy()
        history = [x.copy()] if opt.record_history else []
        t, p = 0.0, self.model.p_default
        r, dx = self.step(x, lam, mat, t, p)
        norm = self._norm(r)
        for it in range(opt.max_iter + 1):
            if not math.isfinite(norm):
                return StepResult(x, Status.DIVERGED, it, "non-finite residual", tuple(history))
            if norm <= opt.tol:
                return StepResult(x, Status.CONVERGED, it, f"scaled residual {norm:.2e}", tuple(history))
            if it == opt.max_iter:
                break
            dx = np.asarray(dx).ravel()
            if not np.all(np.isfinite(dx)):
                return StepResult(x, Status.DIVERGED, it, "singular tangent", tuple(history))
            step = float(np.max(np.abs(dx / self.d), initial=0.0))
            if step <= opt.xtol:
                x = x + dx
                if opt.record_history:
                    history.append(x.copy())
                return StepResult(
                    x, Status.CONVERGED, it + 1, f"scaled step {step:.2e}, residual {norm:.2e}", tuple(history)
                )
            t = 1.0
            while True:
                x_new = x + t * dx
                r_new, dx_new = self.step(x_new, lam, mat, t, p)
                norm_new = self._norm(r_new)
                if not opt.line_search or norm_new < norm or t < 1e-3 or norm < 1e3 * opt.tol:
                    break
                t /= 2
            x, r, dx, norm = x_new, r_new, dx_new, norm_new
            if opt.record_history:
                history.append(x.copy())
        return StepResult(x, Status.MAX_ITERATIONS, opt.max_iter, f"scaled residual {norm:.2e}", tuple(history))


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
) -> StaticSolution:
    """Equilibrium of ``model`` at load factor ``lam``, starting from the equilibrium ``x0`` at ``lam0``
    (default: the unloaded reference).

    The load is applied in ``steps`` equal increments from ``lam0``; an increment whose solve fails is halved (at most
    ``max_halvings`` times in a row), so large loads reach their full value.  Returns a
    :class:`StaticSolution`; raises :class:`SolveError` (carrying the partial solution) on failure unless
    ``raise_on_failure`` is false.  ``prepared`` reuses a solver prepared for this model.
    """
    if steps < 1:
        raise ValueError(f"steps: must be >= 1, got {steps}")
    if not math.isfinite(lam):
        raise ValueError(f"lam: must be finite, got {lam}")
    solver = solver or Ipopt()
    t0 = time.perf_counter()
    prepared = prepared or solver.prepare(model)
    build_s = time.perf_counter() - t0
    x = np.zeros(model.n_free) if x0 is None else np.asarray(x0, dtype=float).copy()
    t0 = time.perf_counter()
    lam_c, inc, halvings, iters = float(lam0), (lam - lam0) / steps, 0, 0
    accepted: list[float] = []
    history: list[np.ndarray] = []
    status, detail = Status.CONVERGED, ""
    while abs(lam - lam_c) > 1e-14 * max(1.0, abs(lam)):
        target = lam_c + inc
        if (inc > 0 and target > lam) or (inc < 0 and target < lam):
            target = lam
        res = prepared.solve(x, target)
        iters += res.iterations
        history.extend(res.history)
        if res.status.ok:
            x, lam_c, halvings = res.x, target, 0
            accepted.append(target)
            continue
        status, detail = res.status, res.detail
        halvings += 1
        if halvings > max_halvings:
            status = Status.STEP_TOO_SMALL
            detail = f"last failure at lam = {target:g}: {res.status.value} ({res.detail})"
            break
        inc /= 2
        status = Status.CONVERGED
    sol = StaticSolution(
        model, x, lam_c, status, iters, build_s, time.perf_counter() - t0, tuple(accepted), tuple(history), detail
    )
    if not status.ok and raise_on_failure:
        raise SolveError(status, f"reached lam = {lam_c:g} of {lam:g}; {detail}", sol)
    return sol
