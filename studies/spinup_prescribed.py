"""Spin-up with a prescribed hub angle (Simo & Vu-Quoc 1986): the classic test of geometric stiffening.

L = 10 m, EA = 2.8e7 N, EI = 1.4e4 N m^2, rho A = 1.2 kg/m, clamped to a hub whose angle is
theta(t) = (6/15)[t^2/2 + (15/(2 pi))^2 (cos(2 pi t/15) - 1)] for t <= 15 s, then 6 t - 45: the beam is
spun up to 6 rad/s, above its first bending frequency (3.8 rad/s at rest).  ANCF elements are nonlinear in
absolute coordinates, so the centrifugal stiffening is in them: the tip deflection in the hub frame stays
bounded.  For contrast, the linear floating-frame beam without geometric stiffening (a Ritz model with
the centrifugal softening -theta'^2 w but not the stiffening of the axial tension) diverges once
theta' exceeds its first frequency.  Section: square, h = w = sqrt(12 EI / EA), nu = 0.
Columns ``element,t,tip_x,tip_y,kinetic,strain,potential,total,tip_deflection`` (deflection in the hub frame).

Each element is measured against ``REFERENCE`` (cable5 at the finest mesh and step) by the minimum deflection
near t = 7 s, the residual oscillation after the ramp and the largest difference over the run, with mesh and
step tables (``_convergence.csv``).  At the constant rate w the axial stretch is compared with the bar's
rho A w^2 L^3 / (3 EA) (``_stretch.csv``), from the settled steady rotation, by mesh (the clamp fixes
r_X = e_r, holding the root's strain at zero: an O(1/n) error, removed by Richardson extrapolation) and by
integrator at two or three steps.  Generalized-alpha blends the forces, (1 - alpha_f) R(x_{n+1}) +
alpha_f R(x_n); forces at the blended configuration, which lies inside the circle, would shorten the beam
by alpha_f (1 - alpha_f) (w h)^2 / 2 of its length, many times the centrifugal strain.  The elongation
int |r_X| dX - L is reported beside the hub-frame tip stretch, which also holds the foreshortening of any
bending vibration (BDF2's backward-Euler start excites one of O(h^2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress
from ancf_casadi.solvers.dynamics import BDF2, GeneralizedAlpha, Newmark, RadauIIA, simulate

from ._cli import study_main
from ._io import save_figure, write_csv, write_tables

NAME = "spinup_prescribed"
TITLE = "Spin-up with a prescribed hub angle (Simo & Vu-Quoc 1986): geometric stiffening"
COLUMNS = ("element", "t", "tip_x", "tip_y", "kinetic", "strain", "potential", "total", "tip_deflection")
CONVERGENCE_COLUMNS = (
    "element", "table", "n_elements", "dt", "status", "min_tip_deflection_m", "t_min_s", "residual_oscillation_m",
    "steady_stretch_m", "steady_elongation_m", "max_error_vs_reference_m", "min_error_vs_reference_m",
)  # fmt: skip
STRETCH_COLUMNS = (
    "integrator", "element", "n_elements", "dt", "status", "mean_stretch_m", "mean_elongation_m", "analytic_m",
    "rel_error_vs_analytic", "rel_diff_vs_radau", "richardson_1_m", "max_abs_deflection_m",
)  # fmt: skip
REFERENCE = ("cable5", 20, 2.5e-3)  # the converged reference: the best element at the finest mesh and step
L, EA, EI, RHOA = 10.0, 2.8e7, 1.4e4, 1.2
H = math.sqrt(12 * EI / EA)
E, RHO = EA / H**2, RHOA / H**2


SPINUP = ac.SpinUpHistory(6.0, 15.0)


def build(element: str, n: int, history=SPINUP) -> ac.Model:
    beam = ac.Beam(element, L, H, H, n)
    return ac.Model(beam, ac.plane_stress(E, 0.0, density=RHO), [ac.RotatingClamp(0.0, history)])


@dataclass(frozen=True)
class ConstantRate:
    """A hub turning at the constant rate ``rate`` (rad/s) from theta = 0 at t = 0."""

    rate: float = 6.0

    def __call__(self, t: float) -> tuple[float, float, float]:
        return self.rate * t, self.rate, 0.0


def analytic_stretch(rate: float = 6.0) -> float:
    """Tip stretch of a uniform bar spinning at ``rate`` about its root, small strain:
    N(X) = rho A w^2 (L^2 - X^2) / 2, u(L) = int N / EA dX = rho A w^2 L^3 / (3 EA)."""
    return RHOA * rate**2 * L**3 / (3 * EA)


def hub_frame(tr, history=SPINUP) -> tuple[np.ndarray, np.ndarray]:
    """(axial stretch, deflection) of the tip in the hub frame: the tip position turned back by -theta(t),
    less the reference tip (L, 0)."""
    pos = tr.point_history()
    th = np.array([history(t)[0] for t in tr.t])
    c, s = np.cos(th), np.sin(th)
    return c * pos[:, 0] + s * pos[:, 1] - L, -s * pos[:, 0] + c * pos[:, 1]


def elongation(tr, n_gauss: int = 6) -> np.ndarray:
    """Centreline elongation int |r_X| dX - L at the stored times: the axial stretch without the
    foreshortening that a bent beam adds to its hub-frame tip position (Gauss rule per element)."""
    from ancf_casadi.assembly.functions import point_matrix

    m = tr.model
    xg, wg = np.polynomial.legendre.leggauss(n_gauss)
    le = m.beam.length / m.beam.n_elements
    rows, weights = [], []
    for e in range(m.beam.n_elements):
        for x, w in zip(e * le + 0.5 * le * (xg + 1), 0.5 * le * wg, strict=True):
            idx, _, s_x = point_matrix(m.dofs, float(x))
            b = np.zeros((2, m.dofs.n_dofs))
            b[:, idx] = s_x
            rows.append(b)
            weights.append(w)
    B = np.vstack(rows)
    qs = np.array([tr.q(k) for k in range(len(tr.t))])
    r_x = (qs @ B.T).reshape(len(tr.t), -1, 2)
    return np.linalg.norm(r_x, axis=2) @ np.array(weights) - m.beam.length


def hub_frame_deflection(tr) -> np.ndarray:
    return hub_frame(tr)[1]


def prestretched_state(model: ac.Model, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """(x0, v0) of the free coordinates for the beam at theta = 0 turning rigidly at ``rate`` and stretched
    by the small-strain centrifugal field u(X) = k (L^2 X - X^3 / 3) / 2, k = rho A w^2 / EA (no lateral
    contraction: nu = 0).  The map is r(X, Y) = (X + u(X)) e_x + Y e_y, so a coordinate with n
    X-derivatives is d^n (X + u) / dX^n e_x, one with a Y-derivative e_y; the velocity is w e_z x r."""
    k = RHOA * rate**2 / EA
    beam, dofs = model.beam, model.dofs
    derivs = (
        lambda X: X + 0.5 * k * (L**2 * X - X**3 / 3),
        lambda X: 1 + 0.5 * k * (L**2 - X**2),
        lambda X: -k * X,
        lambda X: -k + 0 * X,
    )
    q = model.q_ref.copy()
    for node, X in enumerate(beam.node_x):
        for coord in beam.element.parsed:
            nx, ny, _ = coord.derivative
            i, j = dofs.index(node, coord.name, 0), dofs.index(node, coord.name, 1)
            if ny == 0:
                q[i] = derivs[nx](X) if nx < 4 else 0.0
            elif nx == 0 and ny == 1:
                q[i], q[j] = 0.0, 1.0
            if coord.order == 0:
                q[j] = coord.at[0] * beam.height
    qd = np.zeros_like(q)
    qd[0::2], qd[1::2] = -rate * q[1::2], rate * q[0::2]
    return (q - model.q_ref)[model.free], qd[model.free]


def _turn(q: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = q.copy()
    out[0::2], out[1::2] = c * q[0::2] - s * q[1::2], s * q[0::2] + c * q[1::2]
    return out


def equilibrium_state(model: ac.Model, rate: float, settle: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(x0, v0) near the discrete steady rotation of ``model`` at theta = 0: the analytic pre-stretched
    state run for ``settle`` seconds by Radau IIA (L-stable: it annihilates the fast axial vibration that
    the state's mismatch starts, and its damping of the slow rotation is of order (w h)^6), turned back by
    -rate * settle.  (A low-order dissipative scheme would leave the beam bent back by its drag.)"""
    x0, v0 = prestretched_state(model, rate)
    tr = simulate(model, RadauIIA(), t_end=settle, dt=1e-2, x0=x0, v0=v0, store_every=10**6)
    if not tr.ok:
        raise RuntimeError(f"settling the steady rotation failed: {tr.detail}")
    q = _turn(tr.q(len(tr.t) - 1), -rate * tr.t[-1])
    qd = np.zeros_like(q)
    qd[0::2], qd[1::2] = -rate * q[1::2], rate * q[0::2]
    return (q - model.q_ref)[model.free], qd[model.free]


