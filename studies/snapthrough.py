"""Snap-through of a buckled clamped–clamped beam (a shallow arch) under a central load, traced with
pseudo-arc-length through its limit point and beyond, beside load control failing there.

The Table 1 beam (L = 1 m, h = w = 0.01 m, NE, 20 elements) is clamped at both ends and its right end
pushed in by 0.8 mm, past the Euler load; a small upward central force (removed afterwards) picks the
upward buckled shape, a shallow arch of 13.8 mm rise, stressed and in equilibrium at zero load.  The
central force ``lambda x 1000 N`` then pushes it down: the load rises to a limit point, falls along the
unstable branch through the inverted state and rises again once the arch has snapped through.

Methods: ``arclength`` (tangent predictor), ``arclength_secant``, ``load_newton`` and ``load_ipopt``
(natural-parameter continuation).  ``tip`` is the loaded centre point.  Columns
``method,lambda,load_N,tip_ux,tip_uy,stable``.
"""

from __future__ import annotations

from pathlib import Path

import ancf_casadi as ac

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "snapthrough"
TITLE = "Snap-through of a buckled clamped-clamped beam: arc length through the limit point, load control failing"
COLUMNS = ("method", "lambda", "load_N", "tip_ux", "tip_uy", "stable")
L, H, W, E, NU = 1.0, 0.01, 0.01, 2e11, 0.3
SHORTENING = 0.0008
LOAD = 1000.0


def arch(element: str = "ne", n: int = 20) -> tuple[ac.Model, ac.StaticSolution]:
    """The snap-through model and the buckled, unloaded arch it starts from."""
    beam = ac.Beam(element, L, H, W, n)
    mat = ac.plane_stress(E, NU)
    supports = [ac.Clamp(0.0, "paper"), ac.Clamp(L, "paper"), ac.Prescribed(L, "r.x", -SHORTENING)]
    # IPOPT accepts only minima: it finds the buckled state, where Newton keeps the straight unstable one
    lifted = ac.solve_static(ac.Model(beam, mat, supports, [ac.PointForce(L / 2, (0.0, 50.0))]), ac.Ipopt())
    unloaded = ac.solve_static(ac.Model(beam, mat, supports, []), ac.Ipopt(), x0=lifted.x)
    return ac.Model(beam, mat, supports, [ac.PointForce(L / 2, (0.0, -LOAD))]), unloaded


def run(fast: bool = False, progress: bool | None = None) -> dict:
    model, start = arch(n=10 if fast else 20)
    methods = {
        "arclength": ac.ArcLength(ds=0.02),
        "arclength_secant": ac.ArcLength(ds=0.02, predictor="secant"),
        "load_newton": ac.LoadControl(steps=20, corrector=ac.Newton()),
        "load_ipopt": ac.LoadControl(steps=20, corrector=ac.Ipopt()),
    }
    paths = {
        name: ac.continue_path(model, m, lam_end=1.0, x0=start.x, progress=progress) for name, m in methods.items()
    }
    rows = []
    for name, path in paths.items():
        for r in path.table(L / 2):
            rows.append(
                {
                    "method": name,
                    "lambda": r["lambda"],
                    "load_N": r["lambda"] * LOAD,
                    "tip_ux": r["tip_ux"],
                    "tip_uy": r["tip_uy"],
                    "stable": r["stable"],
                }
            )
    summary = {
        name: {
            "status": p.status.value,
            "detail": p.detail,
            "points": len(p.points),
            "solve_s": p.solve_s,
            "events": [{"kind": e.kind.value, "lambda": e.lam, "after_point": e.index} for e in p.events],
        }
        for name, p in paths.items()
    }
    summary["arch_rise_m"] = start.point(L / 2)["displacement"][1]
    return {"rows": rows, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    rows = results["rows"]
    styles = {
        "arclength": ("C0", "-", 2.5),
        "arclength_secant": ("C1", "--", 1.5),
        "load_newton": ("C3", "", 0),
        "load_ipopt": ("C2", "", 0),
    }
    for name, (color, ls, lw) in styles.items():
        sel = [r for r in rows if r["method"] == name]
        w = [-r["tip_uy"] * 1e3 for r in sel]
        p = [r["load_N"] for r in sel]
        if ls:
            ax.plot(w, p, ls, color=color, lw=lw, label=name, zorder=1)
            unstable = [i for i, r in enumerate(sel) if not r["stable"]]
            ax.plot([w[i] for i in unstable], [p[i] for i in unstable], "x", color=color, ms=4)
        else:
            ax.plot(w, p, "o", color=color, ms=5, mfc="none", label=f"{name} (points)", zorder=2)
    s = results["summary"]
    for e in s["arclength"]["events"]:
        if e["kind"] == "limit_point":
            ax.axhline(e["lambda"] * LOAD, color="gray", lw=0.8, ls=":")
    ax.set_xlabel("downward deflection of the centre (mm)")
    ax.set_ylabel("central load (N)")
    ax.set_title("snap-through: x = unstable; load control cannot follow the falling branch")
    notes = [
        f"{k}: {v['status']}, events {[ev['kind'] for ev in v['events']]}" for k, v in s.items() if isinstance(v, dict)
    ]
    ax.text(0.02, 0.02, "\n".join(notes), transform=ax.transAxes, fontsize=7, va="bottom")
    ax.legend(fontsize=8, loc="upper left")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
