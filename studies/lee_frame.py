"""Lee's frame: two members of L = 120 in joined rigidly at a right angle, pinned at both supports, a vertical
load L/5 from the corner, dead and follower; arc length through both limit points (snap-through and
snap-back) against Leahu-Aluas & Abed-Meraim (2011), Table 11, and against the exact rod by shooting; load
control failing at the first limit point.

Members: ``column`` from (0, 0) up to the corner (0, L), ``beam`` from the corner to (L, L), joined rigidly;
pins at (0, 0) and (L, L); ``load = P L^2 / EI`` the load factor of the continuation.  E = 7.2e6 psi, a 3 in
wide, 2 in deep rectangle (A = 6 in^2, I = 2 in^4), nu = 0 (the rod reference has no Poisson effect).  The
cables use the Reissner measure, whose limit is the extensible shear-rigid rod of
``ancf_casadi.analytic.lee_frame_path``; the continuum element ``ne_ans`` the Green-Lagrange strain.  The
follower force keeps its angle to the section at the load point.

Outputs: ``lee_frame.csv`` (``case,element,n_elements,load,u,v,stable``; u, v the horizontal and downward
displacement of the load point over L; element ``shooting`` with ``n_elements`` 0 is the exact rod),
``lee_frame_convergence.csv`` (both limit points of every element and mesh against the rod and Table 11),
``lee_frame_load_control.csv`` (load control with Newton on the dead load: where it stops),
``lee_frame_model_effects.csv`` (full run only: both limit points of the rod with, one by one, what a
continuum frame has and the centreline rod has not, and the rigid corner block also by the element; against
the centreline rod and Table 11), ``lee_frame_summary.json`` and ``lee_frame.png``.

Which model Table 11 is compared with: the centreline rod, whose data the benchmark gives, and alongside it
its continuum variant ``continuum`` (Leahu-Aluas & Abed-Meraim computed a solid frame): a rigid h x h corner
block, shear (nu = 0.3, k = 5/6) and the load on the top surface, each fixed by the depth h = 2 in alone.  The
first limit point is within 0.2 % of Table 11 either way; the second is 1.0 % off for the centreline rod and
2.2 % for the continuum variant (the corner block takes 1.3 % off its magnitude, the top-surface load adds
0.3 %).  The second limit point moves by 3 % per inch of the load's position, so half a section depth of
ambiguity in where "L/5 from the corner" lies in a solid model (from the corner's centre, or from the column's
inner face) is worth 1.5 %: more than the bar.  With the load 24 in from the column's inner face the continuum
variant is within 0.4 % and 0.7 % of Table 11; that reading was found after the results above, so it is
reported as a sensitivity (``SENSITIVITIES``), not adopted as the compared model.  Of the single effects, the
inextensible rod (0.17 % and 0.93 % from Table 11) and the load on the top surface alone (0.46 % and 0.68 %)
are within 1 %, but neither is a model of a solid frame, which stretches and has the corner block.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.analytic import structures as st
from ancf_casadi.analytic.arclength import PathOptions
from ancf_casadi.model.geometry import Straight
from ancf_casadi.progress import Progress

from ._cli import study_main
from ._io import save_figure, write_csv, write_tables
from .arch import limit_points

# load control stopping at the first limit point, which arc length passes, is what the study shows
EXPECTED_FAILURES = "load control stops at the first limit point (near P L^2/EI = 18.6); arc length passes it"
NAME = "lee_frame"
TITLE = "Lee's frame, dead and follower load: arc length through snap-through and snap-back against the exact rod"
COLUMNS = ("case", "element", "n_elements", "load", "u", "v", "stable")
CONVERGENCE_COLUMNS = (
    "case", "element", "n_elements", "limit1", "limit2", "error1_vs_rod", "error2_vs_rod",
    "error1_vs_table11", "error2_vs_table11", "points",
)  # fmt: skip
LOAD_CONTROL_COLUMNS = ("element", "n_elements", "load", "u", "v", "converged")
L, E = st.LEE_LENGTH, st.LEE_E
WIDTH, DEPTH = st.LEE_SECTION
EI = E * st.LEE_INERTIA
MESHES = {"cable": (5, 10, 20, 40), "cable5": (5, 10, 20), "ne_ans": (10, 20)}  # elements per member
FAST = {"cable": (10,)}
LAM_END = {"dead": 20.0, "follower": 40.0}  # past both limit points, rising again
EFFECTS_COLUMNS = (
    "model", "computed_by", "limit1", "limit2", "change1_vs_centreline", "change2_vs_centreline",
    "error1_vs_table11", "error2_vs_table11",
)  # fmt: skip
# What a continuum frame (Table 11's model) has and the centreline rod has not, each fixed by the depth h = 2 in
# and stated before its result was known (``st.lee_frame_chain``); "continuum" is all three of them together.
MODEL_EFFECTS = {
    "centreline": {},
    "inextensible": {"inextensible": True},
    "shear": {"shear": True},
    "rigid_block": {"corner": "rigid_block"},
    "load_on_top": {"load_on_top": True},
    "continuum": {"corner": "rigid_block", "shear": True, "load_on_top": True},
}
# sensitivities, not models: the load h / 2 further from the corner's centre (24 in from the column's inner face)
SENSITIVITIES = {
    "centreline, load at 25 in": {"load_at": L / 5 + DEPTH / 2},
    "continuum, load at 25 in": {
        "corner": "rigid_block",
        "shear": True,
        "load_on_top": True,
        "load_at": L / 5 + DEPTH / 2,
    },
}
EFFECTS_ELEMENT = ("cable", 40)  # the rigid corner block by the element as well (a structure of five members)
TABLE11_MODEL = (
    "Table 11 is compared with the centreline rod (the benchmark's data: two legs of 120 in, load L/5 from the "
    "corner) and with its continuum variant (rigid h x h corner block, shear, load on the top surface); neither "
    "is within 1 % of Table 11 in the second limit point, and the continuum features widen the gap (see "
    "lee_frame_model_effects.csv and model_effects).  The second limit point moves by 3 % per inch of the load's "
    "position: with the load 24 in from the column's inner face (25 in from the corner's centre) the continuum "
    "variant is within 0.4 % and 0.7 % of Table 11, a reading of the geometry found after the results above and "
    "therefore not adopted as the compared model"
)


def _material(element: str) -> ac.Material:
    mat = ac.plane_stress(E, 0.0)
    return mat.with_params(measure="reissner") if element.startswith("cable") else mat


def model(element: str, n: int, case: str = "dead") -> ac.Model:
    if n % 5:
        raise ValueError(f"n: the load point L/5 must be a node, so n must be a multiple of 5, got {n}")
    column = ac.Beam(element, L, DEPTH, WIDTH, n, geometry=Straight(origin=(0.0, 0.0), direction=(0.0, 1.0)))
    beam = ac.Beam(element, L, DEPTH, WIDTH, n, geometry=Straight(origin=(0.0, L), direction=(1.0, 0.0)))
    frame = ac.Structure((ac.Member("column", column), ac.Member("beam", beam)), (ac.Joint("rigid", "column", "beam"),))
    force = ac.FollowerForce if case == "follower" else ac.PointForce
    supports = [ac.Pin(0.0, member="column"), ac.Pin(L, member="beam")]
    return ac.Model(frame, _material(element), supports, [force(L / 5, (0.0, -EI / L**2), member="beam")])


def rigid_block_model(element: str, n: int) -> ac.Model:
    """The frame with a rigid corner block (dead load): each leg flexible up to h / 2 from the corner's centre,
    then a member of length h / 2 whose section is ``LEE_BLOCK_STIFFNESS`` times wider (EA and EI that many
    times the legs'); the beam is cut at the load point, which its member ``beam_near`` ends at.  Five members
    joined rigidly (the rod of ``st.lee_frame_path(corner="rigid_block")``); about ``n`` elements per 120 in."""
    half, a = DEPTH / 2, L / 5

    def beam(length: float, n_el: int, origin, direction, width: float = WIDTH) -> ac.Beam:
        return ac.Beam(element, length, DEPTH, width, n_el, geometry=Straight(origin=origin, direction=direction))

    wide = WIDTH * st.LEE_BLOCK_STIFFNESS
    members = (
        ac.Member("column", beam(L - half, n, (0.0, 0.0), (0.0, 1.0))),
        ac.Member("column_block", beam(half, 1, (0.0, L - half), (0.0, 1.0), wide)),
        ac.Member("beam_block", beam(half, 1, (0.0, L), (1.0, 0.0), wide)),
        ac.Member("beam_near", beam(a - half, max(1, round(n * (a - half) / L)), (half, L), (1.0, 0.0))),
        ac.Member("beam", beam(L - a, max(1, round(n * (L - a) / L)), (a, L), (1.0, 0.0))),
    )
    names = [m.name for m in members]
    joints = tuple(ac.Joint("rigid", x, y) for x, y in zip(names, names[1:], strict=False))
    supports = [ac.Pin(0.0, member="column"), ac.Pin(L - a, member="beam")]
    load = ac.PointForce(a - half, (0.0, -EI / L**2), member="beam_near")
    return ac.Model(ac.Structure(members, joints), _material(element), supports, [load])


def load_point(m: ac.Model, x) -> tuple[float, float]:
    """(u, v) of the load point over L: horizontal, and downward."""
    if isinstance(m.beam, ac.Structure) and "beam_near" in [mb.name for mb in m.beam.members]:
        pos, _ = m.point(m.full(x), L / 5 - DEPTH / 2, member="beam_near")
    else:
        pos, _ = m.point(m.full(x), L / 5, member="beam")
    return float((pos[0] - L / 5) / L), float(-(pos[1] - L) / L)


def reference(case: str, fast: bool) -> st.StructurePath:
    top = LAM_END[case]
    opt = PathOptions(ds=0.1, ds_max=1.0, lam_min=-top, lam_max=top)
    return st.lee_frame_path(follower=case == "follower", steps=200 if fast else 400, options=opt)


def _limits(path_limits: np.ndarray) -> tuple[float, float]:
    lims = [float(v) for v in path_limits[:, 0]] + [math.nan, math.nan]
    return lims[0], lims[1]


def model_effects(steps: int = 400, element: tuple[str, int] | None = EFFECTS_ELEMENT) -> list[dict]:
    """Both limit points of the dead load for every entry of ``MODEL_EFFECTS`` and ``SENSITIVITIES`` (shooting),
    and of the rigid corner block by ``element`` (None: not), against the centreline rod and Table 11."""
    opt = PathOptions(ds=0.1, ds_max=1.0, lam_min=-12.0, lam_max=20.0)
    t1, t2 = st.LEE_TABLE11_LIMITS
    found = []
    for name, kw in {**MODEL_EFFECTS, **SENSITIVITIES}.items():
        found.append((name, "shooting", *_limits(st.lee_frame_path(steps=steps, options=opt, **kw).limits)))
    if element is not None:
        m = rigid_block_model(*element)
        path = ac.continue_path(m, ac.ArcLength(ds=0.05, ds_max=2.0), lam_end=LAM_END["dead"])
        lam = np.array([p.lam for p in path.points])
        v = np.array([load_point(m, p.x)[1] for p in path.points])
        lims = [lm for lm, _ in limit_points(lam, v)] + [math.nan, math.nan]
        found.append(("rigid_block", f"{element[0]} {element[1]}", lims[0], lims[1]))
    c1, c2 = found[0][2:]
    return [
        {"model": name, "computed_by": by, "limit1": l1, "limit2": l2,
         "change1_vs_centreline": (l1 - c1) / abs(c1), "change2_vs_centreline": (abs(l2) - abs(c2)) / abs(c2),
         "error1_vs_table11": abs(l1 - t1) / abs(t1), "error2_vs_table11": abs(l2 - t2) / abs(t2)}
        for name, by, l1, l2 in found
    ]  # fmt: skip


def run(fast: bool = False, progress: bool | None = None) -> dict:
    cases = ("dead",) if fast else ("dead", "follower")
    meshes = FAST if fast else MESHES
    rows, convergence, refs = [], [], {}
    for case in cases:
        ref = reference(case, fast)
        refs[case] = ref.limits[:, 0].tolist()
        rows += [
            {"case": case, "element": "shooting", "n_elements": 0, "load": lam, "u": u, "v": v, "stable": bool(s)}
            for lam, u, v, s in zip(ref.load, ref.u, ref.v, ref.stable, strict=True)
        ]
    bar = Progress(len(cases) * sum(len(v) for v in meshes.values()), "lee frame", progress)
    for case in cases:
        ref1, ref2 = refs[case][:2]
        for element, ns in meshes.items():
            for n in ns:
                m = model(element, n, case)
                path = ac.continue_path(m, ac.ArcLength(ds=0.05, ds_max=2.0), lam_end=LAM_END[case])
                prow = []
                for p in path.points:
                    u, v = load_point(m, p.x)
                    prow.append({"case": case, "element": element, "n_elements": n, "load": p.lam, "u": u, "v": v,
                                 "stable": p.stable})  # fmt: skip
                rows += prow
                lims = [
                    lam
                    for lam, _ in limit_points(np.array([r["load"] for r in prow]), np.array([r["v"] for r in prow]))
                ]
                l1, l2 = (lims + [math.nan, math.nan])[:2]
                t1, t2 = st.LEE_TABLE11_LIMITS
                convergence.append(
                    {
                        "case": case, "element": element, "n_elements": n, "limit1": l1, "limit2": l2,
                        "error1_vs_rod": abs(l1 - ref1) / abs(ref1), "error2_vs_rod": abs(l2 - ref2) / abs(ref2),
                        "error1_vs_table11": abs(l1 - t1) / abs(t1) if case == "dead" else math.nan,
                        "error2_vs_table11": abs(l2 - t2) / abs(t2) if case == "dead" else math.nan,
                        "points": len(path.points),
                    }
                )  # fmt: skip
                bar.advance(f"{case} {element} {n}")
    # load control (Newton) on the dead load, 20 equal steps to 20: no equilibrium beyond the first limit point
    element, n = ("cable", 10)
    m = model(element, n)
    lc = ac.continue_path(m, ac.LoadControl(steps=20, corrector=ac.Newton()), lam_end=20.0)
    load_control = [
        {"element": element, "n_elements": n, "load": p.lam, **dict(zip(("u", "v"), load_point(m, p.x), strict=True)),
         "converged": True}
        for p in lc.points
    ]  # fmt: skip
    dead = [r for r in convergence if r["case"] == "dead"]
    best = min(dead, key=lambda r: max(r["error1_vs_rod"], r["error2_vs_rod"]))
    effects = [] if fast else model_effects()
    summary = {
        "rod_limits": refs,
        "table11_limits": list(st.LEE_TABLE11_LIMITS),
        "rod_vs_table11": [abs(a - b) / abs(b) for a, b in zip(refs["dead"], st.LEE_TABLE11_LIMITS, strict=True)],
        "table11_model": TABLE11_MODEL,
        "model_effects": {f"{r['model']} ({r['computed_by']})": [r["limit1"], r["limit2"]] for r in effects},
        "best_dead": best,
        "load_control": {"status": lc.status.value, "detail": lc.detail, "last_load": lc.points[-1].lam},
    }
    return {
        "rows": rows, "convergence": convergence, "load_control": load_control, "effects": effects,
        "summary": summary,
    }  # fmt: skip


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, results["summary"])
    paths.append(write_csv(out_dir / f"{NAME}_convergence.csv", results["convergence"], CONVERGENCE_COLUMNS))
    paths.append(write_csv(out_dir / f"{NAME}_load_control.csv", results["load_control"], LOAD_CONTROL_COLUMNS))
    if results.get("effects"):
        paths.append(write_csv(out_dir / f"{NAME}_model_effects.csv", results["effects"], EFFECTS_COLUMNS))
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    rows = results["rows"]
    cases = list(dict.fromkeys(r["case"] for r in rows))
    fig, axes = plt.subplots(1, 2 * len(cases), figsize=(6 * len(cases) * 2 / 1.6, 4.8), squeeze=False)
    finest: dict[tuple[str, str], int] = {}
    for r in results["convergence"]:
        key = (r["case"], r["element"])
        finest[key] = max(finest.get(key, 0), r["n_elements"])
    for k, case in enumerate(cases):
        ax_u, ax_v = axes[0, 2 * k], axes[0, 2 * k + 1]
        curves = [("shooting", 0)] + [(e, n) for (c, e), n in finest.items() if c == case]
        for i, (element, n) in enumerate(curves):
            sel = [r for r in rows if r["case"] == case and r["element"] == element and r["n_elements"] == n]
            label = "exact rod (shooting)" if element == "shooting" else f"{element}, {n} el./member"
            style = dict(color="k", lw=2.5) if element == "shooting" else dict(color=f"C{i}", lw=1.2, ls="--")
            for ax, comp in ((ax_u, "u"), (ax_v, "v")):
                ax.plot([r[comp] for r in sel], [r["load"] for r in sel], label=label, **style)
        if case == "dead":
            lc = results["load_control"]
            ax_v.plot([r["v"] for r in lc], [r["load"] for r in lc], "rs", ms=4, mfc="none", label="load control")
            for t in st.LEE_TABLE11_LIMITS:
                ax_v.axhline(t, color="gray", ls=":", lw=0.8)
        for ax, comp in ((ax_u, "u / L (horizontal)"), (ax_v, "v / L (downward)")):
            ax.set_xlabel(comp)
            ax.set_ylabel("P L^2 / EI")
            ax.set_title(f"{case} load")
            ax.axhline(0.0, color="k", lw=0.5)
        ax_v.legend(fontsize=7)
    fig.suptitle("Lee's frame: load point (Table 11 limit loads dotted)")
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
