"""Shape control: point forces that put points of the beam on targets with least effort.

``min 1/2 sum (u_i / F)^2`` over the free displacements ``x`` and the controls ``u`` (force components
of a :class:`~ancf_casadi.control.ForceBasis`, in units ``F = E I / L^2``), subject to the static residual
``R(x) - B u = 0`` and the target positions of the controlled points.  Least effort does not ask for a
stable equilibrium.  From the straight reference the linearised target constraint on a point closer to the
root can only be met by axial compression (forces of order E A), and IPOPT ends far away, often on an
unstable equilibrium that no forward solve reaches.  The default start is a penalty continuation: the
targets enter as a penalty of rising weight first (a small weight bends the beam a little, the cheap way),
each solve warm-started from the last, then as the constraint.  Every result carries the lowest eigenvalue
of the scaled tangent and a ``stable`` flag; :func:`forward_check` re-solves the forward problem.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ancf_casadi.control.arguments import finite_vector, real_number
from ancf_casadi.control.inverse import IpoptOptions
from ancf_casadi.control.model_calls import ForceBasis, ModelCalls, observe
from ancf_casadi.solvers.ipopt import check_linear_solver

WEIGHTS = (1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6)  # the penalty continuation's weights on the target misfit


@dataclass(frozen=True)
class ShapeResult:
    """An optimum: forces ``u`` (N, in the basis' order), configuration ``x``, the controlled points'
    positions, the lowest eigenvalue of the scaled tangent and whether the equilibrium is stable."""

    u: np.ndarray
    x: np.ndarray
    positions: np.ndarray
    targets: np.ndarray
    min_eig: float
    stable: bool
    success: bool
    return_status: str
    iterations: int  # IPOPT iterations over all solves
    solves: int
    n_variables: int
    n_constraints: int
    build_s: float
    solve_s: float
    w: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)

    @property
    def effort(self) -> float:
        """Sum of the squared forces (N^2)."""
        return float(self.u @ self.u)

    @property
    def target_error(self) -> float:
        return float(np.max(np.abs(self.positions - self.targets)))


class ShapeControl:
    """Forces ``forces`` that put the centreline points ``points`` on target positions (``dim`` coordinates
    each, point-major; of the structure's ``member``) with least effort.  The NLP is built once;
    :meth:`solve` and :meth:`to_function` reuse it."""

    def __init__(
        self,
        model,
        forces: ForceBasis,
        points: Sequence[float],
        options: IpoptOptions | None = None,
        member: str | None = None,
    ):
        if not isinstance(forces, ForceBasis) or forces.matrix.shape[0] != model.n_free:
            raise ValueError("forces: needs a ForceBasis built for this model (control.point_forces)")
        if options is not None and not isinstance(options, IpoptOptions):
            raise ValueError(f"options: expected IpoptOptions, got {options!r}")
        self.model, self.forces = model, forces
        self.options = options or IpoptOptions()
        check_linear_solver("options.linear_solver", self.options.linear_solver)
        self.obs = observe(model, points, member=member)
        self.calls = ModelCalls(model)
        self.ref_positions = np.concatenate([model.point(model.q_ref, X, member)[0] for X in self.obs.at])
        t0 = time.perf_counter()
        self._build()
        self.build_s = time.perf_counter() - t0

    def _build(self) -> None:
        c, n, L = self.calls, self.model.n_free, self.model.beam.length
        z, v = ca.MX.sym("z", n), ca.MX.sym("v", self.forces.n)
        target = ca.MX.sym("target", self.obs.n)
        x = ca.DM(c.d) * z
        f_ext = ca.DM(self.forces.matrix) @ (c.force_scale * v)
        g = ca.vertcat(
            c.s * ca.DM(c.d) * c.residual(x, 1.0, ca.DM(self.model.mat), f_ext),
            (ca.DM(self.ref_positions) + self.obs(x) - target) / L,
        )
        nlp = {"x": ca.vertcat(z, v), "p": target, "f": 0.5 * ca.sumsqr(v), "g": g}
        self.solver = ca.nlpsol("shape_control", "ipopt", nlp, self.options.nlpsol_options())
        kappa = ca.MX.sym("kappa")
        soft = {
            "x": ca.vertcat(z, v),
            "p": ca.vertcat(target, kappa),
            "f": 0.5 * ca.sumsqr(v) + 0.5 * kappa * ca.sumsqr(g[n:]),
            "g": g[:n],
        }
        self.soft_solver = ca.nlpsol("shape_control_soft", "ipopt", soft, self.options.nlpsol_options())
        self.n_w, self.n_g = n + self.forces.n, n + self.obs.n

    def positions(self, x) -> np.ndarray:
        return self.ref_positions + self.obs(np.asarray(x, dtype=float))

    def _check_targets(self, targets) -> np.ndarray:
        return finite_vector("targets", targets, self.obs.n, "coordinates (point-major)")

    def solve(self, targets, start: str = "penalty", weights: Sequence[float] = WEIGHTS) -> ShapeResult:
        """The least-effort forces for ``targets``.

        ``start="penalty"`` (default): the targets first enter as a penalty ``kappa/2 |pos - target|^2 / L^2``
        with ``kappa`` rising through ``weights``, each solve warm-started from the last, then as the
        constraint.  With a small weight the optimum bends the beam a little, the cheap way, and the rising
        weight carries it along the stable branch to the target.  ``"reference"``: one solve of the
        constrained problem from the straight reference with zero forces, the naive start; its linearisation
        reaches a target closer to the root only by axial compression (forces of E A, not E I / L^2), so it
        wanders and may end on an unstable equilibrium."""
        targets = self._check_targets(targets)
        if start not in ("penalty", "reference"):
            raise ValueError(f"start: 'penalty' or 'reference', got {start!r}")
        if isinstance(weights, (str, bytes)) or not isinstance(weights, (Sequence, np.ndarray)) or not len(weights):
            raise ValueError(f"weights: positive penalty weights, got {weights!r}")
        if any(not (real_number("weights", k) > 0) for k in weights):
            raise ValueError(f"weights: positive penalty weights, got {weights}")
        n = self.model.n_free
        t0 = time.perf_counter()
        x0 = np.zeros(n)
        if self.model.loads:
            x0, _ = self.calls.equilibrium(1.0, self.model.mat, 0.0)
        w = np.concatenate([x0 / self.calls.d, np.zeros(self.forces.n)])
        lam_g = np.zeros(n)
        solves, iters = 0, 0
        if start == "penalty":
            for kappa in weights:
                out = self.soft_solver(x0=w, lam_g0=lam_g, p=np.append(targets, kappa), lbg=0, ubg=0)
                solves += 1
                iters += int(self.soft_solver.stats().get("iter_count", 0))
                w, lam_g = np.asarray(out["x"]).ravel(), np.asarray(out["lam_g"]).ravel()
        lam_g = np.concatenate([lam_g, np.zeros(self.obs.n)])
        out = self.solver(x0=w, lam_g0=lam_g, p=targets, lbg=0, ubg=0)
        stats = dict(self.solver.stats())
        solves += 1
        iters += int(stats.get("iter_count", 0))
        return self._result(out, stats, targets, iters, solves, time.perf_counter() - t0)

    def _min_eig(self, w: np.ndarray) -> float:
        n = self.model.n_free
        return self.calls.min_eig(self.calls.d * w[:n], 1.0, self.model.mat)

    def _result(self, out, stats, targets, iters, solves, solve_s) -> ShapeResult:
        n = self.model.n_free
        w = np.asarray(out["x"]).ravel()
        x, u = self.calls.d * w[:n], self.calls.force_scale * w[n:]
        eig = self._min_eig(w)
        return ShapeResult(
            u=u,
            x=x,
            positions=self.positions(x),
            targets=targets,
            min_eig=eig,
            stable=eig > 0,
            success=bool(stats.get("success", False)),
            return_status=str(stats.get("return_status", "")),
            iterations=iters,
            solves=solves,
            n_variables=self.n_w,
            n_constraints=self.n_g,
            build_s=self.build_s,
            solve_s=solve_s,
            w=w,
            lam_g=np.asarray(out["lam_g"]).ravel(),
        )

    def to_function(self, start: ShapeResult) -> ca.Function:
        """A casadi Function ``targets -> u`` (N): the NLP re-solved for new targets, warm-started from
        ``start`` (for targets near it: a parametric re-solve without the continuation)."""
        t = ca.MX.sym("targets", self.obs.n)
        out = self.solver(x0=ca.DM(start.w), lam_g0=ca.DM(start.lam_g), p=t, lbg=0, ubg=0)
        u = self.calls.force_scale * out["x"][self.model.n_free :]
        return ca.Function("shape_control", [t], [u], ["targets"], ["u"])


def forward_check(model, forces: ForceBasis, result: ShapeResult, steps: int = 10) -> tuple[float, bool]:
    """Solve the forward static problem with the optimal forces from the straight reference
    (:func:`ancf_casadi.solve_static`, IPOPT, ``steps`` load steps) and return the largest difference of
    the nodal coordinates from the optimum's (m) and whether the solve converged."""
    from ancf_casadi.assembly.model import Model
    from ancf_casadi.solvers.statics import Ipopt, solve_static

    check = Model(model.beam, model.material, model.constraints, model.loads + tuple(forces.loads(result.u)))
    sol = solve_static(check, Ipopt(max_iter=100), steps=steps, max_halvings=4, raise_on_failure=False)
    return float(np.max(np.abs(sol.q - model.full(result.x)))), sol.status.ok
