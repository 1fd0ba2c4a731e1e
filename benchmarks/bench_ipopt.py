"""IPOPT against Newton on the slender static cantilever (``cable``, tip force 10 N), on the interpreted and the
compiled path, in one run (ratios are what to compare across machines).

    python benchmarks/bench_ipopt.py [--sizes 100 1000 10000] [--repeats 5] [--before-max 1000]
                                     [--paths interpreted compiled] [--out DIR]

Per mesh and path, interleaved, medians: ``newton_s`` one Newton solve from the reference; ``ipopt_s`` one
IPOPT solve with the default options (tolerance max(1e-10, eps max_i sum_j |K_ij|), the residual ratios of
its linear solves raised to that floor, no second-order corrections, the result polished by Newton);
``ipopt_linear_defaults_s`` the same with IPOPT's own defaults for its linear solves (``residual_ratio_max``
1e-10, ``residual_ratio_singular`` 1e-5, ``max_soc`` 4, through ``Ipopt(ipopt_options=...)``); and, on the
interpreted path up to ``--before-max``, ``ipopt_before_s``: the bare IPOPT call at tol = 1e-10 with its own
verdict (no acceptance on the residual, no polish).  Build times (model graphs, nlpsol) are apart.  Also: the
status and iterations of each, and the difference of IPOPT's coordinates to Newton's.

Measured in one run on the quiet 2-core machine (load average below 1), ``--sizes 100 1000 10000 --repeats 5
--before-max 1000``, seconds per solve and ratios to Newton on the same path:

    n      path         Newton   IPOPT (ratio)    IPOPT, its linear-solve defaults    bare, tol 1e-10
    100    interpreted  0.0054   0.015 (2.81)     0.017 (3.12)                        0.016 (8 it., succeeded)
    100    compiled     0.0010   0.0056 (5.82)    0.0070 (7.25)
    1000   interpreted  0.049    0.125 (2.53)     0.136 (2.76)                        0.188 (11 it., *)
    1000   compiled     0.0082   0.038 (4.60)     0.051 (6.14)
    10^4   interpreted  0.748    1.725 (2.31)     2.292 (3.07, regularised)
    10^4   compiled     0.164    0.650 (3.96)     1.384 (8.43, regularised)

(*) ``Search_Direction_Becomes_Too_Small``, a failure by IPOPT's verdict: the acceptance on the model's
residual is still what makes it a converged solve.
IPOPT converges in 7 / 6 / 6 iterations (Newton 4 / 5 / 6); its coordinates agree with Newton's to 1e-13 (the
polish).  IPOPT's residual ratio of a linear solve, |K dx - b| / (|dx| + |b|), is not relative to |K|: the
round-off of the scaled tangent puts it near the floor (1.9e-6 at 1000 elements, 1.4e-3 at 10^4).  With its
defaults every refinement "failed" (IPOPT raised MUMPS' pivot tolerance and solved again), at 10^4 the
tangent was taken for singular and regularised (delta_w = 1e-4 and down, 7 iterations), and each rejected
trial step cost four second-order corrections of an NLP without constraints.

Where IPOPT still loses on the compiled path: per iteration at 10^4 elements MUMPS' factorisation and IPOPT's
own work take about 40-50 ms, the Hessian 20 ms, the gradient 11 ms and the objectives about 8 ms, against
21 ms for a whole compiled Newton iteration (tangent, residual and LDL^T; casadi's LDL^T factorises this
tangent in 3 ms, MUMPS in about 40-57 ms); the polish adds 3 Newton steps (the round-off-limited tail: scaled
corrections 3e-5, 2e-8, 4e-11).  MUMPS is the only linear solver of the IPOPT that casadi ships (SPRAL is
built in but 40x slower at 1000 elements; the HSL solvers are not redistributable); its fill-reducing
orderings (AMD, AMF, QAMD, METIS, PORD) change it by about 10 %.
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

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompileOptions
from ancf_casadi.solvers.ipopt import IPOPT_LINEAR_SOLVE_DEFAULTS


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
            # the round-off-floor tolerance and the polish, but IPOPT's defaults for its linear solves
            linear = ac.Ipopt(ipopt_options=IPOPT_LINEAR_SOLVE_DEFAULTS).prepare(model)
            tn, ti, tl = [], [], []
            rn = ri = rl = None
            for _ in range(repeats):  # interleaved: a burst of load hits all three
                t, rn = _solve_s(newton, model)
                tn.append(t)
                t, ri = _solve_s(ipopt, model)
                ti.append(t)
                t, rl = _solve_s(linear, model)
                tl.append(t)
            assert rn is not None and ri is not None and rl is not None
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
                "ipopt_linear_defaults_s": statistics.median(tl),
                "ipopt_linear_defaults_iterations": rl.iterations,
                "ipopt_linear_defaults_regularised": max(linear.solver.stats()["iterations"]["regularization_size"])
                > 0,
                "ratio_linear_defaults_newton": statistics.median(tl) / newton_s,
            }
            if n <= before_max and path == "interpreted":
                # as before: tol = 1e-10 whatever the mesh, IPOPT's own verdict (the bare nlpsol call)
                before = ac.Ipopt(roundoff=1e-300, ipopt_options=IPOPT_LINEAR_SOLVE_DEFAULTS).prepare(model)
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
    head = f"{'n':>6} {'path':>12} {'newton s':>9} {'ipopt s':>9} {'ratio':>6} {'lin. defaults s':>15} {'ratio':>6}"
    print(f"{head} {'before s':>9} {'before ratio':>12}")
    for r in rows:
        before = f"{r['ipopt_before_s']:9.3f} {r['ratio_before_newton']:12.1f}" if "ipopt_before_s" in r else ""
        times = f"{r['newton_s']:9.3f} {r['ipopt_s']:9.3f} {r['ratio_ipopt_newton']:6.2f}"
        times += f" {r['ipopt_linear_defaults_s']:15.3f} {r['ratio_linear_defaults_newton']:6.2f}"
        print(f"{r['n_elements']:6d} {r['path']:>12} {times} {before}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
