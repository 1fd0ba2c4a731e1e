"""The spin-up beam (Table 8) in 3D: a spherical joint at X = 0 (every position component fixed, free to
rotate about any axis) and the 50 N m moment about Z on the root section; compared with the planar NE.

The motion stays in the X–Y plane by symmetry, so the spatial models must reproduce the planar one where
the physics match: with nu = 0 the 3D law reduces to plane stress exactly and ``ne3d`` equals ``ne``; with
nu = 0.3 they differ by what 3D elasticity adds (the width may contract).  Columns
``element,nu,t,tip_x,tip_y,tip_z,planar_tip_x,planar_tip_y,difference``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "spinup3d"
TITLE = "Spin-up beam with a spherical joint in 3D against the planar result"
COLUMNS = ("element", "nu", "t", "tip_x", "tip_y", "tip_z", "planar_tip_x", "planar_tip_y", "difference")


def model(element: str, n: int, nu: float) -> ac.Model:
    el = ac.get_element(element)
    beam = ac.Beam(el, 1.0, 0.01, 0.1, n)
    law = ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS
    mat = ac.Material(law, 2e8, nu, 7800.0, ac.paper_shear_factor(nu))
    moment = 50.0 if el.dim == 2 else (0.0, 0.0, 50.0)
    return ac.Model(beam, mat, [ac.Pin(0.0)], [ac.PointMoment(0.0, moment)], threads=2 if el.dim == 3 else 1)


def run(fast: bool = False, progress: bool | None = None) -> dict:
    # the root bends violently (see ``spinup``): dt = 1e-3 loses the Newton solve in the first step for nu = 0
    t_end, n, dt = (0.02, 4, 5e-4) if fast else (0.1, 10, 5e-4)
    cases = (("ne3d", 0.0),) if fast else (("ne3d", 0.0), ("ne3d", 0.3), ("ne3d_eas", 0.3))
    rows, summary = [], {}
    bar = Progress(len(cases), "spin-up 3D", progress)
    planar = {}
    for element, nu in cases:
        if nu not in planar:
            planar[nu] = simulate(model("ne", n, nu), GeneralizedAlpha(0.8), t_end=t_end, dt=dt)
        ref = planar[nu].point_history()
        tr = simulate(model(element, n, nu), GeneralizedAlpha(0.8), t_end=t_end, dt=dt)
        pos = tr.point_history()
        k = min(len(pos), len(ref))
        diff = np.linalg.norm(pos[:k, :2] - ref[:k], axis=1)
        for i in range(k):
            rows.append(
                {
                    "element": element,
                    "nu": nu,
                    "t": float(tr.t[i]),
                    "tip_x": pos[i, 0],
                    "tip_y": pos[i, 1],
                    "tip_z": pos[i, 2],
                    "planar_tip_x": ref[i, 0],
                    "planar_tip_y": ref[i, 1],
                    "difference": float(diff[i]),
                }
            )
        summary[f"{element}, nu={nu}"] = {
            "status": tr.status.value,
            "max_difference_m": float(diff.max()),
            "max_abs_tip_z_m": float(np.max(np.abs(pos[:, 2]))),
            "wall_s": tr.wall_s,
            "planar_wall_s": planar[nu].wall_s,
        }
        bar.advance(f"{element} nu={nu}")
    return {"rows": rows, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    cases = list(dict.fromkeys((r["element"], r["nu"]) for r in rows))
    for i, (el, nu) in enumerate(cases):
        sel = [r for r in rows if r["element"] == el and r["nu"] == nu]
        t = [r["t"] for r in sel]
        axes[0].plot(t, [r["tip_y"] for r in sel], color=f"C{i}", label=f"{el} (3D), nu={nu}")
        axes[0].plot(t, [r["planar_tip_y"] for r in sel], ":", color=f"C{i}", label=f"ne (planar), nu={nu}")
        axes[1].semilogy(t, [max(r["difference"], 1e-16) for r in sel], color=f"C{i}", label=f"{el}, nu={nu}")
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("tip y (m)")
    axes[0].legend(fontsize=7)
    axes[0].set_title("spin-up: spatial model vs planar")
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("|tip 3D - tip planar| (m)")
    axes[1].legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
