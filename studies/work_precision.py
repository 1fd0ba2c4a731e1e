"""Work-precision: error against CPU time for every element and mesh (statics) and every integrator and
step (dynamics), one chart per scene with the Pareto front (no other run is both cheaper and more
accurate) drawn and named.

Scenes and their references:

* ``table2``: the slender Table 2 cantilever (10 N tip force); reference: NE with 80, 160 and 320
  elements, Richardson-extrapolated with the observed order 1.99 (estimated error 5e-8 m).  Error: the
  tip displacement's distance from it, relative to its norm.
* ``table5``: the thick Table 5 beam (1e8 N); reference: NE with 160, 320, 640 elements, extrapolated with
  the observed order 0.96 (estimated error 2.8e-5 m, 1.5e-4 relative: errors below that are not resolved).
* ``elastica``: the slender cantilever under P L^2/EI = 10 (Newton along 10 load steps); reference: the
  exact inextensible elastica (elliptic integrals, ``ancf_casadi.analytic``).  CPU time of the path.
* ``rollup``: the tip moment 2 pi EI / L (k = 1, 20 load steps); reference: the analytic circle (the tip
  back at the clamp); error over L.
* ``pendulum``, ``cantilever_gravity``: NE with 10 elements, every integrator and step; reference: Radau IIA
  at a quarter of the smallest step (a converged fine run of the same mesh); error: the largest distance of
  the tip from the reference's over [0, t_end] (m), relative to the reference tip's largest displacement.

Every run is an independent task (``run_task``); ``run(jobs=N)`` runs them in N processes
(``concurrent.futures``) and returns the rows in the task order, identical to the serial run but for the
CPU times (process time of each run, in its own process).
"""

from __future__ import annotations

import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.progress import Progress
from ancf_casadi.selection import median_cpu

from ._io import save_figure, write_csv

NAME = "work_precision"
TITLE = "Work-precision: error against CPU time for every element, mesh, integrator and step"
COLUMNS = ("scene", "element", "n_elements", "integrator", "dt", "error", "cpu_s", "pareto")
STATIC_SCENES = ("table2", "table5", "elastica", "rollup")
DYNAMIC_SCENES = ("pendulum", "cantilever_gravity")
ELEMENTS = ("omsh", "patsh", "ne", "ne_ans", "cable", "cable5")
MESHES = (2, 5, 10, 20, 40, 80)
INTEGRATORS = ("generalized_alpha", "hht", "newmark", "bdf2", "radau_iia")
DTS = (4e-3, 2e-3, 1e-3, 5e-4)
# the references of the static scenes from the paper's tables (see the module documentation)
TABLE_REFERENCES = {
    "table2": (-0.00023986958301426502, -0.019993456529812954),
    "table5": (-0.020558420195591065, -0.19320197974903752),
}


def _table_model(scene: str, element: str, n: int) -> ac.Model:
    from .static_tables import CASES, build_model

    return build_model(CASES["slender_force" if scene == "table2" else "thick_force"], element, n)


def _static_task(scene: str, element: str, n: int, repeats: int = 3) -> tuple[float, float]:
    """(relative error, CPU time) of one static run; the element kernel is built beforehand (it is cached
    per process), the CPU time is the median of ``repeats`` runs when they are cheap."""
    el = ac.get_element(element)
    ac.element_kernel(el, ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS)
    cpu, err = median_cpu(lambda: _static_error(scene, element, n), repeats)
    return err, cpu


