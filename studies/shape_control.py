"""Shape control: three point forces along a cantilever (at L/3, 2L/3 and L) that put its tip on a target
with the least sum of squared forces, planar (Euler–Bernoulli cable, the Table 2 beam) and spatial (Om–Sh 3D,
the same beam, nu = 0).

Each case is solved twice: from the straight reference with zero forces (the naive start) and with the
penalty continuation of :class:`ancf_casadi.control.ShapeControl` (the default).  Every optimum reports the
lowest eigenvalue of the scaled tangent (``stable`` = it is positive) and is checked by the forward solve
``solve_static`` from the reference under the optimal forces (``forward_max_diff``: the largest difference
of the nodal coordinates, m).  ``shape_control.csv`` has one row per case and start;
``shape_control_shapes.csv`` the deformed centrelines (``case,target,start,X,x,y,z``); the figure shows,
per case, the target where the naive start ends unstable, or else where the two starts differ most in effort.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.control import ShapeControl, forward_check, point_forces

from ._cli import study_main
from ._io import save_figure, write_csv, write_tables

NAME = "shape_control"
# the naive start from the straight beam is kept for comparison: where it stops at max_iter (or on an unstable
# optimum) and the penalty start succeeds, that is the result the study shows
EXPECTED_FAILURES = "the start from the straight beam is the comparison the study makes (see start = reference)"
TITLE = "Shape control: three point forces that put a cantilever's tip on a target with least effort"
AT = (1.0 / 3.0, 2.0 / 3.0, 1.0)
CASES = {  # name: (element, law, nu, elements (full, fast), targets; the first is plotted)
    # the tip positions (rounded to 1 mm) of the cable under a tip force of 300, 100, 500 and 800 N
    "planar": (
        "cable",
        ac.plane_stress,
        0.3,
        (8, 6),
        ((0.861, -0.462), (0.978, -0.192), (0.746, -0.602), (0.624, -0.704)),
    ),
    # nu = 0: Om–Sh 3D has constant section strains and locks in Poisson bending otherwise
    "spatial": ("omsh3d", ac.isotropic, 0.0, (4, 4), ((0.9, -0.3, 0.25),)),
}
COLUMNS = (
    "case",
    "target",
    "start",
    "element",
    "n_elements",
    "target_x",
    "target_y",
    "target_z",
    "tip_x",
    "tip_y",
    "tip_z",
    "target_error",
    "forces_N",
    "effort_N2",
    "min_eig",
    "stable",
    "forward_converged",
    "forward_max_diff",
    "success",
    "iterations",
    "solves",
    "build_s",
    "solve_s",
    "n_variables",
    "n_constraints",
    "status",
)


def _model(element: str, law, nu: float, n: int) -> ac.Model:
    beam = ac.Beam(element, 1.0, 0.01, 0.01, n)
    return ac.Model(beam, law(2e11, nu, shear_factor=ac.paper_shear_factor(nu)), [ac.Clamp(0.0)], [])


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_all = time.perf_counter()
    rows, shapes, export = [], [], {}
    for case, (element, law, nu, meshes, targets) in CASES.items():
        n = meshes[1] if fast else meshes[0]
        model = _model(element, law, nu, n)
        forces = point_forces(model, AT)
        sc = ShapeControl(model, forces, (1.0,))
        for k, start in ((k, s) for k in range(len(targets)) for s in ("reference", "penalty")):
            target = targets[k]
            res = sc.solve(target, start=start)
            diff, converged = forward_check(model, forces, res)
            t3 = np.zeros(3)
            t3[: len(target)] = target
            tip = np.zeros(3)
            tip[: len(target)] = res.positions
            rows.append(
                {
                    "case": case,
                    "target": k,
                    "start": start,
                    "element": element,
                    "n_elements": n,
                    "target_x": t3[0],
                    "target_y": t3[1],
                    "target_z": t3[2],
                    "tip_x": tip[0],
                    "tip_y": tip[1],
                    "tip_z": tip[2],
                    "target_error": res.target_error,
                    "forces_N": " ".join(f"{u:.6g}" for u in res.u),
                    "effort_N2": res.effort,
                    "min_eig": res.min_eig,
                    "stable": res.stable,
                    "forward_converged": converged,
                    "forward_max_diff": diff,
                    "success": res.success,
                    "iterations": res.iterations,
                    "solves": res.solves,
                    "build_s": res.build_s,
                    "solve_s": res.solve_s,
                    "n_variables": res.n_variables,
                    "n_constraints": res.n_constraints,
                    "status": res.return_status,
                }
            )
            q = model.full(res.x)
            for X in np.linspace(0.0, 1.0, 41):
                p = np.zeros(3)
                p[: model.beam.dim] = model.point(q, X)[0]
                shapes.append({"case": case, "target": k, "start": start, "X": X, "x": p[0], "y": p[1], "z": p[2]})
            if start == "penalty" and k == 0:
                # the exported Function, re-solved for a nearby target
                fn = sc.to_function(res)
                near = np.asarray(target) + 0.02
                t0 = time.perf_counter()
                u_near = np.asarray(fn(near)).ravel()
                solve_s = time.perf_counter() - t0
                export[case] = {
                    "target": near.tolist(),
                    "forces_N": u_near.tolist(),
                    "solve_s": solve_s,
                    "max_diff_to_direct_solve_N": float(np.max(np.abs(u_near - sc.solve(near).u))),
                }
    return {"rows": rows, "shapes": shapes, "export": export, "total_s": time.perf_counter() - t_all}


def headline(results: dict) -> str:
    """The largest distance of a tip from its target, over the cases that converged (the others are listed
    as failures above the headline)."""
    rows = [r for r in results["rows"] if r["success"]]
    if not rows:
        return "no case converged"
    worst = max(float(r["target_error"]) for r in rows)
    return f"largest tip distance from its target {worst:.1e} m over {len(rows)} converged cases"


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    summary = {"cases": results["rows"], "export": results["export"], "total_s": results["total_s"]}
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, summary)
    shape_columns = ("case", "target", "start", "X", "x", "y", "z")
    paths.append(write_csv(out_dir / f"{NAME}_shapes.csv", results["shapes"], shape_columns))
    paths.append(_plot(results, out_dir / f"{NAME}.png"))
    return paths


def _plot(results: dict, path: Path) -> Path:
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    styles = {"reference": ("C3", "from the reference"), "penalty": ("C0", "penalty continuation")}
    for ax, case in zip(axes, CASES, strict=True):
        ax.plot([0.0, 1.0], [0.0, 0.0], "k:", label="reference")
        rows = {(r["target"], r["start"]): r for r in results["rows"] if r["case"] == case}

        def contrast(k, rows=rows):  # an unstable naive optimum first, then the largest effort ratio
            ref, pen = rows[k, "reference"], rows[k, "penalty"]
            return (not ref["stable"], ref["effort_N2"] / max(pen["effort_N2"], 1e-300))

        k0 = max({k for k, _ in rows}, key=contrast)
        row0 = next(r for r in results["rows"] if r["case"] == case and r["target"] == k0)
        spatial = row0["target_z"] != 0.0
        for row in (r for r in results["rows"] if r["case"] == case and r["target"] == k0):
            color, label = styles[row["start"]]
            pts = [s for s in results["shapes"] if (s["case"], s["target"], s["start"]) == (case, k0, row["start"])]
            xs, ys, zs = (np.array([p[c] for p in pts]) for c in "xyz")
            flag = "stable" if row["stable"] else "UNSTABLE"
            fwd = ("" if row["forward_max_diff"] < 1e-6 else "not ") + "reached by the forward solve"
            ok = "" if row["success"] else f" ({row['status']})"
            label = f"{label}{ok}: |F| = {np.sqrt(row['effort_N2']):.0f} N, {flag}, {fwd}"
            ls = "--" if row["start"] == "reference" else "-"
            ax.plot(xs, ys, color=color, ls=ls, label=label + (" (y)" if spatial else ""))
            if spatial:
                ax.plot(xs, zs, color=color, ls=ls, lw=3, alpha=0.4, label="  the same, z")
        ax.plot([row0["target_x"]], [row0["target_y"]], "k*", ms=12, label="target" + (" (y)" if spatial else ""))
        if spatial:
            ax.plot([row0["target_x"]], [row0["target_z"]], "k^", ms=9, label="target (z)")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y, z (m)" if spatial else "y (m)")
        ax.set_title(f"{case}: {row0['element']}, {row0['n_elements']} elements, forces at L/3, 2L/3, L", fontsize=9)
        ax.legend(fontsize=6.5, loc="upper left" if spatial else "lower left")
    return save_figure(fig, path)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
