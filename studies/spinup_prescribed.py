"""Spin-up with a prescribed hub angle (Simo & Vu-Quoc 1986): the classic test of geometric stiffening.

L = 10 m, EA = 2.8e7 N, EI = 1.4e4 N m^2, rho A = 1.2 kg/m, clamped to a hub whose angle is
theta(t) = (6/15)[t^2/2 + (15/(2 pi))^2 (cos(2 pi t/15) - 1)] for t <= 15 s, then 6 t - 45: the beam is
spun up to 6 rad/s, above its first bending frequency (3.8 rad/s at rest).  ANCF elements are nonlinear in
absolute coordinates, so the centrifugal stiffening is in them: the tip deflection in the hub frame stays
bounded.  For contrast, the linear floating-frame beam without geometric stiffening (a Ritz model with
the centrifugal softening -theta'^2 w but not the stiffening of the axial tension) diverges once
theta' exceeds its first frequency.  Section: square, h = w = sqrt(12 EI / EA), nu = 0.
Columns ``element,t,tip_x,tip_y,kinetic,strain,potential,total,tip_deflection`` (deflection in the hub frame).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "spinup_prescribed"
TITLE = "Spin-up with a prescribed hub angle (Simo & Vu-Quoc 1986): geometric stiffening"
COLUMNS = ("element", "t", "tip_x", "tip_y", "kinetic", "strain", "potential", "total", "tip_deflection")
L, EA, EI, RHOA = 10.0, 2.8e7, 1.4e4, 1.2
H = math.sqrt(12 * EI / EA)
E, RHO = EA / H**2, RHOA / H**2


def build(element: str, n: int) -> ac.Model:
    from ancf_casadi.constraints import RotatingClamp, SpinUpHistory

    beam = ac.Beam(element, L, H, H, n)
    return ac.Model(beam, ac.plane_stress(E, 0.0, density=RHO), [RotatingClamp(0.0, SpinUpHistory(6.0, 15.0))])


def hub_frame_deflection(tr) -> np.ndarray:
    from ancf_casadi.constraints import SpinUpHistory

    hist = SpinUpHistory(6.0, 15.0)
    pos = tr.point_history()
    out = []
    for t, p in zip(tr.t, pos, strict=True):
        th = hist(t)[0]
        out.append(-math.sin(th) * p[0] + math.cos(th) * p[1])
    return np.array(out)


def linear_without_stiffening(t_end: float, dt: float = 1e-3, n_modes: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Tip deflection of the linear floating-frame beam with centrifugal softening but no stiffening:
    Ritz basis w = sum c_k (x/L)^(k+1), M c'' + (K - theta'^2 M) c = -theta'' f, integrated by RK4."""
    from ancf_casadi.constraints import SpinUpHistory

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


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_end = 4.0 if fast else 30.0
    cases = (
        (("cable", 10, 1e-2), ("cable5", 5, 1e-2))
        if fast
        else (("cable", 10, 5e-3), ("cable5", 10, 5e-3), ("ne", 10, 5e-3))
    )
    trajs, rows, summary = {}, [], {}
    bar = Progress(len(cases), "spin-up (prescribed)", progress)
    for element, n, dt in cases:
        tr = simulate(
            build(element, n), GeneralizedAlpha(0.8), t_end=t_end, dt=dt, store_every=max(1, int(round(0.05 / dt)))
        )
        defl = hub_frame_deflection(tr)
        trajs[element] = (tr, defl)
        for r, dfl in zip(tr.rows(), defl, strict=True):
            rows.append({"element": element, **r, "tip_deflection": float(dfl)})
        summary[element] = {
            "status": tr.status.value,
            "n_elements": n,
            "dt": dt,
            "wall_s": tr.wall_s,
            "max_abs_tip_deflection_m": float(np.max(np.abs(defl))),
            "final_tip_deflection_m": float(defl[-1]),
        }
        bar.advance(element)
    ts, lin = linear_without_stiffening(t_end)
    keep = slice(None, None, 50)
    summary["linear_without_stiffening"] = {
        "max_abs_tip_deflection_m": float(np.nanmax(np.abs(lin))),
        "diverges": bool(not np.all(np.isfinite(lin)) or np.nanmax(np.abs(lin)) > 10 * L),
    }
    for t, dfl in zip(ts[keep], lin[keep], strict=True):
        rows.append({"element": "linear_no_stiffening", "t": float(t), "tip_deflection": float(dfl)})
    return {"rows": rows, "summary": summary, "trajs": trajs, "linear": (ts, lin)}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    from ancf_casadi.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, (el, (tr, defl)) in enumerate(results["trajs"].items()):
        axes[0].plot(tr.t, defl, color=f"C{i}", label=f"{ac.get_element(el).label} (ANCF)")
    ts, lin = results["linear"]
    ok = np.isfinite(lin) & (np.abs(lin) < 5)
    axes[0].plot(ts[ok], lin[ok], "k--", label="linear, no geometric stiffening")
    axes[0].set_ylim(-2, 2)
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("tip deflection in the hub frame (m)")
    axes[0].set_title("spin-up to 6 rad/s: bounded with stiffening, diverging without")
    axes[0].legend(fontsize=8)
    from ancf_casadi.constraints import SpinUpHistory

    hist = SpinUpHistory(6.0, 15.0)
    axes[1].plot(ts, [hist(t)[1] for t in ts], label="hub rate (rad/s)")
    axes[1].axhline(3.516 * math.sqrt(EI / (RHOA * L**4)), color="r", ls=":", label="first bending frequency at rest")
    axes[1].set_xlabel("t (s)")
    axes[1].legend(fontsize=8)
    axes[1].set_title("prescribed hub angular velocity")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
