"""The model selection against the work-precision sweep: for each scene, physics and tolerance, the chosen
model, its estimate, its true error (against the converged reference of ``data/work_precision_references.csv``
for statics, Radau IIA at dt = 6.25e-5 for dynamics), the cheapest entry of a sweep that meets the tolerance
and the ratio of their CPU times (process time, median of repeats for cheap runs, measured in one process).

    python -m ancf_casadi_studies.selection_table [--rows table2:continuum:1e-3,...] [--out FILE.csv]

The tests (``tests/selection/test_selection.py``) run one row each; this prints them all.  Static CPU times are those
of the work-precision study's runs (``work_precision.static_tip``: the scene's load steps); the sweeps extend
the study's meshes to where the tolerances are met.  A sweep entry meets the tolerance when its distance from
the reference plus the reference's own error is below it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np

import ancf_casadi as ac
from ancf_casadi.selection.estimate import static_tip as full_load_tip
from ancf_casadi.selection.models import choose_model, median_cpu

from . import work_precision as wp

CABLES_FOR_ROD = {"cable5": (1, 2, 3, 4, 6, 8), "cable": (2, 4, 8, 16, 32)}
# (scene, physics, rtol) -> the sweep the choice is compared with
SWEEPS: dict[tuple[str, str, float], dict[str, tuple[int, ...]]] = {
    ("table2", "continuum", 1e-3): {"cable5": (1, 2, 4), "cable": (2, 4, 8), "ne": (10, 20, 40, 80),
                                    "ne_ans": (10, 20, 40, 80)},
    ("table2", "continuum", 1e-5): {"ne": (160, 240, 320), "ne_ans": (160, 240, 320), "patsh": (160, 240, 320)},
    ("table5", "continuum", 1e-3): {"cable5": (4, 8), "ne": (80, 120, 160, 320), "ne_ans": (80, 120, 160, 320),
                                    "patsh": (80, 160, 320)},
    ("table5", "continuum", 1e-5): {"ne": (10240, 12288)},  # compiled kernels
    ("elastica", "continuum", 1e-3): {"cable5": (1, 2, 4, 8), "cable": (2, 4, 8, 16), "ne": (20, 40, 80, 160),
                                      "ne_ans": (20, 40, 80, 160)},
    ("elastica", "continuum", 1e-5): {"ne": (240, 320, 480), "ne_ans": (240, 320, 480)},
    ("elastica", "rod", 1e-3): CABLES_FOR_ROD,
    ("elastica", "rod", 1e-5): CABLES_FOR_ROD,
    ("rollup", "rod", 1e-3): CABLES_FOR_ROD,
    ("rollup", "rod", 1e-5): CABLES_FOR_ROD,
    ("rollup", "continuum", 1e-3): {"cable5": (4, 8), "ne": (80, 160, 240, 320), "ne_ans": (80, 120, 160, 240)},
    ("rollup", "continuum", 1e-5): {"ne": (480, 560, 640, 960), "ne_ans": (640, 960, 1280)},
}  # fmt: skip
DYNAMIC = ("pendulum", "cantilever_gravity")
ROWS = tuple(SWEEPS) + tuple((s, "radau_iia", t) for s in DYNAMIC for t in (1e-3, 1e-5))
MAX_ELEMENTS = {"table5": 40000, "elastica": 2000, "rollup": 2000}
DYN_REF_DT, DYN_T_END = 6.25e-5, 0.1
DYN_SWEEP = tuple(
    (ig, dt) for ig in ("generalized_alpha", "bdf2", "radau_iia") for dt in (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)
)
COLUMNS = ("scene", "physics", "rtol", "tol", "element", "n_elements", "integrator", "dt", "estimated_error",
           "true_error", "ref_error", "cheapest", "cpu_s", "cheapest_cpu_s", "cpu_ratio", "met")  # fmt: skip


def template(scene: str) -> ac.Model:
    """The scene's model as the user gives it (element and mesh are replaced by the selection)."""
    if scene in ("table2", "table5"):
        from .static_tables import CASES, build_model

        m = build_model(CASES["slender_force" if scene == "table2" else "thick_force"], "ne", 10)
        return m
    if scene == "elastica":
        from . import elastica

        return elastica.model("ne", 10, 10.0)
    if scene == "rollup":
        from . import rollup

        return rollup.model("ne", 4)
    return dyn_model(scene)


def reference(scene: str, physics: str) -> tuple[np.ndarray, float]:
    """The converged tip (m) and the reference's own estimated error (m)."""
    ref = wp.REFERENCES[(scene, "green_rod" if physics == "rod" else "continuum")]
    return np.array(ref["tip"]), float(ref["estimated_error"])


def _compiled(m: ac.Model) -> ac.Model:
    from ancf_casadi.kernels.compiled import CompileOptions

    return replace(m, compiled=CompileOptions())


def _static_cpu(scene: str, element: str, n: int, compiled: bool) -> tuple[float, np.ndarray]:
    """(CPU time, tip) of one run as the work-precision study times it."""
    ac.element_kernel(ac.get_element(element), ac.Law.PLANE_STRESS)
    if compiled:
        m = _compiled(wp._table_model(scene, element, n))
        return median_cpu(lambda: full_load_tip(replace(m)), 1)
    return median_cpu(lambda: wp.static_tip(scene, element, n))