def constant_rate_stretch(
    element: str, n: int, integrator, dt: float, t_end: float, rate: float = 6.0, start=None
) -> dict:
    """Mean hub-frame tip stretch of a run at the constant rate ``rate`` from ``start`` (x0, v0; default
    the analytic pre-stretched state)."""
    model = build(element, n, ConstantRate(rate))
    x0, v0 = prestretched_state(model, rate) if start is None else start
    tr = simulate(model, integrator, t_end=t_end, dt=dt, x0=x0, v0=v0)
    stretch, defl = hub_frame(tr, ConstantRate(rate))
    return {
        "status": tr.status.value,
        "mean_stretch_m": float(np.mean(stretch[1:])) if tr.ok else float("nan"),
        "mean_elongation_m": float(np.mean(elongation(tr)[1:])) if tr.ok else float("nan"),
        "stretch_range_m": float(np.ptp(stretch)),
        "max_abs_deflection_m": float(np.max(np.abs(defl))),
    }


INTEGRATORS = (
    ("generalized_alpha(0.8)", GeneralizedAlpha(0.8)),
    ("generalized_alpha(1.0)", GeneralizedAlpha(1.0)),
    ("newmark", Newmark()),
    ("bdf2", BDF2()),
    ("radau_iia", RadauIIA()),
)


