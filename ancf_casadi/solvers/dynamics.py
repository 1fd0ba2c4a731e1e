"""Implicit dynamics on the model's residual: M a + C v + R(x, t) = 0 over the free coordinates.

``R`` is the static residual (internal minus external forces, the loads at lam = 1) and ``M`` the constant
consistent mass matrix.  Supports that move (a rotating clamp) enter through their prescribed displacement
as an input of the residual and their acceleration through the mass coupling ``M_fp a_p``.

Integrators are frozen option objects; each declares its order and whether it damps high frequencies:

* the alpha family — ``GeneralizedAlpha(rho_inf)`` (Chung & Hulbert 1993), ``HHT(alpha)`` (Hilber, Hughes &
  Taylor 1977), ``Newmark()`` (trapezoidal rule, no numerical dissipation) — all share one step Function
  whose coefficients (alpha_m, alpha_f, beta, gamma) and step size are inputs;
* ``BDF2`` — second-order backward differences (L-stable, strongly dissipative), started by one
  backward-Euler step; its coefficients are inputs of its own step Function.

Each step is a Newton solve on ``x_{n+1}`` with the exact sparse Jacobian from AD, one casadi call (residual
and Newton increment) per iteration.  ``Adaptive`` turns on step-size control with the local error estimate
``h^2 |beta - 1/6| |a_{n+1} - a_n|`` (Zienkiewicz & Xie 1991) for the alpha family.  ``RK4`` (explicit,
conditionally stable, order 4) is there for contrast in stability studies.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..progress import Progress
from ..solution import Status


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Chung–Hulbert generalized-alpha; ``rho_inf`` in [0, 1] is the spectral radius at infinite frequency
    (1: no dissipation, 0: asymptotic annihilation)."""

    rho_inf: float = 0.8
    name = "generalized_alpha"
    order = 2

    def __post_init__(self) -> None:
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf: must lie in [0, 1], got {self.rho_inf}")

    @property
    def dissipative(self) -> bool:
        return self.rho_inf < 1.0

    def coefficients(self) -> tuple[float, float, float, float]:
        r = self.rho_inf
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        gamma = 0.5 - am + af
        return am, af, 0.25 * (1 - am + af) ** 2, gamma


@dataclass(frozen=True)
class HHT:
    """Hilber–Hughes–Taylor alpha method, ``alpha`` in [0, 1/3] (0: trapezoidal rule)."""

    alpha: float = 0.1
    name = "hht"
    order = 2

    def __post_init__(self) -> None:
        if not 0.0 <= self.alpha <= 1.0 / 3.0:
            raise ValueError(f"alpha: must lie in [0, 1/3], got {self.alpha}")

    @property
    def dissipative(self) -> bool:
        return self.alpha > 0

    def coefficients(self) -> tuple[float, float, float, float]:
        a = self.alpha
        return 0.0, a, 0.25 * (1 + a) ** 2, 0.5 + a


@dataclass(frozen=True)
class Newmark:
    """Newmark's method; the default (beta, gamma) = (1/4, 1/2) is the trapezoidal rule: second order,
    unconditionally stable for linear problems, no numerical dissipation."""

    beta: float = 0.25
    gamma: float = 0.5
    name = "newmark"

    def __post_init__(self) -> None:
        if self.gamma < 0.5 or self.beta < 0.25 * (self.gamma + 0.5) ** 2 - 1e-12:
            raise ValueError(
                f"beta: (beta, gamma) = ({self.beta}, {self.gamma}) is not unconditionally stable; "
                "need gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4"
            )

    @property
    def order(self) -> int:
        return 2 if abs(self.gamma - 0.5) < 1e-12 else 1

    @property
    def dissipative(self) -> bool:
        return self.gamma > 0.5

    def coefficients(self) -> tuple[float, float, float, float]:
        return 0.0, 0.0, self.beta, self.gamma


@dataclass(frozen=True)
class BDF2:
    """Second-order backward differences on positions and velocities (L-stable)."""

    name = "bdf2"
    order = 2
    dissipative = True


