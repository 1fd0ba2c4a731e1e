"""The Princeton beam experiment (Dowell & Traybar 1975): a cantilever loaded at its tip by a weight whose
direction is rotated from -Y (the stiff, in-plane direction) towards +Z (the weak one).

L = 0.508 m, section 12.3777e-3 m along Y by 3.2024e-3 m along Z (aluminium, E = 71.7e9 Pa, nu = 0.31),
clamped (paper clamp), dead tip loads of 8.896 N and 13.345 N at beta = 0, 15, ..., 90 degrees.  The
strong–weak coupling through large deflection (and the twist it brings) is what the test is about: at
beta = 90 the weak-axis deflection is about 40 % of the length.  Each spatial element (10 elements) is set
against linear beam theory (valid for small deflections only) and against ``shen`` (complete quadratic
section), the most complete model here; the experiment's points are not reproduced from memory.
Columns ``element,load_N,beta_deg,tip_ux,tip_uy,tip_uz,linear_uy,linear_uz,iterations``.
"""

from __future__ import annotations

import math
from pathlib import Path

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "princeton"
TITLE = "Princeton beam (Dowell & Traybar): tip load rotated from the stiff to the weak axis"
COLUMNS = ("element", "load_N", "beta_deg", "tip_ux", "tip_uy", "tip_uz", "linear_uy", "linear_uz", "iterations")
ELEMENTS = ("shen", "ne3d_eas", "ne3d", "omsh3d")
L, H, W, E, NU = 0.508, 12.3777e-3, 3.2024e-3, 71.7e9, 0.31
LOADS = (8.896, 13.345)
BETAS = tuple(range(0, 91, 15))


def model(element: str, n: int, load: float, beta_deg: float) -> ac.Model:
    b = math.radians(beta_deg)
    beam = ac.Beam(element, L, H, W, n)
    mat = ac.isotropic(E, NU, shear_factor=ac.paper_shear_factor(NU))
    force = (0.0, -load * math.cos(b), load * math.sin(b))
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointForce(L, force)], threads=2)


def run(fast: bool = False, progress: bool | None = None) -> dict:
    n = 4 if fast else 10
    betas = (0, 45, 90) if fast else BETAS
    loads = LOADS[-1:] if fast else LOADS
    elements = ELEMENTS[:2] if fast else ELEMENTS
    EIz, EIy = E * W * H**3 / 12, E * H * W**3 / 12
    rows = []
    bar = Progress(len(elements) * len(loads) * len(betas), "Princeton beam", progress)
    for element in elements:
        for load in loads:
            for beta in betas:
                m = model(element, n, load, beta)
                sol = ac.solve_static(m, ac.Newton(), steps=5)
                d = sol.tip()["displacement"]
                b = math.radians(beta)
                rows.append(
                    {
                        "element": element,
                        "load_N": load,
                        "beta_deg": beta,
                        "tip_ux": d[0],
                        "tip_uy": d[1],
                        "tip_uz": d[2],
                        "linear_uy": -load * math.cos(b) * L**3 / (3 * EIz),
                        "linear_uz": load * math.sin(b) * L**3 / (3 * EIy),
                        "iterations": sol.iterations,
                    }
                )
                bar.advance(f"{element} {load} N beta={beta}")
    return {"rows": rows}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    elements = list(dict.fromkeys(r["element"] for r in rows))
    loads = sorted({r["load_N"] for r in rows})
    for i, el in enumerate(elements):
        for load, style in zip(loads, ("--", "-"), strict=False):
            sel = [r for r in rows if r["element"] == el and r["load_N"] == load]
            beta = [r["beta_deg"] for r in sel]
            lbl = f"{ac.get_element(el).label}, {load} N"
            axes[0].plot(beta, [-r["tip_uy"] * 1e3 for r in sel], style, marker="o", ms=3, color=f"C{i}", label=lbl)
            axes[1].plot(beta, [r["tip_uz"] * 1e3 for r in sel], style, marker="o", ms=3, color=f"C{i}", label=lbl)
            axes[2].plot(beta, [-r["tip_ux"] * 1e3 for r in sel], style, marker="o", ms=3, color=f"C{i}", label=lbl)
    sel = [r for r in rows if r["element"] == elements[0] and r["load_N"] == loads[-1]]
    axes[0].plot([r["beta_deg"] for r in sel], [-r["linear_uy"] * 1e3 for r in sel], "k:", label="linear theory")
    axes[1].plot([r["beta_deg"] for r in sel], [r["linear_uz"] * 1e3 for r in sel], "k:", label="linear theory")
    axes[0].set_ylabel("stiff-axis deflection -u_y (mm)")
    axes[1].set_ylabel("weak-axis deflection u_z (mm)")
    axes[2].set_ylabel("axial shortening -u_x (mm)")
    for ax in axes:
        ax.set_xlabel("load angle beta (deg)")
        ax.legend(fontsize=6)
    axes[1].set_ylim(0, None)
    fig.suptitle("Princeton beam: tip displacements against the load angle (10 elements)")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
