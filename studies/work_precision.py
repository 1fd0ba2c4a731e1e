"""Work-precision: error against CPU time for every element and mesh (statics) and every integrator and
step (dynamics), one chart per scene with the Pareto front (no other run is both cheaper and more
accurate) drawn and named.

Scenes and their references (``data/work_precision_references.csv``, each with its source and its own
estimated error): every element is measured against the converged solution of the physics it models, the
cables (``cable``, ``cable5``) against the Euler–Bernoulli rod with the Green measure
(``ancf_casadi.analytic.solve_rod``, shooting), the other elements against the plane-stress continuum
(NE on fine meshes, Richardson-extrapolated); ``reference`` in the CSV names which.  A cable's distance
from the continuum is a model error, not a discretisation error (:mod:`ancf_casadi.selection.model_error`).

* ``table2``: the slender Table 2 cantilever (10 N tip force); continuum: NE with 80, 160 and 320
  elements, extrapolated with the observed order 1.99 (estimated error 5e-8 m).  Error: the tip
  displacement's distance from the reference, relative to its norm.
* ``table5``: the thick Table 5 beam (1e8 N); continuum: NE with 2560 to 20480 elements (compiled
  kernels), extrapolated twice (orders 1, then 2): estimated error 2e-9 m, 1e-8 relative.
* ``elastica``: the slender cantilever under P L^2/EI = 10 (Newton along 10 load steps); continuum: NE with
  320, 640, 1280 elements, extrapolated (1.3e-7 m).  CPU time of the path.
* ``rollup``: the tip moment 2 pi EI / L (k = 1, 20 load steps; on the section where the element has one,
  :mod:`ancf_casadi_studies.rollup`); error over L.  Continuum: NE with 640, 1280, 2560 elements,
  extrapolated with the observed order 2.03 (1e-7 m; NE-ANS 640/1280/2560 extrapolated lies 4.8e-9 away).
* ``pendulum``, ``cantilever_gravity``: NE with 10 elements, every integrator and step; reference: Radau IIA
  at a quarter of the smallest step (a converged fine run of the same mesh); error: the largest distance of
  the tip from the reference's over [0, t_end] (m), relative to the reference tip's largest displacement.

Every run, the dynamic references included, is an independent task (``run_task``); ``run(jobs=N)`` runs
them in N processes (``concurrent.futures``, longest first, the kernels built once before the workers
fork) and returns the rows in the task order, identical to the serial run but for the CPU times (process
time of each run, in its own process).  ``benchmarks/bench_jobs.py`` measures the speed-up.
"""

from __future__ import annotations

import csv
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.app.study_command import check_jobs
from ancf_casadi.kernels.preintegration import select_kernel
from ancf_casadi.progress import Heartbeat, Progress
from ancf_casadi.selection.models import median_cpu

from ._io import save_figure, write_csv

NAME = "work_precision"
TITLE = "Work-precision: error against CPU time for every element, mesh, integrator and step"
COLUMNS = ("scene", "element", "n_elements", "integrator", "dt", "error", "cpu_s", "pareto", "reference")
STATIC_SCENES = ("table2", "table5", "elastica", "rollup")
DYNAMIC_SCENES = ("pendulum", "cantilever_gravity")
ELEMENTS = ("omsh", "patsh", "ne", "ne_ans", "cable", "cable5")
MESHES = (2, 5, 10, 20, 40, 80)
INTEGRATORS = ("generalized_alpha", "hht", "newmark", "bdf2", "radau_iia")
DTS = (4e-3, 2e-3, 1e-3, 5e-4)
REFERENCES_CSV = Path(__file__).parent / "data" / "work_precision_references.csv"
CABLES = ("cable", "cable5")


