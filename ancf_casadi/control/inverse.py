"""Inverse statics: material and load parameters from measured displacements of points of the beam.

Least squares on the measured displacements with the static residual as equality constraint: the unknowns
are the free displacements ``x`` and the parameters (IPOPT, exact Hessian of the Lagrangian).  ``E`` is
optimised as ``log(E / E_model)``, forces in units of ``E I / L^2``, positions in units of the beam length,
and the residual rows carry the statics' scaling, so that a guess 10x too low or too high is as easy as a
good one.  The start is the equilibrium at the guess (a forward Newton solve with load stepping), so the
constraints hold from the first iterate.  The confidence of the estimate is the Gauss–Newton covariance
``sigma^2 (J^T J)^-1`` with ``J`` the sensitivity of the measured displacements to the parameters at the
estimate (``dx/dtheta = -K^-1 dR/dtheta``).

The shear factor ``k_s`` stays at the model's value when ``nu`` is identified.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ancf_casadi.control.arguments import finite_vector, positive_integer, real_number
from ancf_casadi.control.model_calls import ForceBasis, ModelCalls, observe
from ancf_casadi.solvers.ipopt import check_linear_solver

MATERIAL_PARAMS = ("E", "nu", "lam")
# a singular value of the scaled sensitivities below this fraction of the largest leaves its direction
# undetermined by the data (the columns of E and lam, which enter only as lam / E, agree to round-off)
RANK_RTOL = 1e-8


@dataclass(frozen=True)
class IpoptOptions:
    """IPOPT settings of the inverse problems (exact Hessian of the Lagrangian).  ``expand`` trades build
    time for evaluation time: the NLP expanded to SX evaluates its Hessian as one flat scalar graph instead
    of through the MX calls of the model's Functions, at the price of an expansion whose cost grows with the
    element's graph (large for the spatial elements)."""

    tol: float = 1e-10
    max_iter: int = 200
    print_level: int = 0
    linear_solver: str = "mumps"
    expand: bool = True  # expand the NLP to SX (see the class docstring)

    def __post_init__(self) -> None:
        if not real_number("tol", self.tol) > 0:
            raise ValueError(f"tol: must be positive, got {self.tol}")
        positive_integer("max_iter", self.max_iter)
        if (
            isinstance(self.print_level, bool)
            or not isinstance(self.print_level, int)
            or not 0 <= self.print_level <= 12
        ):
            raise ValueError(f"print_level: an integer 0..12 (IPOPT's), got {self.print_level!r}")
        if not isinstance(self.expand, bool):
            raise ValueError(f"expand: True or False, got {self.expand!r}")
        if not isinstance(self.linear_solver, str) or not self.linear_solver:
            raise ValueError(f"linear_solver: the name of IPOPT's linear solver, got {self.linear_solver!r}")

    def nlpsol_options(self) -> dict:
        return {
            "print_time": False,
            "ipopt.tol": self.tol,
            "ipopt.acceptable_iter": 0,
            "ipopt.max_iter": self.max_iter,
            "ipopt.print_level": self.print_level,
            "ipopt.linear_solver": self.linear_solver,
            "ipopt.sb": "yes",
            "expand": self.expand,
        }


@dataclass(frozen=True)
class Estimate:
    """An identified parameter set.  ``std`` is the Gauss–Newton standard deviation (nan without a noise
    level); ``w`` and ``lam_g`` are the NLP's solution and multipliers (a warm start)."""

    values: dict[str, float]
    std: dict[str, float]
    covariance: np.ndarray
    x: np.ndarray
    success: bool
    return_status: str
    iterations: int  # IPOPT iterations of the full-space solve
    approach_iterations: int  # Gauss–Newton steps of the approach
    n_variables: int
    n_constraints: int
    build_s: float
    init_s: float
    solve_s: float
    misfit_rms: float
    w: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)
    undetermined: tuple[str, ...] = ()  # the unknowns the data do not determine (then success is False)


