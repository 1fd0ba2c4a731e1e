"""Poisson locking of the spatial elements, measured and removed (Table 1 beam in 3D).

The slender cantilever (L = 1, h = w = 0.01, E = 2e11, nu = 0.3, 3D Lamé law with the paper's shear factor,
the paper's clamps) under a 10 N tip force along -Y and along -Z.  In full 3D elasticity bending makes the
section's width vary with the distance from the neutral axis (eps_z = nu kappa Y): Eq. 28 of the paper has no
Y Z term, so ``ne3d`` cannot follow and stays about 9 % stiff however fine the mesh; ``omsh3d`` (constant
section strains) is worse; ``shen`` (complete quadratic section, 42 coordinates) and ``ne3d_eas`` (NE-3D with
four condensed enhanced strains, 36 coordinates) are free of it.  The unlocked reference is the
elastica's -0.0199918 m (analytic); shear adds about 1e-6 m.  Columns
``element,n_elements,load_direction,tip_displacement,reference,rel_error,n_coordinates,solve_s``.
"""

from __future__ import annotations

from pathlib import Path

import ancf_casadi as ac
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "ne3d_locking"
TITLE = "Poisson locking of the spatial elements in 3D bending, and its removal (NE-3D-EAS)"
COLUMNS = (
    "element",
    "n_elements",
    "load_direction",
    "tip_displacement",
    "reference",
    "rel_error",
    "n_coordinates",
    "solve_s",
)
ELEMENTS = ("omsh3d", "ne3d", "ne3d_eas", "shen")
MESHES = (5, 10, 20, 40)
L, H, W, E, NU, F = 1.0, 0.01, 0.01, 2e11, 0.3, 10.0


def model(element: str, n: int, direction: str, force: float = F, height: float = H, width: float = W) -> ac.Model:
    beam = ac.Beam(element, L, height, width, n)
    mat = ac.isotropic(E, NU, shear_factor=ac.paper_shear_factor(NU))
    value = (0.0, -force, 0.0) if direction == "-Y" else (0.0, 0.0, -force)
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointForce(L, value)], threads=2)


def reference() -> float:
    EI = E * W * H**3 / 12
    return ac.analytic.cantilever_elastica(F * L**2 / EI).uy * L


def run(fast: bool = False, progress: bool | None = None) -> dict:
    meshes = (5, 20) if fast else MESHES
    ref = reference()
    rows = []
    bar = Progress(len(ELEMENTS) * len(meshes) * 2, "3D locking", progress)
    for element in ELEMENTS:
        for n in meshes:
            for direction in ("-Y", "-Z"):
                m = model(element, n, direction)
                sol = ac.solve_static(m, ac.Newton())
                d = sol.tip()["displacement"]
                tip = d[1] if direction == "-Y" else d[2]
                rows.append(
                    {
                        "element": element,
                        "n_elements": n,
                        "load_direction": direction,
                        "tip_displacement": tip,
                        "reference": ref,
                        "rel_error": abs(tip - ref) / abs(ref),
                        "n_coordinates": m.dofs.n_dofs,
                        "solve_s": sol.solve_s,
                    }
                )
                bar.advance(f"{element} n={n} {direction}")
    return {"rows": rows, "meshes": meshes}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for i, el in enumerate(ELEMENTS):
        for direction, style in (("-Y", "-"), ("-Z", "--")):
            sel = [r for r in rows if r["element"] == el and r["load_direction"] == direction]
            axes[0].loglog(
                [r["n_elements"] for r in sel],
                [r["rel_error"] for r in sel],
                style,
                marker="o",
                color=f"C{i}",
                label=f"{ac.get_element(el).label}, load {direction}",
            )
            axes[1].loglog(
                [r["n_coordinates"] for r in sel], [r["rel_error"] for r in sel], style, marker="o", color=f"C{i}"
            )
    for ax in axes:
        ax.axhline(1e-3, color="r", ls=":", lw=1)
        ax.set_ylabel("relative error against the unlocked tip deflection")
    axes[0].set_xlabel("number of elements")
    axes[0].set_title("3D Poisson locking: NE-3D stays ~9 % stiff, EAS removes it")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("number of nodal coordinates (cost)")
    axes[1].set_title("error against model size")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