def load_references(path: Path = REFERENCES_CSV) -> dict[tuple[str, str], dict]:
    """``(scene, physics) -> {"tip": (ux, uy), "estimated_error": m, "source": text}``."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln and not ln.startswith("#")]
    out = {}
    for r in csv.DictReader(lines):
        tip = (float(r["ux"]), float(r["uy"]))
        out[(r["scene"], r["physics"])] = {"tip": tip, "estimated_error": float(r["estimated_error"]),
                                           "source": r["source"]}  # fmt: skip
    return out


REFERENCES = load_references()
# the continuum references of the paper's Table 2 and Table 5 beams
TABLE_REFERENCES = {s: REFERENCES[(s, "continuum")]["tip"] for s in ("table2", "table5")}


def physics_of(element: str) -> str:
    """The physics an element converges to: ``green_rod`` for the cables, ``continuum`` otherwise."""
    return "green_rod" if element in CABLES else "continuum"


def reference_tip(scene: str, element: str) -> np.ndarray:
    """The converged tip displacement (m) of the physics ``element`` models, in ``scene``."""
    return np.array(REFERENCES[(scene, physics_of(element))]["tip"])


def _table_model(scene: str, element: str, n: int) -> ac.Model:
    from .static_tables import CASES, build_model

    return build_model(CASES["slender_force" if scene == "table2" else "thick_force"], element, n)


def _static_task(scene: str, element: str, n: int, repeats: int = 3) -> tuple[float, float]:
    """(relative error, CPU time) of one static run; the element kernel is built beforehand (it is cached
    per process), the CPU time is the median of ``repeats`` runs when they are cheap."""
    el = ac.get_element(element)
    select_kernel(el, ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS)
    cpu, err = median_cpu(lambda: _static_error(scene, element, n), repeats)
    return err, cpu


def static_tip(scene: str, element: str, n: int) -> np.ndarray:
    """The tip displacement (m) of one static run of ``scene`` (along its load steps)."""
    if scene in TABLE_REFERENCES:
        m = _table_model(scene, element, n)
        return np.array(ac.solve_static(m, ac.Newton()).tip()["displacement"])
    if scene == "elastica":
        from . import elastica

        m, steps = elastica.model(element, n, 10.0), [k / 10 for k in range(1, 11)]
    elif scene == "rollup":
        from . import rollup

        m, steps = rollup.model(element, n), [k / 20 for k in range(1, 21)]
    else:
        raise ValueError(f"scene: unknown static scene {scene!r}")
    prepared = ac.Newton().prepare(m)
    x, lam = np.zeros(m.n_free), 0.0
    for s in steps:
        sol = ac.solve_static(m, prepared=prepared, lam=s, x0=x, lam0=lam)
        x, lam = sol.x, sol.lam
    return np.array(sol.tip()["displacement"])


def _static_error(scene: str, element: str, n: int) -> float:
    ref = reference_tip(scene, element)
    return float(np.linalg.norm(static_tip(scene, element, n) - ref) / np.linalg.norm(ref))


def _dyn_model(scene: str):
    from . import cantilever_gravity, pendulum

    return (pendulum if scene == "pendulum" else cantilever_gravity).build("ne", 10)


def _integrator(name: str):
    from ancf_casadi.solvers.dynamics import INTEGRATORS as KNOWN

    return KNOWN[name]()


def _tips(scene: str, integrator: str, dt: float, t_end: float, sample: float) -> tuple[np.ndarray, float, bool]:
    from ancf_casadi.solvers.dynamics import simulate

    m = _dyn_model(scene)
    t0 = time.process_time()
    tr = simulate(m, _integrator(integrator), t_end=t_end, dt=dt, progress=False)
    cpu = time.process_time() - t0
    every = max(1, round(sample / dt))
    return tr.point_history()[::every], cpu, tr.ok


def run_task(task: tuple) -> dict:
    """One run: ``(scene, element, n, None, None)`` (statics: its row, with ``error``) or ``(scene, element, n,
    integrator, dt, t_end, sample)`` (dynamics: its row with the sampled tip history ``tips`` and ``ok``; the
    error against the scene's reference run is taken once every run is done, see :func:`run`)."""
    scene, element, n, integrator, dt = task[:5]
    row = {"scene": scene, "element": element, "n_elements": n, "integrator": integrator or "", "dt": dt or ""}
    row["reference"] = physics_of(element) if integrator is None else "radau_iia"
    if integrator is None:
        try:
            row["error"], row["cpu_s"] = _static_task(scene, element, n)
        except ac.SolveError:
            row["error"], row["cpu_s"] = math.nan, math.nan
        return row
    t_end, sample = task[5:7]
    tips, cpu, ok = _tips(scene, integrator, dt, t_end, sample)
    row["tips"], row["cpu_s"], row["ok"] = tips.tolist(), cpu, ok
    return row


def _dynamic_error(row: dict, ref: np.ndarray) -> float:
    tips = np.asarray(row["tips"])
    k = min(len(tips), len(ref))
    scale = float(np.max(np.linalg.norm(ref - ref[0], axis=1)))
    if not (row["ok"] and k == len(ref)):
        return math.nan
    return float(np.max(np.linalg.norm(tips[:k] - ref[:k], axis=1))) / scale


def tasks(fast: bool = False, scenes: tuple[str, ...] | None = None) -> tuple[list[tuple], list[tuple]]:
    """(the runs of the study, the reference runs of its dynamic scenes: Radau IIA at a quarter of the
    smallest step); every one an independent task."""
    scenes = scenes or STATIC_SCENES + DYNAMIC_SCENES
    meshes = (2, 5, 10) if fast else MESHES
    out: list[tuple] = []
    for scene in scenes:
        if scene in STATIC_SCENES:
            out += [(scene, el, n, None, None) for el in ELEMENTS for n in meshes]
    dyn = [s for s in scenes if s in DYNAMIC_SCENES]
    t_end = 0.02 if fast else 0.2
    dts = (2e-3, 1e-3) if fast else DTS
    integrators = ("generalized_alpha", "bdf2", "radau_iia") if fast else INTEGRATORS
    sample = dts[0]
    refs = [(s, "ne", 10, "radau_iia", dts[-1] / 4, t_end, sample) for s in dyn]
    for scene in dyn:
        out += [(scene, "ne", 10, ig, dt, t_end, sample) for ig in integrators for dt in dts]
    return out, refs


# relative cost of one run, for longest-first scheduling: load steps x mesh (statics), time steps x the
# integrator's stages (dynamics); measured on the --fast set, only the order matters
STATIC_STEPS = {"table2": 1.5, "table5": 3.0, "elastica": 10.0, "rollup": 20.0}
STAGES = {"radau_iia": 4.0}


def cost(task: tuple) -> float:
    """The predicted relative cost of a task (only its rank among the tasks is used)."""
    scene, element, n, integrator, dt = task[:5]
    if integrator is None:
        return STATIC_STEPS.get(scene, 1.0) * (4.0 + n) * (1.5 if element == "cable5" else 1.0)
    return (task[5] / dt) * STAGES.get(integrator, 1.0) * 0.5


def _map(fn, items: list, jobs: int, label: str | None = None, progress: bool | None = None, executor=None) -> list:
    """``[fn(it) for it in items]``, in ``jobs`` processes or on ``executor`` (anything with an ordered
    ``map``: a ``concurrent.futures`` executor, ``dask.distributed.Client(...).get_executor()``).

    In parallel the tasks are handed out longest first (:func:`cost`), so that no long task starts last and
    leaves the other processes idle; the results come back in the order of ``items``."""
    bar = Progress(len(items), label, progress) if label else None
    if executor is None and jobs <= 1:
        out = []
        for it in items:
            out.append(fn(it))
            if bar:
                bar.advance(str(it[:3]))
        return out
    order = sorted(range(len(items)), key=lambda i: -cost(items[i]))
    results: list = [None] * len(items)
    if executor is None:
        _warm(items)  # the kernels and imports, once in this process: the forked workers inherit them
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for i, res in zip(order, pool.map(fn, [items[i] for i in order]), strict=True):
                results[i] = res
                if bar:
                    bar.advance()
        return results
    for i, res in zip(order, executor.map(fn, [items[i] for i in order]), strict=True):
        results[i] = res
        if bar:
            bar.advance()
    return results


def _warm(items: list) -> None:
    """Build the element kernels and import the scene modules the tasks use (before the workers fork)."""
    from . import cantilever_gravity, elastica, pendulum, rollup, static_tables  # noqa: F401

    for element in dict.fromkeys(it[1] for it in items):
        el = ac.get_element(element)
        select_kernel(el, ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS)


def pareto(rows: list[dict]) -> list[bool]:
    """True for the rows no other row beats in both CPU time and error (NaN errors are never on it)."""
    flags = []
    for r in rows:
        ok = math.isfinite(r["error"]) and math.isfinite(r["cpu_s"])
        if ok:
            for o in rows:
                if o is r or not math.isfinite(o["error"]):
                    continue
                if (
                    o["cpu_s"] <= r["cpu_s"]
                    and o["error"] <= r["error"]
                    and (o["cpu_s"], o["error"])
                    != (
                        r["cpu_s"],
                        r["error"],
                    )
                ):
                    ok = False
                    break
        flags.append(ok)
    return flags


def default_jobs() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def run(
    fast: bool = False,
    progress: bool | None = None,
    jobs: int | None = None,
    scenes: tuple[str, ...] | None = None,
    executor=None,
) -> dict:
    """Every run of the study in ``jobs`` processes (default: the cores available), or on ``executor``
    (e.g. a Dask cluster's ``client.get_executor()``, for sweeps that outgrow one machine)."""
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: must be a positive integer, got {jobs!r}")
    t0 = time.perf_counter()
    work, refs = tasks(fast, scenes)
    done = _map(run_task, work + refs, jobs, "work-precision", progress, executor)
    rows, ref_rows = done[: len(work)], done[len(work) :]
    ref_tips = {r["scene"]: np.asarray(r["tips"]) for r in ref_rows}
    for r in rows:
        if "tips" in r:
            r["error"] = _dynamic_error(r, ref_tips[r["scene"]])
            del r["tips"], r["ok"]
    for scene in dict.fromkeys(r["scene"] for r in rows):
        sel = [r for r in rows if r["scene"] == scene]
        for r, flag in zip(sel, pareto(sel), strict=True):
            r["pareto"] = flag
    return {"rows": rows, "jobs": jobs, "wall_s": time.perf_counter() - t0}


def _label(r: dict) -> str:
    if r["integrator"]:
        return f"{r['integrator']} dt={r['dt']:g}"
    return f"{r['element']} {r['n_elements']}"


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    rows = results["rows"]
    paths = [write_csv(out_dir / f"{NAME}.csv", rows, COLUMNS)]
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    for scene in dict.fromkeys(r["scene"] for r in rows):
        sel = [r for r in rows if r["scene"] == scene and math.isfinite(r["error"])]
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        key = "integrator" if sel and sel[0]["integrator"] else "element"
        for i, name in enumerate(dict.fromkeys(r[key] for r in sel)):
            pts = sorted((r for r in sel if r[key] == name), key=lambda r: r["cpu_s"])
            errs = [max(r["error"], 1e-16) for r in pts]
            ax.loglog([r["cpu_s"] for r in pts], errs, "o-", color=f"C{i}", ms=4, lw=0.8, label=name)
        front = sorted((r for r in sel if r["pareto"]), key=lambda r: r["cpu_s"])
        if front:
            ax.step([r["cpu_s"] for r in front], [max(r["error"], 1e-16) for r in front], "k--", where="post",
                    lw=1.5, label="Pareto front")  # fmt: skip
            for r in front:
                ax.annotate(_label(r), (r["cpu_s"], max(r["error"], 1e-16)), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")  # fmt: skip
        ax.set_xlabel("CPU time (s, process time)")
        ax.set_ylabel(
            "relative error (cables: against the rod; others: the continuum)"
            if key == "element"
            else "relative error against Radau IIA"
        )
        ax.set_title(f"work-precision: {scene}")
        ax.legend(fontsize=7)
        paths.append(save_figure(fig, out_dir / f"{NAME}_{scene}.png"))
    return paths


def headline(results: dict) -> str:
    """The number of runs, the Pareto-optimal ones, and the processes."""
    rows = results["rows"]
    front = sum(bool(r.get("pareto")) for r in rows)
    return f"{len(rows)} runs, {front} on a Pareto front, {results['jobs']} processes, {results['wall_s']:.0f} s wall"


def main(argv=None) -> int:
    """``python -m studies.work_precision [--out DIR] [--fast] [--jobs N]``."""
    import argparse

    parser = argparse.ArgumentParser(prog=f"python -m studies.{NAME}", description=TITLE)
    parser.add_argument("--out", type=Path, default=Path("ancf-out"))
    parser.add_argument("--fast", action="store_true", help="a reduced set that runs in about a minute")
    parser.add_argument(
        "--jobs", type=int, default=None, help="processes (default: the cores available); capped at the cores"
    )
    args = parser.parse_args(argv)
    try:
        jobs = check_jobs(args.jobs)
    except ValueError as exc:
        parser.error(str(exc))
    with Heartbeat(f"study {NAME}"):
        results = run(fast=args.fast, jobs=jobs)
        paths = save(results, args.out)
    for path in paths:
        print(path)
    print(f"wall time {results['wall_s']:.1f} s with {results['jobs']} processes")
    print(f"study {NAME}: {headline(results)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
