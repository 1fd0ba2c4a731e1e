"""Elastica: the slender cantilever (Table 1 beam) under a dead tip load up to P L^2 / EI = 10, every
planar element and mesh against the independent elliptic-integral solution (``ancf_casadi.analytic``).

It measures large-rotation locking: the shear-deformable elements carry bending by the rotation of a
linearly interpolated r_Y, which shortens inside an element as the section turns (spurious eps_y) and
gives a curvature constant per element; the cables carry it by the centreline's exact curvature.
``rel_error`` is the larger of the two tip components' relative errors.  The work-precision panel sets the
worst error of each path against its CPU time.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "elastica"
TITLE = "Elastica: slender cantilever under a dead tip load, P L^2/EI up to 10, against the exact elastica"
ELEMENTS = ("omsh", "patsh", "ne", "ne_ans", "cable", "cable5")
MESHES = (5, 10, 20, 40)
ALPHAS = tuple(np.round(np.arange(0.5, 10.01, 0.5), 10))
COLUMNS = ("element", "n_elements", "load_parameter", "tip_ux", "tip_uy", "ref_ux", "ref_uy", "rel_error", "path_s")
L, H, W, E, NU = 1.0, 0.01, 0.01, 2e11, 0.3


def model(element: str, n: int, alpha_max: float) -> ac.Model:
    beam = ac.Beam(element, L, H, W, n)
    EI = E * beam.second_moment
    mat = ac.plane_stress(E, NU, shear_factor=ac.paper_shear_factor(NU))
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointForce(L, (0.0, -alpha_max * EI / L**2))])


def run(fast: bool = False, progress: bool | None = None) -> dict:
    meshes = (10,) if fast else MESHES
    alphas = (1.0, 2.0, 5.0, 10.0) if fast else ALPHAS
    refs = {a: ac.analytic.cantilever_elastica(a) for a in alphas}
    rows = []
    bar = Progress(len(ELEMENTS) * len(meshes), "elastica", progress)
    for element in ELEMENTS:
        for n in meshes:
            m = model(element, n, alphas[-1])
            t0 = time.process_time()
            x = np.zeros(m.n_free)
            prepared = ac.Newton().prepare(m)
            solved = []
            lam = 0.0
            for a in alphas:
                sol = ac.solve_static(m, prepared=prepared, lam=a / alphas[-1], x0=x, lam0=lam)
                x, lam = sol.x, sol.lam
                solved.append((a, sol.tip()["displacement"]))
            path_s = time.process_time() - t0
            for a, d in solved:
                ref = refs[a]
                rel = max(abs(d[0] / L - ref.ux) / abs(ref.ux), abs(d[1] / L - ref.uy) / abs(ref.uy))
                rows.append(
                    {
                        "element": element,
                        "n_elements": n,
                        "load_parameter": a,
                        "tip_ux": d[0],
                        "tip_uy": d[1],
                        "ref_ux": ref.ux * L,
                        "ref_uy": ref.uy * L,
                        "rel_error": rel,
                        "path_s": path_s,
                    }
                )
            bar.advance(f"{element} n={n}")
    return {"rows": rows, "meshes": meshes, "alphas": alphas}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    ax = axes[0]
    dense = np.linspace(0.0, results["alphas"][-1], 101)[1:]
    ref = [ac.analytic.cantilever_elastica(a) for a in dense]
    ax.plot([1 + r.ux for r in ref], [r.uy for r in ref], "k-", lw=2, label="elastica (exact)")
    n_show = 10 if 10 in results["meshes"] else results["meshes"][0]
    for i, el in enumerate(ELEMENTS):
        sel = [r for r in rows if r["element"] == el and r["n_elements"] == n_show]
        ax.plot(
            [L + r["tip_ux"] for r in sel],
            [r["tip_uy"] for r in sel],
            "o--",
            ms=3,
            color=f"C{i}",
            label=f"{ac.get_element(el).label}, {n_show} el.",
        )
    ax.set_xlabel("tip x (m)")
    ax.set_ylabel("tip y (m)")
    ax.set_title("tip path, P L^2/EI = 0 ... 10")
    ax.legend(fontsize=7)
    ax.set_aspect("equal")
    ax = axes[1]
    for i, el in enumerate(ELEMENTS):
        for a, style in ((1.0, ":"), (10.0, "-")):
            sel = [r for r in rows if r["element"] == el and r["load_parameter"] == a]
            if sel:
                ax.loglog(
                    [r["n_elements"] for r in sel],
                    [r["rel_error"] for r in sel],
                    style,
                    marker="o",
                    ms=3,
                    color=f"C{i}",
                    label=f"{ac.get_element(el).label}, PL²/EI={a:g}",
                )
    ax.axhline(6e-4, color="r", lw=1, ls="--", label="6e-4")
    ax.set_xlabel("number of elements")
    ax.set_ylabel("relative tip error")
    ax.set_title("error against elements (locking)")
    ax.legend(fontsize=6, ncol=2)
    ax = axes[2]
    for i, el in enumerate(ELEMENTS):
        pts = []
        for n in results["meshes"]:
            sel = [r for r in rows if r["element"] == el and r["n_elements"] == n]
            pts.append((sel[0]["path_s"], max(r["rel_error"] for r in sel), n))
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{i}", label=ac.get_element(el).label)
        for t, e, n in pts:
            ax.annotate(str(n), (t, e), fontsize=6)
    ax.set_xlabel("CPU time of the load path (s)")
    ax.set_ylabel("worst relative tip error on the path")
    ax.set_title("work-precision (labels: elements)")
    ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