def _static_error(scene: str, element: str, n: int) -> float:
    if scene in TABLE_REFERENCES:
        ref = np.array(TABLE_REFERENCES[scene])
        m = _table_model(scene, element, n)
        d = np.array(ac.solve_static(m, ac.Newton()).tip()["displacement"])
        return float(np.linalg.norm(d - ref) / np.linalg.norm(ref))
    if scene == "elastica":
        from . import elastica

        m = elastica.model(element, n, 10.0)
        prepared = ac.Newton().prepare(m)
        x, lam = np.zeros(m.n_free), 0.0
        for k in range(1, 11):
            sol = ac.solve_static(m, prepared=prepared, lam=k / 10, x0=x, lam0=lam)
            x, lam = sol.x, sol.lam
        d = np.array(sol.tip()["displacement"]) / elastica.L
        exact = ac.analytic.cantilever_elastica(10.0)
        return float(math.hypot(d[0] - exact.ux, d[1] - exact.uy) / math.hypot(exact.ux, exact.uy))
    if scene == "rollup":
        from . import rollup

        rows, _, _ = rollup.roll(element, n, tuple(np.round(np.arange(0.05, 1.0001, 0.05), 10)))
        return float(rows[-1]["error"])
    raise ValueError(f"scene: unknown static scene {scene!r}")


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
    """One run: ``(scene, element, n, None, None)`` (statics) or ``(scene, element, n, integrator, dt,
    t_end, sample, reference_tips)`` (dynamics); returns its CSV row (without ``pareto``)."""
    scene, element, n, integrator, dt = task[:5]
    row = {"scene": scene, "element": element, "n_elements": n, "integrator": integrator or "", "dt": dt or ""}
    if integrator is None:
        try:
            row["error"], row["cpu_s"] = _static_task(scene, element, n)
        except ac.SolveError:
            row["error"], row["cpu_s"] = math.nan, math.nan
        return row
    t_end, sample, ref = task[5:8]
    tips, cpu, ok = _tips(scene, integrator, dt, t_end, sample)
    ref = np.asarray(ref)
    k = min(len(tips), len(ref))
    scale = float(np.max(np.linalg.norm(ref - ref[0], axis=1)))
    err = float(np.max(np.linalg.norm(tips[:k] - ref[:k], axis=1))) / scale if ok and k == len(ref) else math.nan
    row["error"], row["cpu_s"] = err, cpu
    return row


def tasks(fast: bool = False, scenes: tuple[str, ...] | None = None, jobs: int = 1, executor=None) -> list[tuple]:
    """The runs of the study (the dynamic references are computed here, in ``jobs`` processes)."""
    scenes = scenes or STATIC_SCENES + DYNAMIC_SCENES
    meshes = (2, 5, 10) if fast else MESHES
    out: list[tuple] = []
    for scene in scenes:
        if scene in STATIC_SCENES:
            out += [(scene, el, n, None, None) for el in ELEMENTS for n in meshes]
    dyn = [s for s in scenes if s in DYNAMIC_SCENES]
    if dyn:
        t_end = 0.02 if fast else 0.2
        dts = (2e-3, 1e-3) if fast else DTS
        integrators = ("generalized_alpha", "bdf2", "radau_iia") if fast else INTEGRATORS
        sample = dts[0]
        ref_tasks = [(s, "radau_iia", dts[-1] / 4, t_end, sample) for s in dyn]
        refs = _map(_tips_task, ref_tasks, jobs, executor=executor)
        for scene, (ref, _, _) in zip(dyn, refs, strict=True):
            out += [(scene, "ne", 10, ig, dt, t_end, sample, ref.tolist()) for ig in integrators for dt in dts]
    return out


def _tips_task(args: tuple):
    return _tips(*args)


def _map(fn, items: list, jobs: int, label: str | None = None, progress: bool | None = None, executor=None) -> list:
    """``[fn(it) for it in items]``, in ``jobs`` processes or on ``executor`` (anything with an ordered
    ``map``: a ``concurrent.futures`` executor, ``dask.distributed.Client(...).get_executor()``)."""
    bar = Progress(len(items), label, progress) if label else None
    if executor is not None:
        out = []
        for res in executor.map(fn, items):
            out.append(res)
            if bar:
                bar.advance()
        return out
    if jobs <= 1:
        out = []
        for it in items:
            out.append(fn(it))
            if bar:
                bar.advance(str(it[:3]))
        return out
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        out = []
        for res in pool.map(fn, items):
            out.append(res)
            if bar:
                bar.advance()
        return out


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
    work = tasks(fast, scenes, jobs, executor)
    rows = _map(run_task, work, jobs, "work-precision", progress, executor)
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
    from ancf_casadi.plotting import pyplot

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
        ax.set_ylabel("relative error against the reference")
        ax.set_title(f"work-precision: {scene}")
        ax.legend(fontsize=7)
        paths.append(save_figure(fig, out_dir / f"{NAME}_{scene}.png"))
    return paths


def main(argv=None) -> int:
    """``python -m studies.work_precision [--out DIR] [--fast] [--jobs N]``."""
    import argparse

    parser = argparse.ArgumentParser(prog=f"python -m studies.{NAME}", description=TITLE)
    parser.add_argument("--out", type=Path, default=Path("ancf-out"))
    parser.add_argument("--fast", action="store_true", help="a reduced set that runs in about a minute")
    parser.add_argument("--jobs", type=int, default=None, help="processes (default: the cores available)")
    args = parser.parse_args(argv)
    results = run(fast=args.fast, jobs=args.jobs)
    for path in save(results, args.out):
        print(path)
    print(f"wall time {results['wall_s']:.1f} s with {results['jobs']} processes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