def stretch_by_integrator(element: str, n: int, dts, t_end: float, rate: float = 6.0) -> list[dict]:
    """Mean tip stretch at the constant ``rate`` of each integrator at each step, from the settled steady
    rotation; against the analytic bar and against Radau IIA at the smallest step (the converged value of
    the same mesh: the difference is the integrator's alone)."""
    model = build(element, n, ConstantRate(rate))
    start = equilibrium_state(model, rate)
    rows = []
    for name, integ in INTEGRATORS:
        for dt in dts:
            r = constant_rate_stretch(element, n, integ, dt, t_end, rate, start)
            rows.append({"integrator": name, "element": element, "n_elements": n, "dt": dt, **r})
    ref = next(r["mean_elongation_m"] for r in rows if r["integrator"] == "radau_iia" and r["dt"] == min(dts))
    exact = analytic_stretch(rate)
    for r in rows:
        r["analytic_m"] = exact
        r["rel_error_vs_analytic"] = r["mean_elongation_m"] / exact - 1
        r["rel_diff_vs_radau"] = r["mean_elongation_m"] / ref - 1
    return rows


def stretch_by_mesh(element: str, meshes, dt: float, t_end: float, rate: float = 6.0) -> list[dict]:
    """Mean tip stretch at the constant ``rate`` against the mesh (generalized-alpha 0.8): the clamp fixes
    r_X = e_r, so the root's axial strain is held at zero and the stretch converges like 1/n."""
    rows = []
    for n in meshes:
        model = build(element, n, ConstantRate(rate))
        r = constant_rate_stretch(element, n, GeneralizedAlpha(0.8), dt, t_end, rate, equilibrium_state(model, rate))
        rows.append({"integrator": "generalized_alpha(0.8)", "element": element, "n_elements": n, "dt": dt, **r})
    exact = analytic_stretch(rate)
    for r, prev in zip(rows[1:], rows[:-1], strict=True):
        ratio = r["n_elements"] / prev["n_elements"]
        r["richardson_1_m"] = (ratio * r["mean_elongation_m"] - prev["mean_elongation_m"]) / (ratio - 1)
    for r in rows:
        r["analytic_m"] = exact
        r["rel_error_vs_analytic"] = r["mean_elongation_m"] / exact - 1
    return rows


