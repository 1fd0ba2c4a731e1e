"""Static scaling: the slender cantilever (`cable`, or the paper's `ne` with ``--element ne``) solved by Newton
from 10 to 10^5 elements, build apart from solve, peak memory per size, and the fitted exponent of the solve
time, t ~ n^k.

    python benchmarks/bench_static_scaling.py [--element cable|ne] [--sizes 10 100 1000 10000 50000 100000]
                                              [--repeats 3] [--interpreted] [--readme]

Each size runs in its own process (so that its peak resident memory is its own, read from ``getrusage``):
build = the model's Functions with the compiled kernels (loaded from the cache; compiled once otherwise) and
the prepared Newton; solve = ``PreparedNewton.solve`` from the reference (median of the repeats, wall time and
the process's CPU time: on a shared machine the CPU time is the steadier measure of the work).  A size
beyond double precision is refused before any graph is built (:mod:`ancf_casadi.diagnostics.precision`) and
reported as such.  The tip deflection is compared with the tip of 10^3 elements for the cubic cable (converged
there) and, for `ne` (whose tip converges at first order in the element length: its transverse gradients are
linear along the element), with the Richardson extrapolation of the tips at 10^3, 10^4 and 10^5 elements.
Peak memory is read after the build and after the solves.  Writes benchmarks/results/static_scaling.json
(``static_scaling_ne.json``) and, with --readme, the table between the markers in benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

L, H, W, E, NU, F = 1.0, 0.01, 0.01, 2e11, 0.3, 10.0


def cantilever(n: int, compiled: bool, element: str = "cable"):
    """The slender cantilever of ``n`` ``element`` elements under its tip force (compiled kernels or not)."""
    import ancf_casadi as ac
    from ancf_casadi.kernels.compiled import CompileOptions

    mat = ac.plane_stress(E=E, nu=NU, shear_factor=ac.paper_shear_factor(NU))
    return ac.Model(
        ac.Beam(element, L, H, W, n),
        mat,
        [ac.Clamp(at=0.0)],
        [ac.PointForce(at=L, value=(0.0, -F))],
        compiled=CompileOptions() if compiled else None,
    )


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def one(n: int, repeats: int, compiled: bool, element: str = "cable") -> dict:
    import ancf_casadi as ac
    from ancf_casadi import diagnostics
    from ancf_casadi.kernels.compiled import path_of

    model = cantilever(n, compiled, element)
    out: dict = {"n_elements": n, "n_unknowns": model.n_free}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out["floor"] = diagnostics.check_precision(model)
        except ValueError as exc:
            out["refused"] = str(exc)
            out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
            return out
    t0 = time.perf_counter()
    prepared = ac.Newton().prepare(model)  # builds the model's Functions: here, apart from the solve
    out["build_s"] = time.perf_counter() - t0
    out["peak_build_mb"] = _peak_mb()
    out["path"] = path_of(model.functions.residual)
    times, cpu, res = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        res = prepared.solve(np.zeros(model.n_free), 1.0)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    assert res is not None
    ref, _ = model.point(model.q_ref, L)
    out.update(
        solve_s=float(np.median(times)),
        solve_s_all=times,
        solve_cpu_s=float(np.median(cpu)),
        status=res.status.value,
        criterion=res.criterion,
        residual=res.residual,
        iterations=res.iterations,
        tip_uy=float(model.point(model.full(res.x), L)[0][1] - ref[1]),
        linear_solver=prepared.linear_solver,
        peak_rss_mb=_peak_mb(),
    )
    out["s_per_iteration"] = out["solve_s"] / max(res.iterations, 1)
    return out


def interleaved(sizes: list[int], repeats: int, compiled: bool, element: str = "cable") -> dict:
    """Solve times of all ``sizes`` built in one process, the sizes taking turns in every repetition (a burst of
    load on a shared machine then hits every size alike); medians."""
    import ancf_casadi as ac

    built = {}
    for n in sizes:
        model = cantilever(n, compiled, element)
        built[n] = (model, ac.Newton().prepare(model))
    samples: dict[int, list[float]] = {n: [] for n in sizes}
    iters: dict[int, int] = {}
    for _ in range(repeats):
        for n, (model, prepared) in built.items():
            t0 = time.perf_counter()
            res = prepared.solve(np.zeros(model.n_free), 1.0)
            samples[n].append(time.perf_counter() - t0)
            iters[n] = res.iterations
    return {
        str(n): {
            "solve_s": float(np.median(v)),
            "iterations": iters[n],
            "s_per_iteration": float(np.median(v)) / iters[n],
        }
        for n, v in samples.items()
    }


def fit(ns, ts) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def reference(rows: list[dict], element: str) -> tuple[float | None, str]:
    """(reference tip, its label): the tip of 10^3 elements for the cable; for `ne` the Richardson extrapolation of
    the tips at 10^3, 10^4, 10^5 elements (order estimated from the three), else the finest tip solved."""
    tips = {r["n_elements"]: r["tip_uy"] for r in rows if "tip_uy" in r}
    if element == "cable":
        return tips.get(1000), "vs 10^3"
    if all(n in tips for n in (1000, 10000, 100000)):
        t1, t2, t3 = tips[1000], tips[10000], tips[100000]
        order = float(np.log10((t2 - t1) / (t3 - t2)))
        return t3 + (t3 - t2) / (10**order - 1), f"vs Richardson (order {order:.2f})"
    if not tips:
        return None, "-"
    finest = max(tips)
    return tips[finest], f"vs {finest}"


def table(rows: list[dict], exps: dict, inter: dict | None = None, element: str = "cable") -> str:
    ref, label = reference(rows, element)
    lines = [
        "| elements | unknowns | build (s) | solve (s) | solve, CPU (s) | iterations | per iteration (s) | "
        f"accepted on | scaled residual / floor | tip u_y (m) | {label} | peak RSS build / solve (MB) | "
        "kB per element |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        kb = 1e3 * r["peak_rss_mb"] / r["n_elements"]
        if "refused" in r:
            lines.append(
                f"| {r['n_elements']} | {r['n_unknowns']} | refused: {r['refused'][:90]}... | | | | | | | | | "
                f"{r['peak_rss_mb']:.0f} | {kb:.1f} |"
            )
            continue
        rel = f"{abs(r['tip_uy'] / ref - 1):.1e}" if ref else "-"
        build_mb = f"{r['peak_build_mb']:.0f} / " if "peak_build_mb" in r else ""
        lines.append(
            f"| {r['n_elements']} | {r['n_unknowns']} | {r['build_s']:.3g} | {r['solve_s']:.3g} | "
            f"{r.get('solve_cpu_s', float('nan')):.3g} | {r['iterations']} | "
            f"{r['s_per_iteration']:.3g} | {r['criterion']} | {r['residual']:.1e} / {r['floor']:.1e} | "
            f"{r['tip_uy']:.12e} | {rel} | {build_mb}{r['peak_rss_mb']:.0f} | {kb:.1f} |"
        )
    lines.append("")
    if inter:
        lines.append(
            "Interleaved in one process (median solve s / iterations): "
            + ", ".join(f"{n}: {v['solve_s']:.3g} / {v['iterations']}" for n, v in inter.items())
        )
        lines.append("")
    lines.append(
        "Fitted exponents, t ~ n^k over the sizes solved: "
        + ", ".join(f"{k} {v['exponent']:.2f} ({v['n'][0]} to {v['n'][-1]})" for k, v in exps.items())
    )
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--element", choices=("cable", "ne"), default="cable")
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000, 10000, 50000, 100000])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--interpreted", action="store_true", help="the interpreted kernels instead of the compiled")
    p.add_argument("--one", type=int, help=argparse.SUPPRESS)
    p.add_argument("--interleaved", type=int, nargs="*", help="also time these sizes interleaved in one process")
    p.add_argument("--readme", action="store_true")
    p.add_argument("--out", type=Path, help="default benchmarks/results/static_scaling[_ne].json")
    args = p.parse_args(argv)
    suffix = "" if args.element == "cable" else f"_{args.element}"
    out = args.out or HERE / "results" / f"static_scaling{suffix}.json"
    if args.one is not None:
        print(json.dumps(one(args.one, args.repeats, not args.interpreted, args.element)))
        return 0
    rows = []
    for n in args.sizes:  # one process per size, one after the other
        cmd = [sys.executable, __file__, "--one", str(n), "--repeats", str(args.repeats), "--element", args.element]
        cmd += ["--interpreted"] if args.interpreted else []
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            print(f"{n}: failed: {proc.stderr.strip()[-400:]}", flush=True)
            continue
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        rows.append(row)
        print({k: v for k, v in row.items() if k != "solve_s_all"}, flush=True)
    solved = [r for r in rows if r.get("status") == "converged"]
    exps = {}
    if len(solved) >= 2:
        ns = [r["n_elements"] for r in solved]
        for key in ("solve_s", "solve_cpu_s", "s_per_iteration", "build_s"):
            if all(key in r for r in solved):
                exps[key] = {"exponent": fit(ns, [r[key] for r in solved]), "n": ns}
    path = "interpreted" if args.interpreted else "compiled"
    result = {"element": args.element, "path": path, "rows": rows, "exponents": exps}
    if args.interleaved:
        inter = interleaved(args.interleaved, args.repeats, not args.interpreted, args.element)
        ns = [int(k) for k in inter]
        result["interleaved"] = inter
        for key in ("solve_s", "s_per_iteration"):
            exps[f"{key} (interleaved)"] = {"exponent": fit(ns, [v[key] for v in inter.values()]), "n": ns}
        print(inter)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2))
    text_table = table(rows, exps, result.get("interleaved"), args.element)
    print(text_table)
    if args.readme:
        readme = HERE / "README.md"
        text = readme.read_text()
        start, end = (
            f"<!-- static-scaling{suffix.replace('_', '-')}:start -->",
            f"<!-- static-scaling{suffix.replace('_', '-')}:end -->",
        )
        head, rest = text.split(start)
        _, tail = rest.split(end)
        readme.write_text(head + start + "\n" + text_table + "\n" + end + tail)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