class Identification:
    """Identify ``unknowns`` (any of ``"E"``, ``"nu"``, ``"lam"`` — the factor on the model's own loads —
    and, with ``forces``, every force component of that basis) from the displacements of the centreline
    points ``points`` (of the structure's ``member``; components ``components``, default all).  A
    rank-deficient Gauss–Newton matrix at the estimate (sensitivities of the data that do not determine
    every unknown) is a failure that names the :attr:`Estimate.undetermined` unknowns.  ``noise_std`` (m)
    is the standard deviation of the measurement noise: it weights the misfit and gives the confidence.  The
    NLP is built once; every :meth:`solve` and the exported :meth:`to_function` reuse it."""

    def __init__(
        self,
        model,
        points: Sequence[float],
        unknowns: Sequence[str] = ("E",),
        forces: ForceBasis | None = None,
        components: Sequence[int] | None = None,
        noise_std: float | None = None,
        options: IpoptOptions | None = None,
        member: str | None = None,
    ):
        if isinstance(unknowns, str) or not isinstance(unknowns, Sequence):
            raise ValueError(f"unknowns: a sequence of names such as ('E',), got {unknowns!r}")
        unknowns = tuple(unknowns)
        for u in unknowns:
            if u not in MATERIAL_PARAMS:
                raise ValueError(f"unknowns: unknown parameter {u!r}; known: {', '.join(MATERIAL_PARAMS)}")
        if len(set(unknowns)) != len(unknowns):
            raise ValueError(f"unknowns: listed twice in {unknowns}")
        if noise_std is not None and not real_number("noise_std", noise_std) > 0:
            raise ValueError(f"noise_std: must be a positive number (m), got {noise_std}")
        if forces is not None and (not isinstance(forces, ForceBasis) or forces.matrix.shape[0] != model.n_free):
            raise ValueError("forces: the basis was built for another model")
        if not unknowns and forces is None:
            raise ValueError("unknowns: nothing to identify")
        if options is not None and not isinstance(options, IpoptOptions):
            raise ValueError(f"options: expected IpoptOptions, got {options!r}")
        self.model, self.options = model, options or IpoptOptions()
        check_linear_solver("options.linear_solver", self.options.linear_solver)
        self.obs = observe(model, points, components, member)
        self.forces = forces
        self.names = unknowns + (forces.labels if forces is not None else ())
        self.noise_std = noise_std
        self.calls = ModelCalls(model)
        t0 = time.perf_counter()
        self._build()
        self.build_s = time.perf_counter() - t0

    # ---- parameters: scaled psi <-> physical theta -------------------------------------------------
    def _physical(self, psi):
        """(lam, mat, f_ext) for scaled unknowns ``psi`` (an MX or a numpy vector)."""
        m = self.model.material
        E, nu, lam = m.E, m.nu, 1.0
        k = 0
        for name in self.names[: len(self.names) - (self.forces.n if self.forces else 0)]:
            if name == "E":
                E = m.E * np.exp(psi[k]) if not isinstance(psi, ca.MX) else m.E * ca.exp(psi[k])
            elif name == "nu":
                nu = psi[k]
            else:
                lam = psi[k]
            k += 1
        f_ext = 0.0
        if self.forces is not None:
            u = psi[k:] * self.calls.force_scale
            f_ext = ca.DM(self.forces.matrix) @ u if isinstance(psi, ca.MX) else self.forces.matrix @ u
        mat = ca.vertcat(E, nu, m.shear_factor) if isinstance(psi, ca.MX) else [E, nu, m.shear_factor]
        return lam, mat, f_ext

    def _theta(self, psi: np.ndarray) -> dict[str, float]:
        m = self.model.material
        out = {}
        for k, name in enumerate(self.names):
            if name == "E":
                out[name] = float(m.E * math.exp(psi[k]))
            elif name in ("nu", "lam"):
                out[name] = float(psi[k])
            else:
                out[name] = float(psi[k] * self.calls.force_scale)
        return out

    def _psi(self, guess: Mapping[str, float]) -> np.ndarray:
        m = self.model.material
        psi = []
        for name in self.names:
            default = {"E": m.E, "nu": m.nu, "lam": 1.0}.get(name, 0.0)
            v = real_number(f"guess[{name!r}]", guess.get(name, default))
            if name == "E":
                if not v > 0:
                    raise ValueError(f"guess: E must be positive, got {v}")
                psi.append(math.log(v / m.E))
            elif name == "nu":
                psi.append(v)
            elif name == "lam":
                psi.append(v)
            else:
                psi.append(v / self.calls.force_scale)
        for name in guess:
            if name not in self.names:
                raise ValueError(f"guess: {name!r} is not an unknown of this problem ({', '.join(self.names)})")
        return np.array(psi)

    # ---- the NLP -----------------------------------------------------------------------------------
    def _build(self) -> None:
        c, n = self.calls, self.model.n_free
        n_t = len(self.names)
        z, psi = ca.MX.sym("z", n), ca.MX.sym("psi", n_t)
        w = ca.vertcat(z, psi)
        y = ca.MX.sym("y", self.obs.n)
        x = ca.DM(c.d) * z
        lam, mat, f_ext = self._physical(psi)
        sigma = 1e-3 * self.model.beam.length  # a uniform weight: the noise level does not move the minimum
        r = (self.obs(x) - y) / sigma
        f = 0.5 * ca.sumsqr(r) / self.obs.n
        g = c.s * ca.DM(c.d) * c.residual(x, lam, mat, f_ext)
        self.solver = ca.nlpsol("identify", "ipopt", {"x": w, "p": y, "f": f, "g": g}, self.options.nlpsol_options())
        lb, ub = -np.inf * np.ones(n + n_t), np.inf * np.ones(n + n_t)
        for k, name in enumerate(self.names):
            if name == "E":
                lb[n + k], ub[n + k] = -math.log(1e4), math.log(1e4)
            elif name == "nu":
                lb[n + k], ub[n + k] = -0.9, 0.49
        self.lbw, self.ubw = lb, ub
        # Gauss–Newton sensitivity of the measurements to the scaled unknowns
        J_psi = -ca.DM(self.obs.H) @ ca.solve(
            c.tangent(x, lam, mat), ca.jacobian(c.residual(x, lam, mat, f_ext), psi), "csparse"
        )
        self.sensitivity = ca.Function("identify_sensitivity", [z, psi], [J_psi])

    def forward(self, values: Mapping[str, float], x0=None) -> tuple[np.ndarray, bool]:
        """Equilibrium at the parameter values ``values`` (unknowns not given: the model's)."""
        lam, mat, f_ext = self._physical(self._psi(values))
        return self.calls.equilibrium(lam, mat, f_ext, x0=x0)

    def measure(self, x) -> np.ndarray:
        """The measured displacements of configuration ``x``."""
        return self.obs(np.asarray(x, dtype=float))

    def solve(self, data, guess: Mapping[str, float] | None = None) -> Estimate:
        """The estimate from measurements ``data`` (``n`` displacements, point-major), starting at ``guess``.

        Two phases.  The approach: damped Gauss–Newton on the parameters alone, each step bounded and
        followed by a Newton solve of the equilibrium warm-started from the last one, so the configuration
        follows the stable branch from the guess (the full-space problem started far away ends on other
        solutions of R = 0).  The polish: the full-space NLP (unknowns x and parameters, the residual as
        constraint) from there, to IPOPT's tolerance."""
        data = finite_vector("data", data, self.obs.n, "displacements (point-major)")
        if guess is not None and not isinstance(guess, Mapping):
            raise ValueError(f"guess: a mapping of unknowns to values, got {guess!r}")
        psi = self._psi(guess or {})
        t0 = time.perf_counter()
        x, ok = self.forward(guess or {})
        if not ok:
            raise ValueError("guess: no equilibrium found at the guessed parameters")
        x, psi, approach_iters = self._approach(data, x, psi)
        init_s = time.perf_counter() - t0
        w0 = np.concatenate([x / self.calls.d, psi])
        t0 = time.perf_counter()
        out = self.solver(x0=w0, p=data, lbg=0, ubg=0, lbx=self.lbw, ubx=self.ubw)
        solve_s = time.perf_counter() - t0
        stats = dict(self.solver.stats())
        w = np.asarray(out["x"]).ravel()
        if stats.get("success", False) and not self._stable(w):
            stats["success"], stats["return_status"] = False, "unstable equilibrium"
        undetermined = self.undetermined(w)
        if undetermined:
            stats["success"] = False
            stats["return_status"] = (
                f"undetermined by the data: {', '.join(undetermined)} (rank-deficient sensitivities)"
            )
        return replace(self._estimate(out, stats, data, init_s, solve_s, approach_iters), undetermined=undetermined)

    def undetermined(self, w: np.ndarray) -> tuple[str, ...]:
        """The unknowns in the null space of the scaled sensitivities at ``w`` (singular values below
        ``RANK_RTOL`` times the largest): the data do not determine them."""
        n = self.model.n_free
        J = np.array(self.sensitivity(w[:n], w[n:]))
        _, sv, vt = np.linalg.svd(J, full_matrices=True)
        sv = np.concatenate([sv, np.zeros(vt.shape[0] - sv.size)])
        null = vt[~(sv > RANK_RTOL * (sv[0] if sv.size else 0.0))]
        if not null.size:
            return ()
        weight = np.max(np.abs(null), axis=0)
        return tuple(nm for nm, v in zip(self.names, weight, strict=True) if v > 0.1)

    def _approach(self, data, x, psi, max_iter: int = 60, max_step: float = 0.5, tol: float = 1e-4):
        """Damped Gauss–Newton on the scaled parameters along the stable branch; returns (x, psi, iterations)."""

        def misfit(xv):
            return float(np.sum((self.measure(xv) - data) ** 2))

        f, mu, it = misfit(x), 1e-8, 0
        while it < max_iter:
            it += 1
            J = np.array(self.sensitivity(x / self.calls.d, psi))
            r = self.measure(x) - data
            A = J.T @ J
            step = np.linalg.solve(A + mu * np.diag(np.diag(A) + 1e-300), -J.T @ r)
            if np.max(np.abs(step)) > max_step:
                step *= max_step / np.max(np.abs(step))
            psi_t = np.clip(psi + step, self.lbw[self.model.n_free :], self.ubw[self.model.n_free :])
            lam, mat, f_ext = self._physical(psi_t)
            xt = self.calls.newton_solve(x, lam, mat, f_ext, 1e-11, 30)
            if xt is None or misfit(xt) > f or not self.calls.min_eig(xt, lam, mat) > 0:
                mu *= 10
                if mu > 1e8:
                    break
                continue
            x, psi, f, mu = xt, psi_t, misfit(xt), max(mu / 10, 1e-8)
            if np.max(np.abs(step)) < tol:
                break
        return x, psi, it

    def _stable(self, w: np.ndarray) -> bool:
        n = self.model.n_free
        lam, mat, _ = self._physical(w[n:])
        return self.calls.min_eig(self.calls.d * w[:n], lam, mat) > 0

    def _estimate(self, out, stats, data, init_s, solve_s, approach_iters) -> Estimate:
        n = self.model.n_free
        w = np.asarray(out["x"]).ravel()
        x, psi = self.calls.d * w[:n], w[n:]
        values = self._theta(psi)
        J = np.array(self.sensitivity(w[:n], psi))
        sigma = self.noise_std if self.noise_std is not None else float("nan")
        try:
            cov_psi = sigma**2 * np.linalg.inv(J.T @ J)
        except np.linalg.LinAlgError:
            cov_psi = np.full((psi.size, psi.size), np.inf)
        # to physical units: d theta / d psi is diagonal
        unit = {"nu": 1.0, "lam": 1.0}
        jac = np.array([values[nm] if nm == "E" else unit.get(nm, self.calls.force_scale) for nm in self.names])
        cov = cov_psi * np.outer(jac, jac)
        std = {nm: float(math.sqrt(cov[k, k])) if cov[k, k] >= 0 else float("nan") for k, nm in enumerate(self.names)}
        misfit = self.measure(x) - data
        return Estimate(
            values=values,
            std=std,
            covariance=cov,
            x=x,
            success=bool(stats.get("success", False)),
            return_status=str(stats.get("return_status", "")),
            iterations=int(stats.get("iter_count", 0)),
            approach_iterations=approach_iters,
            n_variables=int(w.size),
            n_constraints=n,
            build_s=self.build_s,
            init_s=init_s,
            solve_s=solve_s,
            misfit_rms=float(np.sqrt(np.mean(misfit**2))),
            w=w,
            lam_g=np.asarray(out["lam_g"]).ravel(),
        )

    def to_function(self, start: Estimate) -> ca.Function:
        """A casadi Function ``y -> theta`` (the unknowns in :attr:`names` order, physical units): the NLP
        re-solved for new measurements ``y``, warm-started from ``start``."""
        y = ca.MX.sym("y", self.obs.n)
        out = self.solver(x0=ca.DM(start.w), lam_g0=ca.DM(start.lam_g), p=y, lbg=0, ubg=0, lbx=self.lbw, ubx=self.ubw)
        psi = out["x"][self.model.n_free :]
        theta = []
        m = self.model.material
        for k, name in enumerate(self.names):
            if name == "E":
                theta.append(m.E * ca.exp(psi[k]))
            elif name in ("nu", "lam"):
                theta.append(psi[k])
            else:
                theta.append(psi[k] * self.calls.force_scale)
        return ca.Function("identify", [y], [ca.vertcat(*theta)], ["y"], ["theta"])
