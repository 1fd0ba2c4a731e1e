"""The 215-degree hinged-clamped circular arch under a crown load (DaDeppo & Schmidt 1975: limit load
P R^2 / EI = 8.97), its limit point and post-buckling path, every planar element against the exact rod.

The arch: radius R = 100, centre at the origin, crown at (0, R), pinned at the left end (at 197.5 degrees),
clamped at the right (at -17.5 degrees); a rectangular section of depth h = R sqrt(12) / 500 and width 1
(slenderness R / r = 500, so the extensible rod's limit load, 8.9725, is the inextensible 8.97 to the
published digits); E = 1e6, nu = 0; crown load P downwards, ``load = P R^2 / EI`` the load factor of the
continuation.  The cables use the Reissner measure (their limit is the extensible rod of the reference,
``ancf_casadi.analytic.arch_path``); the continuum elements the Green-Lagrange strain of the paper.

Outputs: ``arch.csv`` (``element,n_elements,load,u,v,stable``: crown displacements over R, u horizontal, v
downward; element ``shooting`` with ``n_elements`` 0 is the exact rod), ``arch_convergence.csv`` (the limit
point of every element and mesh against the rod and DaDeppo & Schmidt), ``arch_summary.json`` and
``arch.png`` (paths and convergence).
"""

from __future__ import annotations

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

NAME = "arch"
TITLE = "215-degree hinged-clamped arch under a crown load: limit point and post-buckling path against the exact rod"
COLUMNS = ("element", "n_elements", "load", "u", "v", "stable")
CONVERGENCE_COLUMNS = ("element", "n_elements", "limit_load", "limit_v", "error_vs_rod", "error_vs_dadeppo", "points")
R, SLENDERNESS, E = 100.0, 500.0, 1e6
HALF = math.radians(107.5)
H = R / SLENDERNESS * math.sqrt(12)
MESHES = {"cable": (16, 32, 64), "cable5": (8, 16, 32), "ne_ans": (32, 64)}
FAST = {"cable5": (16,)}
LAM_END = 10.0  # the path rises to the limit, falls past zero and rises again to 10


def model(element: str, n: int) -> ac.Model:
    left = np.array([math.cos(math.pi / 2 + HALF), math.sin(math.pi / 2 + HALF)]) * R
    geometry = Arc(R, 2 * HALF, origin=tuple(left), tangent=(math.cos(HALF), math.sin(HALF)), normal=tuple(-left / R))
    beam = ac.Beam(element, None, H, 1.0, n, geometry=geometry)
    mat = ac.plane_stress(E, 0.0)
    if element.startswith("cable"):
        mat = mat.with_params(measure="reissner")
    EI = E * H**3 / 12
    length = 2 * HALF * R
    return ac.Model(beam, mat, [ac.Pin(0.0), ac.Clamp(length)], [ac.PointForce(length / 2, (0.0, -EI / R**2))])


def limit_points(load: np.ndarray, v: np.ndarray) -> list[tuple[float, float]]:
    """The turning points of ``load`` along a path: the vertex of the parabola load(v) through the extreme point
    and its neighbours (error of the third order in the step)."""
    out = []
    d = np.diff(load)
    for i in np.flatnonzero(d[:-1] * d[1:] < 0) + 1:
        vv, ll = v[i - 1 : i + 2], load[i - 1 : i + 2]
        if len(set(vv)) < 3:
            out.append((float(load[i]), float(v[i])))
            continue
        a, b, c = np.polyfit(vv, ll, 2)
        vs = -b / (2 * a) if a != 0 else vv[1]
        if not min(vv) <= vs <= max(vv):
            vs = vv[1]
        out.append((float(np.polyval([a, b, c], vs)), float(vs)))
    return out


def element_path(element: str, n: int, progress=None) -> tuple[list[dict], ac.PathSolution]:
    m = model(element, n)
    path = ac.continue_path(m, ac.ArcLength(ds=0.05, ds_max=2.0), lam_end=LAM_END, progress=progress)
    rows = [
        {
            "element": element,
            "n_elements": n,
            "load": r["lambda"],
            "u": r["tip_ux"] / R,
            "v": -r["tip_uy"] / R,
            "stable": r["stable"],
        }
        for r in path.table(m.beam.length / 2)
    ]
    return rows, path


def run(fast: bool = False, progress: bool | None = None) -> dict:
    ref = an.arch_path(radius=R, slenderness=SLENDERNESS, steps=200 if fast else 400, v_end=2.1)
    ref_limit = float(ref.limits[0, 0])
    rows = [
        {"element": "shooting", "n_elements": 0, "load": lam, "u": u, "v": v, "stable": bool(s)}
        for lam, u, v, s in zip(ref.load, ref.u, ref.v, ref.stable, strict=True)
    ]
    meshes = FAST if fast else MESHES
    convergence = []
    bar = Progress(sum(len(v) for v in meshes.values()), "arch", progress)
    for element, ns in meshes.items():
        for n in ns:
            prow, path = element_path(element, n)
            rows += prow
            lims = limit_points(np.array([r["load"] for r in prow]), np.array([r["v"] for r in prow]))
            first = lims[0] if lims else (math.nan, math.nan)
            convergence.append(
                {
                    "element": element,
                    "n_elements": n,
                    "limit_load": first[0],
                    "limit_v": first[1],
                    "error_vs_rod": abs(first[0] - ref_limit) / ref_limit,
                    "error_vs_dadeppo": abs(first[0] - st.ARCH_LIMIT_DADEPPO) / st.ARCH_LIMIT_DADEPPO,
                    "points": len(path.points),
                }
            )
            bar.advance(f"{element} {n}")
    best = min(convergence, key=lambda r: r["error_vs_rod"] if math.isfinite(r["error_vs_rod"]) else math.inf)
    summary = {
        "reference_limit_load": ref_limit,
        "reference_limit_v": float(ref.limits[0, 2]),
        "dadeppo_schmidt_limit_load": st.ARCH_LIMIT_DADEPPO,
        "slenderness_R_over_r": SLENDERNESS,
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
    finest = {}
    for r in results["convergence"]:
        finest[r["element"]] = max(finest.get(r["element"], 0), r["n_elements"])
    for i, (element, n) in enumerate([("shooting", 0), *finest.items()]):
        sel = [r for r in rows if r["element"] == element and r["n_elements"] == n]
        label = "exact rod (shooting)" if element == "shooting" else f"{element}, {n} elements"
        style = dict(color="k", lw=2.5) if element == "shooting" else dict(color=f"C{i}", lw=1.2, ls="--")
        ax.plot([r["v"] for r in sel], [r["load"] for r in sel], label=label, **style)
    ax.axhline(st.ARCH_LIMIT_DADEPPO, color="gray", ls=":", lw=0.8, label="DaDeppo & Schmidt 8.97")
    ax.set_xlabel("crown deflection v / R (downwards)")
    ax.set_ylabel("P R^2 / EI")
    ax.legend(fontsize=8)
    for element in finest:
        sel = [r for r in results["convergence"] if r["element"] == element and math.isfinite(r["limit_load"])]
        if sel:
            ax2.loglog(
                [r["n_elements"] for r in sel], [max(r["error_vs_rod"], 1e-12) for r in sel], "o-", label=element
            )
    ax2.axhline(5e-3, color="gray", ls=":", lw=0.8, label="0.5 %")
    ax2.set_xlabel("elements")
    ax2.set_ylabel("limit load: relative error against the rod")
    ax2.legend(fontsize=8)
    fig.suptitle("215-degree hinged-clamped arch, R / r = 500")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
