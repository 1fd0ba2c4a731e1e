"""IPOPT for statics: the scaled total potential with the exact sparse Hessian, a tolerance that follows
the round-off floor of the problem, and every result checked (and polished) on the model's own residual.

See :mod:`ancf_casadi.diagnostics.scaling` for the scaling.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ancf_casadi.diagnostics.scaling import scaled_norm, scaling
from ancf_casadi.solvers.newton_step import step_function
from ancf_casadi.status import Status, StepResult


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

    ``tol`` is the requested (scaled) tolerance on the gradient.  IPOPT is given ``max(tol, floor)`` with
    ``floor = roundoff * eps * max_i sum_j |K_ij|`` for the scaled tangent ``K`` at the reference: the
    round-off of the scaled gradient at scaled displacements of order one.  It grows with the third power
    of the number of elements (the bending stiffness of an element, ``EI / l_e^3``, does): measured on the
    slender ``cable`` cantilever, the residual at Newton's converged point is 6e-11 at 100 elements, 8e-8 at
    1000 and 7e-6 at 4000; below it IPOPT cannot converge and runs to ``max_iter``.

    Every result is then checked on the model's own residual and polished with at most ``polish`` Newton
    steps: it is accepted when the scaled residual is below ``tol`` or the scaled Newton correction below
    ``xtol`` (the residual is then at its round-off floor), or, failing that, when IPOPT converged or its
    point is already within ``max(tol, floor)``.  So a stop next to the solution
    (``Search_Direction_Becomes_Too_Small``, ``Maximum_Iterations_Exceeded`` at a tiny dual infeasibility)
    counts as converged, and the result carries Newton's accuracy.  IPOPT's residual ratios of its linear
    solves (``residual_ratio_max``, ``residual_ratio_singular``) are raised to the same floor: its ratio is not
    relative to the norm of the tangent, so on long meshes its defaults took an accurate solve for a failed one
    (refactorising with a larger pivot tolerance) or for a singular system (regularising it); no second-order
    corrections (there are no constraints to correct).  ``max_time`` bounds one solve in seconds (IPOPT's
    ``max_wall_time``); ``record_history`` stores every IPOPT iterate.  ``ipopt_options`` are passed to IPOPT
    as given, over the settings above (names without the ``ipopt.`` prefix, e.g. ``{"mu_strategy":
    "adaptive"}``); IPOPT's refusal of one is a ``ValueError`` when the solver is prepared.
    """

    tol: float = 1e-10
    max_iter: int = 200
    linear_solver: str = "mumps"
    print_level: int = 0
    record_history: bool = False
    roundoff: float = 1.0
    polish: int = 8
    xtol: float = 1e-10
    max_time: float = 300.0
    ipopt_options: Mapping[str, int | float | str] | None = None

    def __post_init__(self) -> None:
        if self.ipopt_options is not None:
            if not isinstance(self.ipopt_options, Mapping):
                raise ValueError(
                    f"ipopt_options: expected a mapping of IPOPT option names to values, got {self.ipopt_options!r}"
                )
            for k, v in self.ipopt_options.items():
                if not isinstance(k, str) or not k or k.startswith("ipopt."):
                    raise ValueError(f"ipopt_options: option names are IPOPT's, without the 'ipopt.' prefix, got {k!r}")
                if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                    raise ValueError(f"ipopt_options: {k}: expected a number or a string, got {v!r}")
        for name in ("tol", "roundoff", "xtol", "max_time"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a positive number, got {v!r}")
        for name in ("max_iter", "polish"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name}: must be a non-negative integer, got {v!r}")

    def prepare(self, model) -> PreparedIpopt:
        if not model.conservative:
            kinds = sorted({type(ld).__name__ for ld in model.loads if not ld.conservative})
            raise ValueError(
                f"loads: a non-conservative load ({', '.join(kinds)}: a follower force, or a moment in the "
                "'eq22' formulation) has no potential to minimise; use Newton() (or a 'rotation' moment)"
            )
        return PreparedIpopt(self, model)


# IPOPT 3.14's own defaults of the options set here for its linear solves (``Ipopt(ipopt_options=...)`` restores
# them); the residual ratios are raised to the round-off floor of the mesh (times SINGULAR_FLOOR for the
# singularity test)
IPOPT_LINEAR_SOLVE_DEFAULTS = {"residual_ratio_max": 1e-10, "residual_ratio_singular": 1e-5, "max_soc": 4}
SINGULAR_FLOOR = 1e3

# IPOPT's result is accepted on a residual of the raised (round-off floor) tolerance only if that tolerance is
# below this fraction of the residual at the step's start
RESIDUAL_CONTRAST = 1e-2


BUILT_IN_LINEAR_SOLVER = "mumps"  # compiled into casadi's IPOPT: not probed


def linear_solver_refusal(linear_solver: str) -> str | None:
    """Why IPOPT cannot use ``linear_solver`` here (None when it can): IPOPT loads the HSL solvers and
    Pardiso from a shared library at its first solve and only then says ``Invalid_Option``, so the check
    is one solve of a one-variable problem (milliseconds) with that solver."""
    x = ca.SX.sym("x")
    opts: dict[str, Any] = {"print_time": False, "ipopt.sb": "yes", "ipopt.print_level": 0}
    opts["ipopt.linear_solver"] = linear_solver
    try:
        probe = ca.nlpsol("linear_solver_probe", "ipopt", {"x": x, "f": (x - 1) ** 2}, opts)
        probe(x0=0.0)
    except RuntimeError as exc:
        return [ln.strip() for ln in str(exc).splitlines() if ln.strip()][-1]
    status = str(probe.stats().get("return_status", ""))
    if status == "Invalid_Option":
        return f"IPOPT cannot load {linear_solver!r} on this machine (Invalid_Option); 'mumps' is built in"
    return None


def check_linear_solver(key: str, linear_solver) -> None:
    """A ValueError naming ``key`` when IPOPT cannot use ``linear_solver`` (the built-in one is not probed)."""
    if not isinstance(linear_solver, str) or not linear_solver:
        raise ValueError(f"{key}: the name of IPOPT's linear solver, got {linear_solver!r}")
    why = None if linear_solver == BUILT_IN_LINEAR_SOLVER else linear_solver_refusal(linear_solver)
    if why is not None:
        raise ValueError(f"{key}: {why}")


def roundoff_floor(model, lam: float = 0.0) -> float:
    """``eps * max_i sum_j |K_ij|`` of the scaled tangent ``s D K D`` at the reference: the round-off of the
    scaled gradient at scaled displacements of order one (one evaluation of the model's tangent)."""
    d, s = scaling(model)
    K = model.functions.tangent(np.zeros(model.n_free), lam, model.mat, 0.0, model.p_default)
    if K.nnz() == 0:
        return 0.0
    rows, cols = (np.asarray(i) for i in K.sparsity().get_triplet())
    vals = np.abs(np.asarray(K.nonzeros()).ravel() * d[rows] * d[cols] * s)
    kmax = float(np.max(np.bincount(rows, vals, minlength=K.shape[0])))
    return float(np.finfo(float).eps * kmax) if math.isfinite(kmax) else 0.0


class PreparedIpopt:
    def __init__(self, options: Ipopt, model):
        self.options, self.model = options, model
        f = model.functions
        d, s = scaling(model)
        self.d, self.s = d, s
        self.floor = roundoff_floor(model)
        self.tol = max(options.tol, options.roundoff * self.floor)
        # the polish: LDL^T for the symmetric tangent of conservative loads, as Newton (the sparse LU pivots and
        # repeats its symbolic analysis at each call, see benchmarks/bench_ipopt.py); the LU where the loads are
        # not conservative, and where LDL^T fails
        self.step = step_function(model, "ldl") if model.conservative else f.newton_step
        z = ca.MX.sym("z", model.n_free)
        p = ca.MX.sym("p", 4)  # [lam, E, nu, k_s]
        lam, mat = p[0], p[1:]
        x = ca.DM(d) * z
        t, pm = 0.0, ca.DM(model.p_default)  # statics: t = 0, the parameters at their defaults
        D = ca.diag(ca.DM(d))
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
            "show_eval_warnings": False,  # a NaN in a trial point is a failed step, said by the status
            "ipopt.tol": self.tol,
            "ipopt.acceptable_iter": 0,
            # IPOPT's residual ratio |K dx - b| / (|dx| + |b|) of a solve is not relative to |K|: the round-off of
            # the scaled tangent puts it up to the floor (1e-6 at 1000 cable elements, 1e-3 at 10^4); below that
            # the refinement "fails", IPOPT raises MUMPS' pivot tolerance and solves again, above 1e-5 it takes
            # the tangent for singular and regularises it (more iterations).  Hence both bounds are raised to
            # the floor (benchmarks/bench_ipopt.py measures the effect)
            "ipopt.residual_ratio_max": max(IPOPT_LINEAR_SOLVE_DEFAULTS["residual_ratio_max"], self.floor),
            "ipopt.residual_ratio_singular": max(
                IPOPT_LINEAR_SOLVE_DEFAULTS["residual_ratio_singular"], SINGULAR_FLOOR * self.floor
            ),
            # no constraints: a second-order correction has no constraint violation to correct, only solves again
            "ipopt.max_soc": 0,
            "ipopt.max_iter": options.max_iter,
            "ipopt.max_wall_time": float(options.max_time),
            "ipopt.print_level": options.print_level,
            "ipopt.linear_solver": options.linear_solver,
            "ipopt.sb": "yes",
        }
        for k, v in (options.ipopt_options or {}).items():
            opts[f"ipopt.{k}"] = v
        given = "linear_solver" in (options.ipopt_options or {})
        check_linear_solver("ipopt_options.linear_solver" if given else "linear_solver", opts["ipopt.linear_solver"])
        self.recorder = None
        if options.record_history:
            self.recorder = _Recorder("ipopt_history", model.n_free, 4)
            opts["iteration_callback"] = self.recorder
        try:
            self.solver = ca.nlpsol("statics", "ipopt", {"x": z, "p": p, "f": obj}, opts)  # type: ignore[dict-item,arg-type]
        except RuntimeError as exc:
            if not options.ipopt_options:
                raise
            why = [ln.strip() for ln in str(exc).splitlines() if ln.strip()][-1]
            raise ValueError(f"ipopt_options: IPOPT refuses {dict(options.ipopt_options)!r} ({why})") from exc

    def _norm(self, r) -> float:
        return scaled_norm(r, self.d, self.s)

    def _newton_step(self, x: np.ndarray, lam: float):
        """(R, dx) of one Newton step at x; the LU from here on where LDL^T fails (a zero pivot)."""
        lu = self.model.functions.newton_step
        r, dx = self.step(x, lam, self.model.mat, 0.0, self.model.p_default)
        if self.step is not lu and not np.all(np.isfinite(np.asarray(dx))):
            self.step = lu
            r, dx = lu(x, lam, self.model.mat, 0.0, self.model.p_default)
        return r, dx

    def polish(self, x: np.ndarray, lam: float) -> tuple[np.ndarray, float, float]:
        """At most ``polish`` Newton steps from x: (best x, its scaled residual, residual at x); the best x
        has a residual below ``tol`` or a Newton correction below ``xtol`` when its residual is reported
        as 0 < r, else the point of lowest residual with ``-r``."""
        opt = self.options
        best_x, best_norm, first = x, math.inf, math.inf
        for it in range(opt.polish + 1):
            try:
                r, dx = self._newton_step(x, lam)
            except RuntimeError:
                break
            norm = self._norm(r)
            if it == 0:
                first = norm
            if not math.isfinite(norm):
                break
            if norm < best_norm:
                best_x, best_norm = x, norm
            if norm <= opt.tol:
                return x, norm, first
            dx = np.asarray(dx).ravel()
            if not np.all(np.isfinite(dx)):
                break
            if float(np.max(np.abs(dx / self.d), initial=0.0)) <= opt.xtol:
                return x + dx, norm, first  # the residual is at its round-off floor
            x = x + dx
        return best_x, -best_norm, first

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
        history: tuple[np.ndarray, ...] = ()
        if self.recorder is not None:
            history = tuple(self.d * it for it in self.recorder.iterates)
        if not np.all(np.isfinite(x)):
            return StepResult(x, Status.DIVERGED, iters, f"IPOPT: {ret}", history)
        success = bool(stats.get("success", False))
        # polish only next to a solution: Newton from further away may end on another (unstable) equilibrium
        near = success or self._norm(m.functions.residual(x, lam, m.mat, 0.0, m.p_default)) <= 1e3 * max(
            self.tol, self.floor
        )
        if near:
            xp, norm, first = self.polish(x, lam)

            # a residual at the round-off floor says something only if the floor is well below the residual
            # the step started from; else (10^5 cubic cables: floor 0.2, load 0.06 scaled) only a Newton
            # correction below xtol confirms the point
            def meaningful() -> bool:  # evaluated only where the polish did not confirm the point
                r0 = m.functions.residual(x0, lam, m.mat, 0.0, m.p_default)
                return self.tol <= RESIDUAL_CONTRAST * self._norm(r0)

            if norm >= 0 or -norm <= self.options.tol or ((-norm <= self.tol or success) and meaningful()):
                word = "" if success else ", accepted on the model's residual"
                if norm < 0 and first <= -norm:
                    xp, norm = x, -first
                detail = f"IPOPT: {ret}{word} (scaled residual {abs(norm):.2e})"
                return StepResult(xp, Status.CONVERGED, iters, detail, history)
        if ret == "Maximum_Iterations_Exceeded":
            status = Status.MAX_ITERATIONS
        elif "Diverg" in ret:
            status = Status.DIVERGED
        else:
            status = Status.SOLVER_ERROR
        if success:  # IPOPT met its round-off-floor tolerance, but Newton did not confirm the point
            status = Status.MAX_ITERATIONS
            ret += f", not confirmed by {self.options.polish} Newton steps (round-off floor {self.floor:.1e})"
        return StepResult(x, status, iters, f"IPOPT: {ret}", history)
