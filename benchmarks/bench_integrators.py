"""Integrators benchmark: the paper's pendulum (Table 7 beam: L = 1, 0.1 x 0.01 section, pinned, gravity),
1 s at dt = 1e-3 with generalized-alpha (rho_inf = 0.8), for ``cable`` and ``ne`` with 10 elements.

    python benchmarks/bench_integrators.py [--repeat 3] [--baseline REV] [--out ancf-out/benchmarks]

Each variant runs ``--repeat`` times, interleaved with the others; the table gives medians of the time to
integrate (build of the step Functions apart), the Newton iterations and the time per iteration.
``--baseline REV`` adds the dynamics module of git revision REV (single-file ``solvers/dynamics.py``
layout, loaded from ``git show`` into this process), so before and after run side by side in one process;
it needs the model Functions of that revision's signature.  The tip of every variant is compared with
the first one's (``tip_diff_m``).  Variants: ``baseline`` (optional), ``newton`` (full Newton, the
default), ``modified`` (modified Newton, ``simulate(..., modified_newton=True)``), and with ``--compiled``
``compiled`` / ``compiled_mod`` (the whole step compiled, ``Model(compiled=...)``; compile time in the build).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _common import compiled  # noqa: E402

from ancf_casadi.kernels.compiled import CompileOptions
from ancf_casadi.solvers import dynamics
from ancf_casadi_studies import pendulum  # noqa: E402


def baseline_module(rev: str):
    """The single-file dynamics module of git revision ``rev``, imported inside ``ancf_casadi.solvers``."""
    src = subprocess.check_output(["git", "show", f"{rev}:ancf_casadi/solvers/dynamics.py"], cwd=ROOT, text=True)
    spec = importlib.util.spec_from_loader("ancf_casadi.solvers._dynamics_baseline", loader=None)
    mod = importlib.util.module_from_spec(spec)
    mod.__package__ = "ancf_casadi.solvers"
    sys.modules[spec.name] = mod
    exec(compile(src, f"{rev}:dynamics.py", "exec"), mod.__dict__)
    return mod


def variants(baseline, options: CompileOptions | None = None) -> dict:
    """name -> (build(model, integrator) -> system, run(model, integrator, system) -> trajectory); with
    ``options`` also the compiled step (``Model(compiled=options)``), full and modified Newton."""
    out = {}
    if baseline is not None:
        out["baseline"] = (
            lambda m, integ: baseline._System(m, None),
            lambda m, integ, s: baseline.simulate(m, baseline.GeneralizedAlpha(0.8), t_end=1.0, dt=1e-3, system=s),
        )
    out["newton"] = (
        lambda m, integ: dynamics.System(m, integ),
        lambda m, integ, s: dynamics.simulate(m, integ, t_end=1.0, dt=1e-3, system=s),
    )
    out["modified"] = (
        lambda m, integ: dynamics.System(m, integ),
        lambda m, integ, s: dynamics.simulate(m, integ, t_end=1.0, dt=1e-3, system=s, modified_newton=True),
    )
    if options is not None:
        for name, modified in (("compiled", False), ("compiled_mod", True)):
            out[name] = (
                lambda m, integ: dynamics.System(compiled(m, options), integ),
                lambda m, integ, s, mod=modified: dynamics.simulate(
                    s.model, integ, t_end=1.0, dt=1e-3, system=s, modified_newton=mod, time_loop="per_step"
                ),
            )
    return out


def run(repeat: int, baseline, options: CompileOptions | None = None) -> list[dict]:
    rows = []
    integ = dynamics.GeneralizedAlpha(0.8)
    for element in ("cable", "ne"):
        found, systems, models = {}, {}, {}
        for name, (build, _) in variants(baseline, options).items():
            models[name] = model = pendulum.build(element, 10)  # its own: the model caches its Functions
            t0 = time.perf_counter()
            systems[name] = build(model, integ)
            found[name] = {"build_s": time.perf_counter() - t0, "wall_s": []}
        for _ in range(repeat):  # interleaved
            for name, (_, go) in variants(baseline, options).items():
                tr = go(models[name], integ, systems[name])
                found[name]["wall_s"].append(tr.wall_s)
                found[name]["iterations"] = tr.newton_iterations
                found[name]["jacobians"] = getattr(tr, "jacobians", 0)
                found[name]["tip"] = tr.point_history()[-1]
                found[name]["status"] = tr.status.value
        first = next(iter(found.values()))["tip"]
        for name, r in found.items():
            wall = statistics.median(r["wall_s"])
            row = {
                "element": element,
                "n_elements": 10,
                "n_unknowns": models[name].n_free,
                "variant": name,
                "build_s": r["build_s"],
                "wall_s": wall,
                "wall_s_all": r["wall_s"],
                "newton_iterations": r["iterations"],
                "jacobians": r["jacobians"],
                "us_per_iteration": 1e6 * wall / r["iterations"],
                "tip_diff_m": float(np.linalg.norm(r["tip"] - first)),
                "status": r["status"],
            }
            rows.append(row)
            print(
                f"{element:6} {name:9} build {row['build_s']:6.3f} s  1 s of motion {wall:7.3f} s  "
                f"{row['newton_iterations']:5d} iterations  {row['us_per_iteration']:7.1f} us each  "
                f"tip diff {row['tip_diff_m']:.1e} m",
                flush=True,
            )
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--baseline", default=None, help="git revision of the single-file dynamics module")
    p.add_argument("--compiled", action="store_true", help="add the compiled step (full and modified Newton)")
    p.add_argument("--opt", default="2", help="the -O level of the compiled step")
    p.add_argument("--cache-dir", default=None)
    p.add_argument("--out", type=Path, default=Path("ancf-out") / "benchmarks")
    args = p.parse_args(argv)
    baseline = baseline_module(args.baseline) if args.baseline else None
    options = CompileOptions(flags=(f"-O{args.opt}",), cache_dir=args.cache_dir) if args.compiled else None
    rows = run(args.repeat, baseline, options)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "integrators.json"
    path.write_text(json.dumps(rows, indent=2))
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
