"""Table 5 along its load path: what the paper's single numbers hide.

The thick cantilever (L = 1, h = 0.5, w = 0.1, E = 2e11, nu = 0.3) under a dead tip force rising to 1e8 N
(load factor lambda), the paper's settings (``static_tables``).  Along the path: tip displacements, the
tip rotation (16 degrees at full load), the change of the root section's height (the paper clamp lets it
contract laterally, the full clamp does not) and stability.  ``shen`` runs twice in 3D: with mirror
symmetry (the in-plane path of the table) and without, by load control with Newton (it stays in the
plane, and the lowest eigenvalue of the tangent turns negative: lateral–torsional buckling) and with
IPOPT (which follows the buckled, twisted branch).  Columns
``element,lambda,tip_ux,tip_uy,tip_uz,tip_rotation,root_height_change,stable``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables
from .static_tables import CASES, build_model

NAME = "table5_path"
TITLE = "Table 5 along its load path: rotation, root contraction, stability, sideways buckling in 3D"
COLUMNS = ("element", "lambda", "tip_ux", "tip_uy", "tip_uz", "tip_rotation", "root_height_change", "stable")
RUNS = (  # label, element, symmetry, corrector
    ("omsh", "omsh", True, "newton"),
    ("patsh", "patsh", True, "newton"),
    ("ne", "ne", True, "newton"),
    ("ne_ans", "ne_ans", True, "newton"),
    ("shen", "shen", True, "newton"),
    ("shen_3d_newton", "shen", False, "newton"),
    ("shen_3d_ipopt", "shen", False, "ipopt"),
)


def run(fast: bool = False, progress: bool | None = None) -> dict:
    case = CASES["thick_force"]
    n = 5 if fast else 10
    steps = 5 if fast else 20
    rows, summary = [], {}
    bar = Progress(len(RUNS), "table 5 path", progress)
    for label, element, symmetry, corrector in RUNS:
        model = build_model(case, element, n, symmetry=symmetry)
        solver = ac.Newton() if corrector == "newton" else ac.Ipopt()
        path = ac.continue_path(model, ac.LoadControl(steps=steps, corrector=solver), lam_end=1.0)
        h = case.height
        for p, r in zip(path.points, path.table(), strict=True):
            q = model.full(p.x)
            top, bottom = (model.material_point(q, 0.0, s * h / 2) for s in (1, -1))
            rows.append(
                {
                    "element": label,
                    "lambda": r["lambda"],
                    "tip_ux": r["tip_ux"],
                    "tip_uy": r["tip_uy"],
                    "tip_uz": r["tip_uz"],
                    "tip_rotation": r["tip_rotation"],
                    "root_height_change": float(top[1] - bottom[1] - h),
                    "stable": r["stable"],
                }
            )
        unstable = [r["lambda"] for r in rows if r["element"] == label and not r["stable"]]
        summary[label] = {
            "status": path.status.value,
            "n_elements": n,
            "first_unstable_lambda": min(unstable, default=None),
            "events": [{"kind": e.kind.value, "lambda": e.lam} for e in path.events],
            "tip_uy_end": rows[-1]["tip_uy"],
            "tip_uz_end": rows[-1]["tip_uz"],
        }
        bar.advance(label)
    return {"rows": rows, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    labels = [r[0] for r in RUNS]
    for i, label in enumerate(labels):
        sel = [r for r in rows if r["element"] == label]
        lam = np.array([r["lambda"] for r in sel])
        stable = np.array([r["stable"] for r in sel])
        style = "--" if "3d" in label else "-"
        axes[0].plot(lam, [-r["tip_uy"] for r in sel], style, color=f"C{i}", label=label)
        axes[0].plot(
            lam[~stable], [-r["tip_uy"] for r, s in zip(sel, stable, strict=True) if not s], "x", color=f"C{i}"
        )
        axes[1].plot(lam, [np.degrees(-r["tip_rotation"]) for r in sel], style, color=f"C{i}", label=label)
        if "3d" in label:
            axes[1].plot(lam, [r["tip_uz"] * 100 for r in sel], ":", color=f"C{i}", label=f"{label}: tip z (cm)")
        axes[2].plot(lam, [r["root_height_change"] * 1e6 for r in sel], style, color=f"C{i}", label=label)
    axes[0].set_ylabel("tip deflection (m)")
    axes[0].set_title("deflection (x: unstable)")
    axes[1].set_ylabel("tip rotation (deg); sideways tip z (cm)")
    axes[1].set_title("rotation, and the buckled 3D branch")
    axes[2].set_ylabel("root section height change (µm)")
    axes[2].set_title("lateral contraction at the clamp")
    for ax in axes:
        ax.set_xlabel("load factor (x 1e8 N)")
        ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
