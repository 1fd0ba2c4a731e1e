"""Dynamics benchmark: build apart from integration, and the per-step Python overhead.

    python benchmarks/bench_dynamics.py [--out ancf-out/benchmarks]

For the paper's pendulum (10 elements, dt = 1e-3, 1 s) with NE, Om–Sh and the cubic cable:
  build_s     building the step Functions (graphs, once per model)
  wall_s      integrating 1 s (1000 steps)
  call_s      the same number of Newton iterations spent inside the compiled step Function alone
  overhead    wall_s / call_s - 1: what the Python driver adds
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from ancf_casadi_studies import pendulum  # noqa: E402


def run() -> list[dict]:
    rows = []
    for element in ("omsh", "ne", "cable"):
        model = pendulum.build(element, 10)
        t0 = time.perf_counter()
        integ = GeneralizedAlpha(0.8)
        system = System(model, integ)
        build_s = time.perf_counter() - t0
        tr = simulate(model, integ, t_end=1.0, dt=1e-3, system=system)
        n = model.n_free
        args = (
            np.zeros(n),
            np.zeros(n),
            np.zeros(n),
            np.zeros(n),
            1e-3,
            integ.coefficients(),
            [],
            [],
            [],
            model.mat,
            0.0,
            [],
        )
        t0 = time.perf_counter()
        for _ in range(tr.newton_iterations):
            system.stepper.function(np.zeros(n), *args)
        call_s = time.perf_counter() - t0
        rows.append(
            {
                "element": element,
                "n_unknowns": n,
                "build_s": build_s,
                "wall_s": tr.wall_s,
                "newton_iterations": tr.newton_iterations,
                "call_s": call_s,
                "overhead": tr.wall_s / call_s - 1.0,
            }
        )
        print(
            f"{element:6} unknowns={n:4}  build {build_s:.3f}s  1 s of motion {tr.wall_s:.2f}s "
            f"({tr.newton_iterations} Newton iterations, {1e3 * tr.wall_s / tr.newton_iterations:.2f} ms each); "
            f"step Function alone {call_s:.2f}s; driver overhead {100 * (tr.wall_s / call_s - 1):.0f} %"
        )
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--out", type=Path, default=Path("ancf-out") / "benchmarks")
    args = p.parse_args(argv)
    rows = run()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "dynamics.json").write_text(json.dumps(rows, indent=2))
    print(args.out / "dynamics.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
