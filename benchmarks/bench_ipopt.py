"""IPOPT against Newton on the slender static cantilever (``cable``, tip force 10 N), before and after the
round-off-floor tolerance, in one run (ratios are what to compare across machines).

    python benchmarks/bench_ipopt.py [--sizes 100 1000 10000] [--repeats 3] [--before-max 1000] [--out DIR]

Per mesh: ``newton_s`` one Newton solve from the reference (median), ``ipopt_s`` one IPOPT solve with the
default options (tolerance max(1e-10, eps max_i sum_j |K_ij|), result polished by Newton), and
``ipopt_before_s`` IPOPT as it was (fixed tol = 1e-10, no acceptance on the residual, no polish; meshes up to
``--before-max`` only, the 10^4 mesh ran for minutes).  Build times (model graphs, nlpsol) are apart.
Also: the status and iterations of each, and the tip difference to Newton.

Measured in one run (shared, busy 2-core machine; seconds per solve, ratios to Newton in the same run):

    n       Newton   IPOPT now (ratio, iterations)    IPOPT before (ratio, status)
    100     0.032    0.099 (3.1, 7)                   0.135 (4.3, Solve_Succeeded in 10)
    1000    0.229    0.599 (2.6, 6)                   33.0  (144, Maximum_Iterations_Exceeded at 200)
    10^4    5.96     14.6  (2.4, 7)                   not run (minutes)

IPOPT's tip agrees with Newton's to 2e-12 m at every size (tolerance given to IPOPT: 1.3e-8, 1.1e-5,
1.1e-2; then the Newton polish).

Measured again on the quiet machine (load average below 1), ``--sizes 1000 10000 --repeats 3 --before-max 0``:
the ratio is larger where Newton has become faster (assembly by gathers, LDL^T).  With the polish on the sparse
LU: 1000 elements 0.078 s / 0.235 s (3.01), 10^4 0.828 s / 3.49 s (4.22); with the polish on LDL^T (as
Newton; the LU's polish was 0.75 s of the 10^4 solve): 0.063 s / 0.225 s (3.54), 0.790 s / 2.93 s (3.71).
At 10^4, 7 IPOPT iterations: the Hessian of the Lagrangian 0.74 s (7 calls, 0.11 s each against 0.10 s for
the model's tangent), gradients 0.30 s (9), objectives 0.16 s (13), IPOPT's own work (MUMPS) about 1.0 s,
the polish 0.16 s.  IPOPT stays 3.5-3.7x behind our Newton: the bound of 3 is not met.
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

from _common import compiled  # noqa: E402

import ancf_casadi as ac  # noqa: E402
from ancf_casadi.compiled import CompileOptions  # noqa: E402


def _model(n: int) -> ac.Model:
    beam = ac.Beam("cable", 1.0, 0.01, 0.01, n)
    return ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -10.0))])


def _solve_s(prepared, model) -> tuple[float, object]:
    t0 = time.perf_counter()
    res = prepared.solve(np.zeros(model.n_free), 1.0)
    return time.perf_counter() - t0, res


def run(sizes=(100, 1000, 10000), repeats: int = 3, before_max: int = 1000, paths=("interpreted",)) -> list[dict]:
    rows = []
    for n in sizes:
        for path in paths:
            model = _model(n)
            if path == "compiled":
                model = compiled(model, CompileOptions())
            t0 = time.perf_counter()
            model.functions  # noqa: B018 - built (the kernels compiled or loaded) here, not in the solve
            model_s = time.perf_counter() - t0
            newton = ac.Newton().prepare(model)
            t0 = time.perf_counter()
            ipopt = ac.Ipopt().prepare(model)
            nlpsol_s = time.perf_counter() - t0
            tn, ti = [], []
            rn = ri = None
            for _ in range(repeats):  # interleaved: a burst of load hits both
                t, rn = _solve_s(newton, model)
                tn.append(t)
                t, ri = _solve_s(ipopt, model)
                ti.append(t)
            assert rn is not None and ri is not None
            newton_s, ipopt_s = statistics.median(tn), statistics.median(ti)
            row = {
                "n_elements": n,
                "path": path,
                "model_build_s": model_s,
                "nlpsol_build_s": nlpsol_s,
                "newton_s": newton_s,
                "newton_iterations": rn.iterations,
                "newton_status": rn.status.value,
                "ipopt_s": ipopt_s,
                "ipopt_status": ri.status.value,
                "ipopt_iterations": ri.iterations,
                "ipopt_detail": ri.detail,
                "ipopt_tol": ipopt.tol,
                "ipopt_tip_vs_newton": float(np.max(np.abs(ri.x - rn.x))),
                "ratio_ipopt_newton": ipopt_s / newton_s,
            }
            if n <= before_max and path == "interpreted":
                # as before: tol = 1e-10 whatever the mesh, IPOPT's own verdict (the bare nlpsol call)
                before = ac.Ipopt(roundoff=1e-300).prepare(model)
                t0 = time.perf_counter()
                before.solver(x0=np.zeros(model.n_free), p=[1.0, *model.mat])
                before_s = time.perf_counter() - t0
                stats = before.solver.stats()
                row.update(
                    {
                        "ipopt_before_s": before_s,
                        "ipopt_before_status": stats["return_status"],
                        "ipopt_before_iterations": int(stats["iter_count"]),
                        "ratio_before_newton": before_s / newton_s,
                        "speedup_after_before": before_s / ipopt_s,
                    }
                )
            rows.append(row)
            print(json.dumps(row), flush=True)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--before-max", type=int, default=1000)
    p.add_argument("--paths", nargs="+", choices=("interpreted", "compiled"), default=["interpreted", "compiled"])
    p.add_argument("--out", type=Path, default=Path("ancf-out/benchmarks"))
    a = p.parse_args(argv)
    rows = run(tuple(a.sizes), a.repeats, a.before_max, tuple(a.paths))
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "bench_ipopt.json").write_text(json.dumps(rows, indent=2))
    print(f"{'n':>6} {'path':>12} {'newton s':>9} {'ipopt s':>9} {'ratio':>6} {'before s':>9} {'before ratio':>12}")
    for r in rows:
        before = f"{r['ipopt_before_s']:9.3f} {r['ratio_before_newton']:12.1f}" if "ipopt_before_s" in r else ""
        times = f"{r['newton_s']:9.3f} {r['ipopt_s']:9.3f} {r['ratio_ipopt_newton']:6.2f}"
        print(f"{r['n_elements']:6d} {r['path']:>12} {times} {before}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