@dataclass(frozen=True)
class RadauIIA:
    """Three-stage Radau IIA (order 5, L-stable, stiffly accurate) on the first-order form; the stage
    accelerations are the Newton unknowns (3 n), with the exact sparse Jacobian from AD."""

    name = "radau_iia"
    order = 5
    dissipative = True
    s6 = 6**0.5
    c = ((4 - s6) / 10, (4 + s6) / 10, 1.0)
    a = (
        ((88 - 7 * s6) / 360, (296 - 169 * s6) / 1800, (-2 + 3 * s6) / 225),
        ((296 + 169 * s6) / 1800, (88 + 7 * s6) / 360, (-2 - 3 * s6) / 225),
        ((16 - s6) / 36, (16 + s6) / 36, 1 / 9),
    )


@dataclass(frozen=True)
class RK4:
    """Classical explicit Runge–Kutta (order 4) on the first-order form, with M^-1 factorised once;
    stable only for h * omega_max below about 2.8."""

    name = "rk4"
    order = 4
    dissipative = False


AlphaFamily = GeneralizedAlpha | HHT | Newmark
Integrator = AlphaFamily | BDF2 | RadauIIA | RK4
INTEGRATORS = {
    "generalized_alpha": GeneralizedAlpha,
    "hht": HHT,
    "newmark": Newmark,
    "bdf2": BDF2,
    "radau_iia": RadauIIA,
    "rk4": RK4,
}


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh damping C = mass M + stiffness K_0 (K_0: the tangent in the reference configuration)."""

    mass: float = 0.0
    stiffness: float = 0.0


@dataclass(frozen=True)
class Adaptive:
    """Step-size control for the alpha family: keep the scaled local error estimate below ``tol``."""

    tol: float = 1e-5
    dt_min: float = 1e-7
    dt_max: float = 1e-1


@dataclass(frozen=True)
class Trajectory:
    model: object
    t: np.ndarray
    x: np.ndarray  # (n_t, n_free) displacements of the free coordinates
    v: np.ndarray
    energies: dict  # kinetic, strain, potential, total: arrays over t
    status: Status
    detail: str
    integrator: str
    steps: int
    newton_iterations: int
    wall_s: float
    build_s: float
    rejected: int = 0

    @property
    def ok(self) -> bool:
        return self.status.ok

    def q(self, k: int) -> np.ndarray:
        m = self.model
        q = m.q_ref.copy()
        up, _, _ = m.prescribed_motion(self.t[k])
        q[m.fixed] += up
        q[m.free] += self.x[k]
        return q

    def point_history(self, x: float | None = None) -> np.ndarray:
        """Positions (n_t, dim) of the centreline point X (default: the tip)."""
        m = self.model
        x = m.beam.length if x is None else x
        return np.array([m.point(self.q(k), x)[0] for k in range(len(self.t))])

    def rows(self, x: float | None = None) -> list[dict]:
        """``t, tip_x, tip_y, tip_z, kinetic, strain, potential, total`` rows."""
        pos = self.point_history(x)
        e = self.energies
        out = []
        for k, t in enumerate(self.t):
            p = [*pos[k], 0.0, 0.0][:3]
            out.append(
                {
                    "t": float(t),
                    "tip_x": p[0],
                    "tip_y": p[1],
                    "tip_z": p[2] if pos.shape[1] == 3 else 0.0,
                    "kinetic": e["kinetic"][k],
                    "strain": e["strain"][k],
                    "potential": e["potential"][k],
                    "total": e["total"][k],
                }
            )
        return out


class _System:
    """Mass blocks, damping and the step Functions of one model (built once)."""

    def __init__(self, model, damping: Rayleigh | None):
        self.model = model
        f = model.functions
        M = model.mass
        free, fixed = model.free.tolist(), model.fixed.tolist()
        self.M_ff = M[free, free]
        self.M_fp = M[free, fixed] if fixed else ca.DM(len(free), 0)
        self.M_full = M
        n, npf = model.n_free, len(fixed)
        mat = ca.MX.sym("mat", 3)
        x1, x0, xm = ca.MX.sym("x1", n), ca.MX.sym("x0", n), ca.MX.sym("xm", n)
        v0, vm, a0, f0 = ca.MX.sym("v0", n), ca.MX.sym("vm", n), ca.MX.sym("a0", n), ca.MX.sym("f0", n)
        h = ca.MX.sym("h")
        cf = ca.MX.sym("coef", 4)
        up1 = ca.MX.sym("up1", npf)
        ap1, ap0 = ca.MX.sym("ap1", npf), ca.MX.sym("ap0", npf)
        R1 = f.residual_up(x1, up1, 1.0, mat)
        K1 = f.tangent_up(x1, up1, 1.0, mat)
        if damping is not None and (damping.mass or damping.stiffness):
            K0 = f.tangent(ca.DM.zeros(n), 1.0, model.mat)
            C = damping.mass * ca.MX(self.M_ff) + damping.stiffness * K0
        else:
            C = None
        self.C = C
        Mff, Mfp = ca.MX(self.M_ff), ca.MX(self.M_fp)
        # alpha family: unknown x1; coefficients (alpha_m, alpha_f, beta, gamma)
        am, af, beta, gamma = cf[0], cf[1], cf[2], cf[3]
        a1 = (x1 - x0 - h * v0 - h**2 * (0.5 - beta) * a0) / (beta * h**2)
        v1 = v0 + h * ((1 - gamma) * a0 + gamma * a1)
        res = Mff @ ((1 - am) * a1 + am * a0) + (1 - af) * R1 + af * f0
        jac = ((1 - am) / (beta * h**2)) * Mff + (1 - af) * K1
        if npf:
            res += Mfp @ ((1 - am) * ap1 + am * ap0)
        if C is not None:
            res += C @ ((1 - af) * v1 + af * v0)
            jac += (1 - af) * gamma / (beta * h) * C
        dx = -ca.solve(jac, res, "csparse")
        self.alpha_step = ca.Function(
            "alpha_step", [x1, x0, v0, a0, f0, h, cf, up1, ap1, ap0, mat], [res, dx, a1, v1, R1]
        )
        # BDF: v1 = (c0 x1 + c1 x0 + c2 xm)/h, a1 = (c0 v1 + c1 v0 + c2 vm)/h
        c = ca.MX.sym("c", 3)
        vb = (c[0] * x1 + c[1] * x0 + c[2] * xm) / h
        ab = (c[0] * vb + c[1] * v0 + c[2] * vm) / h
        resb = Mff @ ab + R1
        jacb = (c[0] ** 2 / h**2) * Mff + K1
        if npf:
            resb += Mfp @ ap1
        if C is not None:
            resb += C @ vb
            jacb += c[0] / h * C
        dxb = -ca.solve(jacb, resb, "csparse")
        self.bdf_step = ca.Function("bdf_step", [x1, x0, xm, v0, vm, h, c, up1, ap1, mat], [resb, dxb, ab, vb, R1])
        # Radau IIA: unknowns the three stage accelerations; X_i = x0 + h c_i v0 + h^2 (A^2)_ik A_k
        A_st = [ca.MX.sym(f"A{i}", n) for i in range(3)]
        up_st = [ca.MX.sym(f"up{i}", npf) for i in range(3)]
        ap_st = [ca.MX.sym(f"ap{i}", npf) for i in range(3)]
        ra = np.array(RadauIIA.a)
        aa = ra @ ra
        res_r, blocks = [], []
        for i in range(3):
            Xi = x0 + h * RadauIIA.c[i] * v0 + h**2 * sum(aa[i, k] * A_st[k] for k in range(3))
            Vi = v0 + h * sum(ra[i, k] * A_st[k] for k in range(3))
            ri = Mff @ A_st[i] + f.residual_up(Xi, up_st[i], 1.0, mat)
            if npf:
                ri += Mfp @ ap_st[i]
            if C is not None:
                ri += C @ Vi
            res_r.append(ri)
            Ki = f.tangent_up(Xi, up_st[i], 1.0, mat)
            row = []
            for k in range(3):
                blk = h**2 * aa[i, k] * Ki + (Mff if i == k else 0)
                if C is not None:
                    blk = blk + h * ra[i, k] * C
                row.append(blk)
            blocks.append(row)
        res_r = ca.vertcat(*res_r)
        dA = -ca.solve(ca.blockcat(blocks), res_r, "csparse")
        self.radau_step = ca.Function(
            "radau_step", [ca.vertcat(*A_st), x0, v0, h, ca.vertcat(*up_st), ca.vertcat(*ap_st), mat], [res_r, dA]
        )
        x, up = ca.MX.sym("x", n), ca.MX.sym("up", npf)
        self.force = ca.Function("force", [x, up, mat], [f.residual_up(x, up, 1.0, mat)])
        U, W = f.energy_up(x, up, 1.0, mat)
        self.energy = ca.Function("energy", [x, up, mat], [U, W])
        self.d = model.x_scale
        self._chol = None
        self.branches = _MomentBranches(model)

    def damping_force(self, v) -> np.ndarray:
        if self.C is None:
            return np.zeros_like(v)
        return np.asarray(ca.evalf(ca.mtimes(self.C, ca.DM(v)))).ravel()

    def acceleration(self, x, v, up, ap) -> np.ndarray:
        """Solve M_ff a = -(R + C v + M_fp a_p) (initial acceleration, and RK4)."""
        rhs = -(np.asarray(self.force(x, up, self.model.mat)).ravel() + self.damping_force(v))
        if ap.size:
            rhs -= np.asarray(self.M_fp @ ca.DM(ap)).ravel()
        if self._chol is None:  # the mass matrix is constant: factorise it once
            self._chol = np.linalg.cholesky(np.array(ca.densify(self.M_ff)))
        y = np.linalg.solve(self._chol, rhs)
        return np.linalg.solve(self._chol.T, y)

    def energies(self, t, x, v) -> tuple[float, float, float]:
        m = self.model
        up, vp, _ = m.prescribed_motion(t)
        vfull = np.zeros(m.dofs.n_dofs)
        vfull[m.free] = v
        vfull[m.fixed] = vp
        kinetic = 0.5 * float(ca.bilin(self.M_full, ca.DM(vfull), ca.DM(vfull)))
        U, W = self.energy(x, up, m.mat)
        q = m.q_ref.copy()
        q[m.fixed] += up
        q[m.free] += x
        return kinetic, float(U), -(float(W) + self.branches.work_correction(q))


class _MomentBranches:
    """Keeps the work of the moments continuous in time.  A moment's angle is unwrapped along the beam
    from the principal angle of its root gradient; when the root itself turns through the branch cut
    (a pinned beam spinning round), that angle jumps by 2 pi.  The forces are unaffected (the gradient of
    atan2 is continuous); the energy bookkeeping adds 2 pi M per turn counted between stored states."""

    def __init__(self, model):
        from ..loads import PointMoment
        from ..rotation import gradient_operators

        self.items = []
        dim = model.beam.dim
        triples = ((2, 0, 1),) if dim == 2 else ((0, 1, 2), (1, 2, 0), (2, 0, 1))
        for load in model.loads:
            if isinstance(load, PointMoment) and load.conservative:
                comps = load.components(dim)
                for k, g, t in triples:
                    if comps[k] != 0.0:
                        axis = 1 if load.formulation.value == "section" else g
                        idx, B = gradient_operators(model.dofs, load.at, axis)[0]
                        first, second = (0, 1) if load.formulation.value == "section" else (g, t)
                        self.items.append([comps[k], idx, B, first, second, None, 0])

    def work_correction(self, q) -> float:
        total = 0.0
        for item in self.items:
            m, idx, B, first, second, last, turns = item
            vec = B @ q[idx]
            angle = math.atan2(vec[second], vec[first])
            if last is not None:
                jump = angle - last
                turns -= round(jump / (2 * math.pi))
            item[5], item[6] = angle, turns
            total += m * 2 * math.pi * turns
        return total


def simulate(
    model,
    integrator: Integrator | None = None,
    t_end: float = 1.0,
    dt: float = 1e-3,
    x0=None,
    v0=None,
    damping: Rayleigh | None = None,
    adaptive: Adaptive | None = None,
    newton_tol: float = 1e-10,
    max_iter: int = 25,
    store_every: int = 1,
    progress: bool | None = None,
    on_store: Callable[[dict], None] | None = None,
    system: _System | None = None,
) -> Trajectory:
    """Integrate ``model`` from ``(x0, v0)`` (default: reference, at rest) over [0, t_end] with step ``dt``.

    Returns a :class:`Trajectory`; a run whose Newton iteration fails, or whose state stops being finite,
    keeps what it computed and says where it stopped in its status.  ``on_store(row)`` is called with each
    stored state (for incremental output); ``system`` reuses the step Functions built for this model.
    """
    integrator = integrator or GeneralizedAlpha()
    for name, v in (("t_end", t_end), ("dt", dt)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a positive number, got {v!r}")
    if model.material.density is None:
        raise ValueError("density: dynamics needs the material's density")
    t_build = time.perf_counter()
    sys_ = system or _System(model, damping)
    build_s = time.perf_counter() - t_build
    t_wall = time.perf_counter()
    n = model.n_free
    mat = model.mat
    x = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float).copy()
    v = np.zeros(n) if v0 is None else np.asarray(v0, dtype=float).copy()
    up, _, ap = model.prescribed_motion(0.0)
    a = sys_.acceleration(x, v, up, ap)
    ts, xs, vs, ens = [0.0], [x.copy()], [v.copy()], [sys_.energies(0.0, x, v)]
    bar = Progress(100, integrator.name, progress)
    shown = 0

    def store(t, x, v):
        ts.append(t)
        xs.append(x.copy())
        vs.append(v.copy())
        ens.append(sys_.energies(t, x, v))
        if on_store is not None:
            k, s, p = ens[-1]
            on_store({"t": t, "x": x, "kinetic": k, "strain": s, "potential": p, "total": k + s + p})

    if on_store is not None:
        k, s, p = ens[0]
        on_store({"t": 0.0, "x": x, "kinetic": k, "strain": s, "potential": p, "total": k + s + p})
    status, detail, steps, iters_total, rejected = Status.CONVERGED, "", 0, 0, 0
    t, h = 0.0, float(dt)
    f_prev = np.asarray(sys_.force(x, up, mat)).ravel()
    x_prev = v_prev = None
    d = sys_.d
    ap_prev = ap
    while t < t_end - 1e-12 * t_end:
        h = min(h, t_end - t)
        t1 = t + h
        up1, _, ap1 = model.prescribed_motion(t1)
        if isinstance(integrator, RK4):
            result = _rk4_step(sys_, model, t, x, v, h)
            if result is None:
                status, detail = Status.DIVERGED, f"non-finite state at t = {t1:g}"
                break
            x1, v1 = result
            a1, f1 = None, None
        elif isinstance(integrator, RadauIIA):
            result = _radau_step(sys_, model, t, x, v, a, h, newton_tol, max_iter)
            if result is None:
                if adaptive is not None and h > adaptive.dt_min:
                    h /= 2
                    rejected += 1
                    continue
                status, detail = Status.DIVERGED, f"Newton failed at t = {t1:g} (h = {h:g})"
                break
            x1, v1, a1, it = result
            iters_total += it
            f1 = np.asarray(sys_.force(x1, up1, mat)).ravel()
            h_next = h
        else:
            x1 = x + h * v + 0.5 * h**2 * a  # predictor
            converged, it = False, 0
            for it in range(1, max_iter + 1):  # noqa: B007 - the count is used after the loop
                if isinstance(integrator, BDF2):
                    coef = [1.0, -1.0, 0.0] if x_prev is None else [1.5, -2.0, 0.5]
                    xm = x if x_prev is None else x_prev
                    vm = v if v_prev is None else v_prev
                    res, dx, a1, v1, f1 = sys_.bdf_step(x1, x, xm, v, vm, h, coef, up1, ap1, mat)
                else:
                    res, dx, a1, v1, f1 = sys_.alpha_step(
                        x1, x, v, a, f_prev, h, integrator.coefficients(), up1, ap1, ap_prev, mat
                    )
                dx = np.asarray(dx).ravel()
                if not np.all(np.isfinite(dx)):
                    break
                x1 = x1 + dx
                if float(np.max(np.abs(dx / d), initial=0.0)) < newton_tol:
                    converged = True
                    break
            iters_total += it
            if not converged:
                if adaptive is not None and h > adaptive.dt_min:
                    h /= 2
                    rejected += 1
                    continue
                status, detail = Status.DIVERGED, f"Newton failed at t = {t1:g} (h = {h:g})"
                break
            # velocity, acceleration and force of the converged x1 (the Function's belong to x1 before the
            # last increment)
            f1 = np.asarray(sys_.force(x1, up1, mat)).ravel()
            if isinstance(integrator, BDF2):
                v1 = (coef[0] * x1 + coef[1] * x + coef[2] * xm) / h
                a1 = (coef[0] * v1 + coef[1] * v + coef[2] * vm) / h
            else:
                _, _, beta, gamma = integrator.coefficients()
                a1 = (x1 - x - h * v - h**2 * (0.5 - beta) * a) / (beta * h**2)
                v1 = v + h * ((1 - gamma) * a + gamma * a1)
            if adaptive is not None and not isinstance(integrator, BDF2):
                _, _, beta, _ = integrator.coefficients()
                est = float(np.max(np.abs(h**2 * abs(beta - 1.0 / 6.0) * (a1 - a) / d)))
                factor = 0.9 * (adaptive.tol / max(est, 1e-300)) ** (1.0 / 3.0)
                if est > adaptive.tol and h > adaptive.dt_min:
                    h = max(adaptive.dt_min, h * max(0.3, factor))
                    rejected += 1
                    continue
                h_next = min(adaptive.dt_max, h * min(2.0, max(0.3, factor)))
            else:
                h_next = h
        if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(v1))):
            status, detail = Status.DIVERGED, f"non-finite state at t = {t1:g}"
            break
        if isinstance(integrator, BDF2):
            x_prev, v_prev = x, v
        x, v, t = x1, v1, t1
        if a1 is not None:
            a, f_prev = a1, f1
        else:
            a = sys_.acceleration(x, v, up1, ap1)
        ap_prev = ap1
        steps += 1
        if steps % store_every == 0 or t >= t_end - 1e-12 * t_end:
            store(t, x, v)
            if not math.isfinite(ens[-1][0]):
                status, detail = Status.DIVERGED, f"non-finite energy at t = {t:g}"
                break
        while shown < int(100 * t / t_end):
            bar.advance(f"t = {t:.4g}")
            shown += 1
        if not isinstance(integrator, RK4):
            h = h_next
    e = np.array(ens)
    energies = {"kinetic": e[:, 0], "strain": e[:, 1], "potential": e[:, 2], "total": e.sum(axis=1)}
    return Trajectory(
        model,
        np.array(ts),
        np.array(xs),
        np.array(vs),
        energies,
        status,
        detail,
        integrator.name,
        steps,
        iters_total,
        time.perf_counter() - t_wall,
        build_s,
        rejected,
    )


def _radau_step(sys_: _System, model, t, x, v, a, h, tol, max_iter):
    """One Radau IIA step: Newton on the stage accelerations; returns (x1, v1, a1, iterations) or None."""
    n = x.size
    stages = [model.prescribed_motion(t + c * h) for c in RadauIIA.c]
    up = np.concatenate([s[0] for s in stages])
    ap = np.concatenate([s[2] for s in stages])
    A = np.tile(a, 3)
    d = np.tile(sys_.d, 3)
    for it in range(1, max_iter + 1):
        _, dA = sys_.radau_step(A, x, v, h, up, ap, model.mat)
        dA = np.asarray(dA).ravel()
        if not np.all(np.isfinite(dA)):
            return None
        A = A + dA
        if float(np.max(np.abs(h**2 * dA / d), initial=0.0)) < tol:
            ra = np.array(RadauIIA.a)
            Ak = A.reshape(3, n)
            aa = ra @ ra
            x1 = x + h * v + h**2 * (aa[2] @ Ak)
            v1 = v + h * (ra[2] @ Ak)
            return x1, v1, Ak[2].copy(), it
    return None


def _rk4_step(sys_: _System, model, t, x, v, h):
    def rhs(tt, xx, vv):
        up, _, ap = model.prescribed_motion(tt)
        return vv, sys_.acceleration(xx, vv, up, ap)

    k1x, k1v = rhs(t, x, v)
    k2x, k2v = rhs(t + h / 2, x + h / 2 * k1x, v + h / 2 * k1v)
    k3x, k3v = rhs(t + h / 2, x + h / 2 * k2x, v + h / 2 * k2v)
    k4x, k4v = rhs(t + h, x + h * k3x, v + h * k3v)
    x1 = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
    v1 = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(v1))) or np.max(np.abs(x1 / sys_.d)) > 1e6:
        return None
    return x1, v1


def highest_frequency(model) -> float:
    """omega_max (rad/s) of the model linearised at the reference: generalised eigenvalues of K and M."""
    K = np.array(ca.densify(model.functions.tangent(np.zeros(model.n_free), 0.0, model.mat)))
    M = np.array(ca.densify(model.mass[model.free.tolist(), model.free.tolist()]))
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    w2 = np.linalg.eigvalsh(Li @ K @ Li.T)
    return float(math.sqrt(max(w2.max(), 0.0)))


__all__ = [
    "Adaptive",
    "BDF2",
    "GeneralizedAlpha",
    "HHT",
    "INTEGRATORS",
    "Newmark",
    "RK4",
    "RadauIIA",
    "Rayleigh",
    "Trajectory",
    "highest_frequency",
    "simulate",
]