def linear_without_stiffening(t_end: float, dt: float = 1e-3, n_modes: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Tip deflection of the linear floating-frame beam with centrifugal softening but no stiffening:
    Ritz basis w = sum c_k (x/L)^(k+1), M c'' + (K - theta'^2 M) c = -theta'' f, integrated by RK4."""
    from ancf_casadi.model.constraints import SpinUpHistory

    hist = SpinUpHistory(6.0, 15.0)
    xg, wg = np.polynomial.legendre.leggauss(20)
    x = 0.5 * L * (xg + 1)
    w = 0.5 * L * wg
    ks = np.arange(1, n_modes + 1)
    phi = np.array([(x / L) ** (k + 1) for k in ks])
    d2 = np.array([(k + 1) * k * x ** (k - 1) / L ** (k + 1) for k in ks])
    M = RHOA * (phi * w) @ phi.T
    K = EI * (d2 * w) @ d2.T
    f = RHOA * (phi * w) @ x
    Minv = np.linalg.inv(M)

    def rhs(t, y):
        c, cd = y[:n_modes], y[n_modes:]
        _, om, al = hist(t)
        return np.concatenate([cd, Minv @ (-(K - om**2 * M) @ c - al * f)])

    ts = np.arange(0.0, t_end + 1e-12, dt)
    y = np.zeros(2 * n_modes)
    tip = [0.0]
    for t in ts[:-1]:
        k1 = rhs(t, y)
        k2 = rhs(t + dt / 2, y + dt / 2 * k1)
        k3 = rhs(t + dt / 2, y + dt / 2 * k2)
        k4 = rhs(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        tip.append(float(y[:n_modes].sum()) if np.all(np.isfinite(y)) else float("nan"))
    return ts, np.array(tip)


def metrics(tr, reference=None) -> dict:
    """The hub-frame measures of one spin-up run: the minimum deflection (near t = 7 s), the residual
    oscillation after the ramp (half the peak-to-peak deflection for t > 15 s), the mean tip stretch in the
    hub frame and the mean centreline elongation after the ramp, and the largest deflection difference from
    ``reference`` (interpolated to this run's times)."""
    stretch, defl = hub_frame(tr)
    k, after = int(np.argmin(defl)), tr.t > SPINUP.ramp + 1e-9
    out = {
        "status": tr.status.value,
        "min_tip_deflection_m": float(defl[k]),
        "t_min_s": float(tr.t[k]),
        "residual_oscillation_m": float(0.5 * np.ptp(defl[after])) if after.any() else None,
        "steady_stretch_m": float(np.mean(stretch[after])) if after.any() else None,
        "steady_elongation_m": float(np.mean(elongation(tr)[after])) if after.any() else None,
    }
    if reference is not None:
        ref_t, ref_defl = reference
        diff = defl - np.interp(tr.t, ref_t, ref_defl)
        out["max_error_vs_reference_m"] = float(np.max(np.abs(diff)))
        out["min_error_vs_reference_m"] = float(defl[k] - np.min(ref_defl))
    return out


def _spin(element: str, n: int, dt: float, t_end: float):
    model = build(element, n)
    return simulate(model, GeneralizedAlpha(0.8), t_end=t_end, dt=dt, store_every=max(1, int(round(0.05 / dt))))


def run(fast: bool = False, progress: bool | None = None) -> dict:
    """The spin-up of every element against ``REFERENCE``, with its step table (``table`` = step: the
    element's mesh, steps down to the reference's) and mesh table (mesh: at the reference's step); the
    constant-rate stretch by integrator and by mesh against the analytic bar."""
    t_end = 4.0 if fast else 30.0
    cases = (
        (("cable", 10, 1e-2), ("cable5", 5, 1e-2))
        if fast
        else tuple((el, 10, 5e-3) for el in ("cable", "cable5", "ne"))
    )
    ref_case = ("cable5", 5, 5e-3) if fast else REFERENCE
    steps, meshes = ((), ()) if fast else ((1e-2, REFERENCE[2]), (5, 10, 20))
    bar = Progress(3 + sum(1 + len(steps) + sum(m != n for m in meshes) for _, n, _ in cases), NAME, progress)
    ref_tr = _spin(*ref_case, t_end)
    reference = (ref_tr.t, hub_frame(ref_tr)[1])
    bar.advance("reference")
    trajs, rows, summary, table = {}, [], {}, []
    for element, n, dt in cases:
        tr = _spin(element, n, dt, t_end)
        defl = hub_frame(tr)[1]
        trajs[element] = (tr, defl)
        rows += [{"element": element, **r, "tip_deflection": float(d)} for r, d in zip(tr.rows(), defl, strict=True)]
        m = metrics(tr, reference)
        summary[element] = {"n_elements": n, "dt": dt, "wall_s": tr.wall_s, **m}
        summary[element]["max_abs_tip_deflection_m"] = float(np.max(np.abs(defl)))
        summary[element]["final_tip_deflection_m"] = float(defl[-1])
        table.append({"element": element, "table": "main", "n_elements": n, "dt": dt, **m})
        bar.advance(element)
        runs = [("step", n, h) for h in steps] + [("mesh", nn, ref_case[2]) for nn in meshes if nn != n]
        for kind, nn, h in runs:
            m = metrics(_spin(element, nn, h, t_end), reference)
            table.append({"element": element, "table": kind, "n_elements": nn, "dt": h, **m})
            bar.advance(f"{element} n = {nn}, dt = {h:g}")
    table.sort(key=lambda r: (r["element"], r["n_elements"], -r["dt"]))
    for element, *_ in cases:  # the steady elongation, its O(1/n) clamp error removed (two finest meshes)
        fine = [r for r in table if r["element"] == element and r["dt"] == ref_case[2] and r["steady_elongation_m"]]
        if len(fine) >= 2:
            a, b = sorted(fine, key=lambda r: r["n_elements"])[-2:]
            k = b["n_elements"] / a["n_elements"]
            x = (k * b["steady_elongation_m"] - a["steady_elongation_m"]) / (k - 1)
            summary[element]["steady_elongation_extrapolated_m"] = x
            summary[element]["steady_elongation_extrapolated_rel_error"] = x / analytic_stretch() - 1
    summary["reference"] = {"element": ref_case[0], "n_elements": ref_case[1], "dt": ref_case[2], **metrics(ref_tr)}
    summary["convergence"] = table
    t_rate = 0.5 if fast else 2.0
    by_integrator = stretch_by_integrator(
        "cable", 2 if fast else 4, (2e-2, 1e-2) if fast else (2e-2, 1e-2, 5e-3), t_rate
    )
    bar.advance("stretch by integrator")
    by_mesh = stretch_by_mesh("cable", (2, 4) if fast else (2, 4, 8, 16), 1e-2, t_rate)
    bar.advance("stretch by mesh")
    summary["constant_rate"] = {
        "rate_rad_s": 6.0,
        "analytic_stretch_m": analytic_stretch(),
        "by_integrator": by_integrator,
        "by_mesh": by_mesh,
    }
    ts, lin = linear_without_stiffening(t_end)
    keep = slice(None, None, 50)
    summary["linear_without_stiffening"] = {
        "max_abs_tip_deflection_m": float(np.nanmax(np.abs(lin))),
        "diverges": bool(not np.all(np.isfinite(lin)) or np.nanmax(np.abs(lin)) > 10 * L),
    }
    for t, dfl in zip(ts[keep], lin[keep], strict=True):
        rows.append({"element": "linear_no_stiffening", "t": float(t), "tip_deflection": float(dfl)})
    return {"rows": rows, "summary": summary, "trajs": trajs, "linear": (ts, lin), "reference": reference}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    summary = results["summary"]
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, summary)
    paths.append(write_csv(out_dir / f"{NAME}_convergence.csv", summary["convergence"], CONVERGENCE_COLUMNS))
    rate = summary["constant_rate"]
    paths.append(write_csv(out_dir / f"{NAME}_stretch.csv", rate["by_integrator"] + rate["by_mesh"], STRETCH_COLUMNS))
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, (el, (tr, defl)) in enumerate(results["trajs"].items()):
        axes[0].plot(tr.t, defl, color=f"C{i}", label=f"{ac.get_element(el).label} (ANCF)")
    ref_t, ref_defl = results["reference"]
    axes[0].plot(ref_t, ref_defl, "k:", lw=1, label="reference")
    ts, lin = results["linear"]
    ok = np.isfinite(lin) & (np.abs(lin) < 5)
    axes[0].plot(ts[ok], lin[ok], "k--", label="linear, no geometric stiffening")
    axes[0].set_ylim(-2, 2)
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("tip deflection in the hub frame (m)")
    axes[0].set_title("spin-up to 6 rad/s: bounded with stiffening, diverging without")
    axes[0].legend(fontsize=8)
    for i, (el, (tr, defl)) in enumerate(results["trajs"].items()):
        err = np.abs(defl - np.interp(tr.t, ref_t, ref_defl))
        axes[1].semilogy(tr.t[1:], np.maximum(err[1:], 1e-12), color=f"C{i}", label=ac.get_element(el).label)
    axes[1].axvline(SPINUP.ramp, color="0.6", ls=":", label="end of the ramp (6 rad/s)")
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("|deflection - reference| (m)")
    axes[1].legend(fontsize=8)
    axes[1].set_title("difference from the reference (cable5, finest mesh and step)")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
