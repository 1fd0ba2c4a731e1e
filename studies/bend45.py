"""Bathe & Bolourchi's 45-degree bend: a cantilever arc of radius 100 in over 45 degrees under an
out-of-plane tip force of 300, 450 and 600 lb, every spatial element against the exact rod.

Axes: the arc lies in the X-Y plane, starts at the origin (clamped) tangent to +X and curves towards +Y;
the force is along +Z.  Section 1 in x 1 in, E = 1e7 psi, nu = 0.  Bathe & Bolourchi (1979) publish the
8-element tip displacements (-13.4, 53.4, -23.5) at 600 lb, in the axes here (u_y, u_z, u_x).

Two rods by shooting (``ancf_casadi.analytic.bend45_rod``): ``shooting`` with the St. Venant torsion
constant of the square, J = 0.1406 a^4 (the benchmark), and ``shooting_no_warping`` with J = a^4 / 6, the
polar moment: the continuum elements here have no warping field (their displacements are at most quadratic
over the section), so their torsional stiffness is G I_p, and with the plain material (series ``omsh3d_k1``)
they converge to the second rod, 0.5 % of the tip displacement away from the first.  The other series scale
the shear moduli by ``k = J / I_p = 0.8436`` (the material's ``shear_factor``), so that the elements' torsional
stiffness is G J; the transverse shear they soften with it changes the tip by about 2e-4 of its displacement
(P L / (k G A) against 60 in).  The spatial cable ``cable3d`` is not in this study: it has no torsional
stiffness, and the out-of-plane force twists the bend, so its tangent is singular from the first step
(Newton fails; the support check reports the free rotation about the axis).

Outputs: ``bend45.csv`` (``element,n_elements,load,tip_x,tip_y,tip_z``, tip positions in in),
``bend45_convergence.csv`` (600 lb, errors over the length of the reference tip displacement),
``bend45_summary.json``, ``bend45.png``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi import analytic as an
from ancf_casadi.analytic import structures as st
from ancf_casadi.model.geometry import Arc
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_csv, write_tables

NAME = "bend45"
TITLE = "Bathe-Bolourchi 45-degree bend under an out-of-plane tip force: spatial elements against the exact rod"
COLUMNS = ("element", "n_elements", "load", "tip_x", "tip_y", "tip_z")
CONVERGENCE_COLUMNS = ("element", "n_elements", "tip_x", "tip_y", "tip_z", "error_vs_rod", "error_vs_rod_no_warping")
TORSION_FACTOR = st.BEND45_TORSION * 6  # J / I_p of the square: 0.1406 / (1/6) = 0.8436
# series: label -> (element, shear factor, meshes); "_k1" without the torsion correction
SERIES = {
    "omsh3d": ("omsh3d", TORSION_FACTOR, (8, 16, 32, 64)),
    "shen": ("shen", TORSION_FACTOR, (8, 16, 32)),
    "ne3d": ("ne3d", TORSION_FACTOR, (8, 16, 32)),
    "ne3d_eas": ("ne3d_eas", TORSION_FACTOR, (8, 16, 32)),
    "omsh3d_k1": ("omsh3d", 1.0, (8, 16, 32, 64)),
}
FAST = {"omsh3d": ("omsh3d", TORSION_FACTOR, (16, 32))}
LENGTH = st.BEND45_RADIUS * math.pi / 4
REFERENCE_TIP = np.array([st.BEND45_RADIUS * math.sin(math.pi / 4), st.BEND45_RADIUS * (1 - math.cos(math.pi / 4)), 0])
BATHE_BOLOURCHI_600 = REFERENCE_TIP + np.array([-23.5, -13.4, 53.4])


def _xyz(tip) -> dict:
    return {"tip_x": float(tip[0]), "tip_y": float(tip[1]), "tip_z": float(tip[2])}


def model(element: str, n: int, shear_factor: float = TORSION_FACTOR) -> ac.Model:
    beam = ac.Beam(element, None, st.BEND45_SIDE, st.BEND45_SIDE, n, geometry=Arc(st.BEND45_RADIUS, math.pi / 4))
    mat = ac.isotropic(st.BEND45_E, 0.0, shear_factor=shear_factor)
    return ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointForce(LENGTH, (0.0, 0.0, max(st.BEND45_LOADS)))])


def rods() -> dict[str, an.Rod]:
    rod = an.bend45_rod()
    G = st.BEND45_E / 2
    return {"shooting": rod, "shooting_no_warping": dataclasses.replace(rod, GJ=G * st.BEND45_SIDE**4 / 6)}


def element_tips(element: str, n: int, shear_factor: float) -> list[np.ndarray]:
    """Tip positions at the three loads, each solve starting from the previous equilibrium."""
    m = model(element, n, shear_factor)
    top = max(st.BEND45_LOADS)
    tips, sol, lam0 = [], None, 0.0
    for load in st.BEND45_LOADS:
        lam = load / top
        sol = ac.solve_static(m, ac.Newton(), lam=lam, x0=None if sol is None else sol.x, lam0=lam0, steps=4)
        tips.append(np.asarray(sol.tip()["position"], dtype=float))
        lam0 = lam
    return tips


def run(fast: bool = False, progress: bool | None = None) -> dict:
    rows, ref600 = [], {}
    for name, rod in rods().items():
        for load in st.BEND45_LOADS:
            tip = an.solve_rod(rod, force=(0.0, 0.0, load), steps=400).tip
            rows.append({"element": name, "n_elements": 0, "load": load, **_xyz(tip)})
        ref600[name] = tip
    rows.append(
        {"element": "bathe_bolourchi_1979", "n_elements": 8, "load": 600.0,
         **_xyz(BATHE_BOLOURCHI_600)}
    )  # fmt: skip
    scale = float(np.linalg.norm(ref600["shooting"] - REFERENCE_TIP))
    series = FAST if fast else SERIES
    convergence = []
    bar = Progress(sum(len(v[2]) for v in series.values()), "bend45", progress)
    for label, (name, factor, ns) in series.items():
        for n in ns:
            tips = element_tips(name, n, factor)
            element = label
            for load, tip in zip(st.BEND45_LOADS, tips, strict=True):
                rows.append({"element": element, "n_elements": n, "load": load,
                             **_xyz(tip)})  # fmt: skip
            tip = tips[-1]
            convergence.append(
                {
                    "element": element,
                    "n_elements": n,
                    **_xyz(tip),
                    "error_vs_rod": float(np.linalg.norm(tip - ref600["shooting"])) / scale,
                    "error_vs_rod_no_warping": float(np.linalg.norm(tip - ref600["shooting_no_warping"])) / scale,
                }
            )
            bar.advance(f"{element} {n}")
    best = min(convergence, key=lambda r: r["error_vs_rod"])
    summary = {
        "rod_tip_600": ref600["shooting"].tolist(),
        "rod_no_warping_tip_600": ref600["shooting_no_warping"].tolist(),
        "bathe_bolourchi_tip_600": BATHE_BOLOURCHI_600.tolist(),
        "rod_vs_bathe_bolourchi": float(np.linalg.norm(ref600["shooting"] - BATHE_BOLOURCHI_600)) / scale,
        "rod_no_warping_vs_rod": float(np.linalg.norm(ref600["shooting_no_warping"] - ref600["shooting"])) / scale,
        "best": best,
    }
    return {"rows": rows, "convergence": convergence, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    paths.append(write_csv(out_dir / f"{NAME}_convergence.csv", results["convergence"], CONVERGENCE_COLUMNS))
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    rows = results["rows"]
    for i, name in enumerate(("shooting", "shooting_no_warping")):
        sel = [r for r in rows if r["element"] == name]
        loads = [0.0] + [r["load"] for r in sel]
        for k, (comp, mark) in enumerate((("tip_x", "-"), ("tip_y", "--"), ("tip_z", ":"))):
            start = REFERENCE_TIP[k]
            ax.plot(loads, [start] + [r[comp] for r in sel], mark, color=f"C{i}",
                    label=f"{name} {comp}" if i == 0 or k == 0 else None)  # fmt: skip
    conv = results["convergence"]
    for j, element in enumerate(dict.fromkeys(r["element"] for r in conv)):
        finest = max(r["n_elements"] for r in conv if r["element"] == element)
        sel = [r for r in rows if r["element"] == element and r["n_elements"] == finest]
        for comp in ("tip_x", "tip_y", "tip_z"):
            ax.plot([r["load"] for r in sel], [r[comp] for r in sel], "o", color=f"C{j + 2}", ms=4, mfc="none",
                    label=f"{element}, {finest} el." if comp == "tip_x" else None)  # fmt: skip
        s = [r for r in conv if r["element"] == element]
        ax2.loglog([r["n_elements"] for r in s], [r["error_vs_rod"] for r in s], "o-", color=f"C{j + 2}",
                   label=f"{element} vs rod (J = 0.1406 a^4)")  # fmt: skip
        if element.endswith("_k1"):  # the plain material: converges to the rod without warping
            ax2.loglog([r["n_elements"] for r in s], [r["error_vs_rod_no_warping"] for r in s], "s--",
                       color=f"C{j + 2}", label=f"{element} vs rod (J = a^4/6)")  # fmt: skip
    bb = BATHE_BOLOURCHI_600
    ax.plot([600.0] * 3, bb, "k*", ms=9, label="Bathe & Bolourchi (8 el.)")
    ax.set_xlabel("tip force (lb)")
    ax.set_ylabel("tip position x, y, z (in)")
    ax.legend(fontsize=7)
    ax2.axhline(5e-3, color="gray", ls=":", lw=0.8)
    ax2.set_xlabel("elements")
    ax2.set_ylabel("|tip - rod tip| / |rod tip displacement| at 600 lb")
    ax2.legend(fontsize=7)
    fig.suptitle("45-degree bend, tip force along +Z")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
