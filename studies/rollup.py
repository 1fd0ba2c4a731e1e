"""Roll-up: the slender cantilever under a tip moment M = 2 pi k EI / L, k up to 1, so that the beam rolls
into a full circle; tip path against the analytical circle (radius L / (2 pi k)) for every planar element.

The moment is a conservative rotation potential, unwrapped along the beam (it stays correct past a rotation
of pi).  On an element with a cross-section (NE, NE-ANS, Pat-Sh, Om-Sh) it turns the tip *section* (the angle
of r_Y, ``formulation="section"``): the end moment of a continuum.  Put on the centreline tangent r_X
(``"rotation"``) it is a couple at a point, which a continuum does not carry: the last element shears into a
kink that sharpens with the mesh (NE at k = 1: largest Green strain 0.046, 0.092, 0.190 with 80, 160, 320
elements, against the bending strain 0.029), and NE with 640 elements stops at k = 0.7378, where the kink's
strain (0.316) reaches St. Venant-Kirchhoff's compressive limit and the tangent turns singular (its second
eigenvalue falls from 0.06 to 1.5e-3 within dk = 1e-5).  On the section the strain stays at 0.029 up to
640 elements and the meshes converge.  A cable's section stays normal to r_X: its moment is on r_X.
``error`` is the distance of the tip from the circle's, over L.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "rollup"
TITLE = "Roll-up: a tip moment bends the slender cantilever into a full circle"
ELEMENTS = ("omsh", "patsh", "ne", "ne_ans", "cable", "cable5")
MESHES = (5, 10, 20, 40)
KS = tuple(np.round(np.arange(0.05, 1.0001, 0.05), 10))
REPORT_KS = (0.25, 0.5, 0.75, 1.0)
COLUMNS = ("element", "n_elements", "k", "tip_ux", "tip_uy", "tip_rotation", "ref_ux", "ref_uy", "error", "path_s")
L, H, W, E, NU = 1.0, 0.01, 0.01, 2e11, 0.3


def formulation(element: str) -> str:
    """The moment's formulation on ``element``: on the tip section where the element has one (the module
    documentation says why), on r_X for a cable."""
    return "section" if ac.get_element(element).has_section else "rotation"


def model(element: str, n: int, moment: str | None = None) -> ac.Model:
    """The roll-up beam with ``n`` elements; ``moment`` overrides the formulation of the tip moment."""
    beam = ac.Beam(element, L, H, W, n)
    EI = E * beam.second_moment
    mat = ac.plane_stress(E, NU, shear_factor=ac.paper_shear_factor(NU))
    tip = ac.PointMoment(L, 2 * math.pi * EI / L, formulation=moment or formulation(element))
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [tip])


def roll(element: str, n: int, ks=KS) -> tuple[list[dict], list[np.ndarray], float]:
    """Solve along k; returns rows, the nodal coordinates at each k, and the CPU time."""
    m = model(element, n)
    prepared = ac.Newton().prepare(m)
    t0 = time.process_time()
    x, lam, rows, shapes = np.zeros(m.n_free), 0.0, [], []
    for k in ks:
        sol = ac.solve_static(m, prepared=prepared, lam=k, x0=x, lam0=lam)
        x, lam = sol.x, sol.lam
        tip = sol.tip()
        ux, uy, _ = ac.analytic.circular_arc_tip(2 * math.pi * k)
        d = tip["displacement"]
        rows.append(
            {
                "element": element,
                "n_elements": n,
                "k": k,
                "tip_ux": d[0],
                "tip_uy": d[1],
                "tip_rotation": tip["rotation"],
                "ref_ux": ux * L,
                "ref_uy": uy * L,
                "error": math.hypot(d[0] - ux * L, d[1] - uy * L) / L,
            }
        )
        shapes.append(sol.q)
    cpu = time.process_time() - t0
    for r in rows:
        r["path_s"] = cpu
    return rows, shapes, cpu


def run(fast: bool = False, progress: bool | None = None) -> dict:
    meshes = (20,) if fast else MESHES
    ks = tuple(np.round(np.arange(0.1, 1.0001, 0.1), 10)) if fast else KS
    rows, shapes = [], {}
    bar = Progress(len(ELEMENTS) * len(meshes), "roll-up", progress)
    for element in ELEMENTS:
        for n in meshes:
            r, s, _ = roll(element, n, ks)
            rows += r
            shapes[(element, n)] = s
            bar.advance(f"{element} n={n}")
    return {"rows": rows, "meshes": meshes, "ks": ks, "shapes": shapes}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    ax = axes[0]
    n_show = 20 if 20 in results["meshes"] else results["meshes"][-1]
    xs = np.linspace(0.0, L, 201)
    for j, el in enumerate(("ne", "cable5")):
        m = model(el, n_show)
        for i, k in enumerate(results["ks"]):
            shown = [c for c, r in enumerate(REPORT_KS) if abs(k - r) < 1e-9]
            if not shown:
                continue
            q = results["shapes"][(el, n_show)][i]
            pts = np.array([m.point(q, x)[0] for x in xs])
            ax.plot(
                pts[:, 0],
                pts[:, 1],
                ["-", "--"][j],
                color=f"C{shown[0] + 2 * j}",
                lw=1.5,
                label=f"{ac.get_element(el).label}, k={k:g}",
            )
            radius = L / (2 * math.pi * k)
            t = np.linspace(0, 2 * math.pi * k, 200)
            ax.plot(radius * np.sin(t), radius * (1 - np.cos(t)), "k:", lw=0.8)
    ax.set_aspect("equal")
    ax.set_title(f"deformed beams ({n_show} elements) and exact arcs (dotted)")
    ax.legend(fontsize=6, ncol=2)
    ax = axes[1]
    for i, el in enumerate(ELEMENTS):
        sel = [r for r in rows if r["element"] == el and abs(r["k"] - 1.0) < 1e-9]
        ax.loglog(
            [r["n_elements"] for r in sel],
            [max(r["error"], 1e-9) for r in sel],
            "o-",
            color=f"C{i}",
            label=ac.get_element(el).label,
        )
    ax.axhline(1e-3, color="r", ls="--", lw=1, label="1e-3 L")
    ax.set_xlabel("number of elements")
    ax.set_ylabel("tip error / L at k = 1 (full circle)")
    ax.set_title("error against elements")
    ax.legend(fontsize=7)
    ax = axes[2]
    for i, el in enumerate(ELEMENTS):
        pts = []
        for n in results["meshes"]:
            sel = [r for r in rows if r["element"] == el and r["n_elements"] == n]
            pts.append((sel[0]["path_s"], max(r["error"] for r in sel)))
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{i}", label=ac.get_element(el).label)
    ax.set_xlabel("CPU time of the path (s)")
    ax.set_ylabel("worst tip error / L on the path")
    ax.set_title("work-precision")
    ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
