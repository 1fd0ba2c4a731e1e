"""Statics benchmark: build time apart from solve time, medians over repeats, ratios measured in one run.

    python benchmarks/bench_statics.py [--repeats 5] [--out ancf-out/benchmarks]

Measures, for each element on the Table 2 beam with 10 and 100 elements:
  kernel_s   building the element's SX kernel (energy, gradient, Hessian; once per element and law)
  model_s    building the model's mapped/scattered MX Functions
  solver_s   building the IPOPT nlpsol around them
  ipopt_s    one IPOPT solve (median), and newton_s one Newton solve (median)
and the ratios ipopt/newton and threads=2 / serial for the 3D element.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ancf_casadi as ac
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi_studies.static_tables import CASES, build_model  # noqa: E402


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(repeats: int = 5) -> list[dict]:
    rows = []
    case = CASES["slender_force"]
    for element in ("omsh", "patsh", "ne", "shen"):
        el = ac.get_element(element)
        law = ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS
        element_kernel.cache_clear()
        t0 = time.perf_counter()
        element_kernel(el, law)
        kernel_s = time.perf_counter() - t0
        for n in (10, 100):
            for threads in (1, 2) if el.dim == 3 else (1,):
                model = build_model(case, element, n)
                model = ac.Model(model.beam, model.material, model.constraints, model.loads, threads=threads)
                t0 = time.perf_counter()
                model.functions  # noqa: B018
                model_s = time.perf_counter() - t0
                t0 = time.perf_counter()
                ipopt = ac.Ipopt().prepare(model)
                solver_s = time.perf_counter() - t0
                newton = ac.Newton().prepare(model)
                x0 = np.zeros(model.n_free)
                res = ipopt.solve(x0, 1.0)
                ipopt_s = _median_time(lambda ipopt=ipopt, x0=x0: ipopt.solve(x0, 1.0), repeats)
                newton_s = _median_time(lambda newton=newton, x0=x0: newton.solve(x0, 1.0), repeats)
                rows.append(
                    {
                        "element": element,
                        "n_elements": n,
                        "threads": threads,
                        "n_unknowns": model.n_free,
                        "kernel_s": kernel_s,
                        "model_s": model_s,
                        "solver_s": solver_s,
                        "ipopt_s": ipopt_s,
                        "ipopt_iterations": res.iterations,
                        "newton_s": newton_s,
                        "ipopt_over_newton": ipopt_s / newton_s,
                    }
                )
                print(
                    f"{element:6} n={n:3} threads={threads} unknowns={model.n_free:5}  kernel {kernel_s:6.3f}s  "
                    f"model {model_s:6.3f}s  nlpsol {solver_s:6.3f}s  ipopt {ipopt_s:7.4f}s "
                    f"({res.iterations} it)  newton {newton_s:7.4f}s  ratio {ipopt_s / newton_s:4.2f}"
                )
    for r in rows:
        if r["element"] == "shen" and r["threads"] == 2:
            serial = next(
                s for s in rows if s["element"] == "shen" and s["n_elements"] == r["n_elements"] and s["threads"] == 1
            )
            r["speedup_threads"] = serial["ipopt_s"] / r["ipopt_s"]
            print(f"shen n={r['n_elements']}: IPOPT with 2 threads is {r['speedup_threads']:.2f}x faster than serial")
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", type=Path, default=Path("ancf-out") / "benchmarks")
    args = p.parse_args(argv)
    rows = run(args.repeats)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "statics.json").write_text(json.dumps(rows, indent=2))
    print(args.out / "statics.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
