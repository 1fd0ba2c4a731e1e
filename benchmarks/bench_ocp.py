"""The slew's optimal-control problem (studies/slew.py: flexible cable beam, hub torque, 90 degrees in 1 s):
IPOPT iterations, build and solve times per mesh and number of control intervals.

    python benchmarks/bench_ocp.py [--elements 4 8 16] [--intervals 50 100 200] [--max-iter 100]
                                   [--transcription single] [--integrator alpha] [--hessian exact] [--out FILE]

Each case builds the problem (single shooting on the generalized-alpha step by default, or ``--integrator
radau``: Radau IIA; ``--transcription shooting | direct``; exact Hessian),
warm-starts it from the smooth rigid-body torque of T = 1 s and solves it once; reported: IPOPT's status
and iterations, build, warm-start and solve seconds, variables and constraints.  One JSON line per case
(appended to ``--out`` if given), so that a long sweep keeps what it measured.  Results in
benchmarks/README.md ("Optimal control").
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ancf_casadi.control import OcpOptions
from ancf_casadi.solvers.dynamics import RadauIIA
from ancf_casadi_studies import slew  # noqa: E402


def case(n_el: int, intervals: int, transcription: str, hessian: str, max_iter: int, integrator: str = "alpha") -> dict:
    model = slew.build_model(n_el)
    t0 = time.perf_counter()
    opts = OcpOptions(max_iter=max_iter, hessian=hessian)
    integ = RadauIIA() if integrator == "radau" else slew.INTEGRATOR
    ocp, _ = slew.slew_problem(model, intervals, options=opts, transcription=transcription, integrator=integ)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    u0 = 2 * math.pi * slew.THETA * slew.J_RIGID / slew.T_OPT**2 * np.sin(2 * np.pi * ocp.times() / slew.T_OPT)
    ocp.warm_start(u0[None, :])
    warm_s = time.perf_counter() - t0
    res = ocp.solve()
    return {
        "elements": n_el,
        "n_free": model.n_free,
        "intervals": intervals,
        "transcription": transcription,
        "integrator": integrator,
        "hessian": hessian,
        "status": res.status,
        "iterations": res.iterations,
        "build_s": round(build_s, 3),
        "warm_start_s": round(warm_s, 3),
        "solve_s": round(res.solve_s, 2),
        "n_variables": res.n_variables,
        "n_constraints": res.n_constraints,
        "objective": res.objective,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="+", default=[4, 8, 16])
    ap.add_argument("--intervals", type=int, nargs="+", default=[50, 100, 200])
    ap.add_argument("--transcription", default="single", choices=["single", "shooting", "direct"])
    ap.add_argument("--integrator", default="alpha", choices=["alpha", "radau"])
    ap.add_argument("--hessian", default="exact", choices=["exact", "limited-memory"])
    ap.add_argument("--max-iter", type=int, default=100)
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    for n_el in a.elements:
        for n in a.intervals:
            row = case(n_el, n, a.transcription, a.hessian, a.max_iter, a.integrator)
            line = json.dumps(row)
            print(line, flush=True)
            if a.out is not None:
                with a.out.open("a") as f:
                    f.write(line + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