def static_row(scene: str, physics: str, rtol: float) -> dict:
    compiled = (scene, rtol) == ("table5", 1e-5)
    tmpl = _compiled(template(scene)) if compiled else template(scene)
    section = "rigid" if physics == "rod" else "auto"
    choice = choose_model(tmpl, rtol=rtol, section=section, max_elements=MAX_ELEMENTS.get(scene, 320))
    ref, ref_error = reference(scene, physics)
    tol = rtol * float(np.linalg.norm(ref))
    true = float(np.linalg.norm(full_load_tip(choice.model) - ref))
    cpu, _ = _static_cpu(scene, choice.element, choice.n_elements, compiled)
    meeting = []
    for element, meshes in SWEEPS[(scene, physics, rtol)].items():
        for n in meshes:
            c, tip = _static_cpu(scene, element, n, compiled)
            if np.linalg.norm(tip - ref) + ref_error <= tol:  # meets it whatever the reference's own error
                meeting.append((c, f"{element} {n}"))
    cheapest = min(meeting) if meeting else (math.nan, "none")
    return _row(scene, physics, rtol, tol, choice, true, cpu, cheapest, ref_error)


def _row(scene, physics, rtol, tol, choice, true, cpu, cheapest, ref_error=0.0) -> dict:
    return {"scene": scene, "physics": physics, "rtol": rtol, "tol": tol, "element": choice.element,
            "n_elements": choice.n_elements, "integrator": choice.integrator or "", "dt": choice.dt or "",
            "estimated_error": choice.estimated_error, "true_error": true, "ref_error": ref_error,
            "cheapest": cheapest[1], "cpu_s": cpu,
            "cheapest_cpu_s": cheapest[0], "cpu_ratio": cpu / cheapest[0], "met": choice.met}  # fmt: skip


def dyn_model(scene: str) -> ac.Model:
    from . import cantilever_gravity, pendulum

    return (pendulum if scene == "pendulum" else cantilever_gravity).build("ne", 10)


@functools.cache
def radau_reference(scene: str) -> np.ndarray:
    """Radau IIA at dt = 6.25e-5 (the same run at twice the step differs by 2e-10 relative on the pendulum,
    4e-9 on the gravity cantilever: far below 1e-5)."""
    from ancf_casadi.solvers.dynamics import RadauIIA, simulate

    return simulate(dyn_model(scene), RadauIIA(), t_end=DYN_T_END, dt=DYN_REF_DT, progress=False).point_history()


def dyn_error(scene: str, integrator: str, dt: float) -> tuple[float, float]:
    """(largest distance of the tip from the reference's over [0, t_end] in m, CPU time) of one run."""
    from ancf_casadi.solvers.dynamics import INTEGRATORS, simulate

    model, ref = dyn_model(scene), radau_reference(scene)
    cpu, run = median_cpu(lambda: simulate(model, INTEGRATORS[integrator](), t_end=DYN_T_END, dt=dt, progress=False))
    tips, every = run.point_history(), round(dt / DYN_REF_DT)
    k = min(len(tips), len(ref[::every]))
    return float(np.max(np.linalg.norm(tips[:k] - ref[::every][:k], axis=1))), cpu


def dynamic_row(scene: str, rtol: float) -> dict:
    """The tolerance is relative to the reference tip's largest displacement component (the selection's
    scale); NE with 10 elements, t_end = 0.1."""
    choice = choose_model(dyn_model(scene), rtol=rtol, t_end=DYN_T_END, dt=4e-3, min_dt=2.5e-4)
    ref = radau_reference(scene)
    tol = rtol * float(np.max(np.abs(ref - ref[0])))
    if choice.integrator is None or choice.dt is None:
        raise ValueError(f"scene: no integrator and step chosen for {scene!r}")
    true, cpu = dyn_error(scene, choice.integrator, choice.dt)
    meeting = [(c, f"{ig} dt={dt:g}") for ig, dt in DYN_SWEEP for e, c in [dyn_error(scene, ig, dt)] if e < tol]
    cheapest = min(meeting) if meeting else (math.nan, "none")
    return _row(scene, "radau_iia", rtol, tol, choice, true, cpu, cheapest)


def row(scene: str, physics: str, rtol: float) -> dict:
    return dynamic_row(scene, rtol) if scene in DYNAMIC else static_row(scene, physics, rtol)


def main(argv=None) -> int:
    import argparse
    import csv
    import sys

    parser = argparse.ArgumentParser(prog="python -m ancf_casadi_studies.selection_table")
    parser.add_argument("--rows", default="", help="scene:physics:rtol,... (default: all)")
    parser.add_argument("--out", default=None, help="also write the rows to this CSV")
    args = parser.parse_args(argv)
    wanted = [tuple(r.split(":")) for r in args.rows.split(",") if r]
    rows = [(s, p, float(t)) for s, p, t in wanted] if wanted else list(ROWS)
    out = []
    print("| scene | physics | rtol | choice | estimate | true error | tol | cheapest meeting it | CPU ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for s, p, t in rows:
        r = row(s, p, t)
        out.append(r)
        choice = f"{r['element']} {r['n_elements']}" + (f" {r['integrator']} dt={r['dt']:g}" if r["integrator"] else "")
        print(f"| {s} | {p} | {t:g} | {choice} | {r['estimated_error']:.3g} | {r['true_error']:.3g} | {r['tol']:.3g} "
              f"| {r['cheapest']} ({r['cheapest_cpu_s']:.3g} s) | {r['cpu_ratio']:.2f} |", flush=True)  # fmt: skip
    if args.out:
        with open(args.out, "w", newline="") as fh:
            w = csv.DictWriter(fh, COLUMNS)
            w.writeheader()
            w.writerows(out)
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
