"""The slender and thick cantilevers of Tables 1 and 4 in 3D, loaded in and out of the plane, every spatial
element against ``shen`` (10 elements).

Slender: 10 N along -Y and -Z.  Thick (h = 0.5 along Y, w = 0.1 along Z): 1e8 N along -Y (the paper's load,
with mirror symmetry about Z = 0: without it the beam buckles sideways, ``table5_path``) and 4e6 N along -Z
(scaled by (w/h)^2 for a comparable deflection about the weak axis).  Columns
``beam,load,element,n_elements,tip_ux,tip_uy,tip_uz,shen_tip,rel_diff``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "cantilever3d"
TITLE = "Slender and thick cantilevers in 3D, loads in and out of the plane, against Shen"
COLUMNS = ("beam", "load", "element", "n_elements", "tip_ux", "tip_uy", "tip_uz", "shen_tip", "rel_diff")
ELEMENTS = ("shen", "omsh3d", "ne3d", "ne3d_eas")
CASES = {  # beam, load: (height, width, force vector, symmetric)
    ("slender", "-Y"): (0.01, 0.01, (0.0, -10.0, 0.0), False),
    ("slender", "-Z"): (0.01, 0.01, (0.0, 0.0, -10.0), False),
    ("thick", "-Y"): (0.5, 0.1, (0.0, -1e8, 0.0), True),
    ("thick", "-Z"): (0.5, 0.1, (0.0, 0.0, -4e6), False),
}


def model(element: str, n: int, height: float, width: float, force, symmetric: bool) -> ac.Model:
    beam = ac.Beam(element, 1.0, height, width, n)
    mat = ac.isotropic(2e11, 0.3, shear_factor=ac.paper_shear_factor(0.3))
    supports = [ac.Clamp(0.0, "paper")] + ([ac.Symmetry()] if symmetric else [])
    return ac.Model(beam, mat, supports, [ac.PointForce(1.0, force)], threads=2)


def run(fast: bool = False, progress: bool | None = None) -> dict:
    n = 4 if fast else 10
    cases = dict(list(CASES.items())[::3]) if fast else CASES
    rows = []
    bar = Progress(len(cases) * len(ELEMENTS), "cantilevers 3D", progress)
    for (beam, load), (h, w, force, sym) in cases.items():
        axis = 1 if load == "-Y" else 2
        shen_tip = None
        for element in ELEMENTS:
            sol = ac.solve_static(model(element, n, h, w, force, sym), ac.Newton(), steps=4)
            d = sol.tip()["displacement"]
            if element == "shen":
                shen_tip = d[axis]
            rows.append(
                {
                    "beam": beam,
                    "load": load,
                    "element": element,
                    "n_elements": n,
                    "tip_ux": d[0],
                    "tip_uy": d[1],
                    "tip_uz": d[2],
                    "shen_tip": shen_tip,
                    "rel_diff": abs(d[axis] - shen_tip) / abs(shen_tip),
                }
            )
            bar.advance(f"{beam} {load} {element}")
    return {"rows": rows}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    cases = list(dict.fromkeys((r["beam"], r["load"]) for r in rows))
    fig, ax = plt.subplots(figsize=(9, 4.8))
    width = 0.8 / len(ELEMENTS)
    for j, el in enumerate(ELEMENTS):
        vals = [next(r for r in rows if (r["beam"], r["load"]) == c and r["element"] == el) for c in cases]
        ratio = [abs(r["tip_uy"] if r["load"] == "-Y" else r["tip_uz"]) / abs(r["shen_tip"]) for r in vals]
        ax.bar(np.arange(len(cases)) + j * width, ratio, width, label=ac.get_element(el).label)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(cases)) + 0.4, [f"{b}, load {ld}" for b, ld in cases])
    ax.set_ylabel("tip deflection / Shen's")
    ax.set_ylim(0.6, 1.1)
    ax.set_title("spatial cantilevers (10 elements): deflection relative to Shen")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
