"""Dynamics scaling, ours against Exudyn: the cable pendulum (paper Table 7 beam) from 10 to 10^3 elements.

    pip install -e ".[bench]"   # exudyn; without it the Exudyn column is skipped
    python benchmarks/bench_dyn_scaling.py [--sizes 10 30 100 300 1000] [--t-end 0.1] [--repeats 5] [--readme]

Pinned, released horizontal under gravity, generalized-alpha rho_inf = 0.8, dt = 1e-3 over ``--t-end``.
Ours: ``simulate`` on the compiled model (its default path there: 50 steps per compiled call, full Newton
with the Jacobian of each step kept through the step); Exudyn: ANCFCable2D with its default (modified)
Newton and its sparse solver (the dense one is cubic in the size).  Solves interleaved, medians; build and
compile reported apart.  Accuracy: the tip at ``t_end`` of ours and Exudyn's against each other.  The fitted
exponent k of t ~ n^k over the sizes is in the JSON (benchmarks/results/dyn_scaling.json) and the table
between the markers in benchmarks/README.md (with --readme).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
from _common import compiled, per_call
from _exudyn_scenes import PL, ExudynPendulum, exu

from ancf_casadi.kernels.compiled import CompileOptions
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from ancf_casadi.solvers.dynamics.chunked import CHUNK_STEPS
from ancf_casadi_studies import pendulum

warnings.filterwarnings("ignore", category=DeprecationWarning)
HERE = Path(__file__).resolve().parent
DT = 1e-3


class Ours:
    def __init__(self, n: int, options: CompileOptions, t_end: float, halvings: int = 0, dt: float = DT):
        t0 = time.perf_counter()
        self.t_end, self.halvings, self.dt = t_end, halvings, dt
        self.model = compiled(pendulum.build("cable", n), options)
        self.integrator = GeneralizedAlpha(0.8)
        self.system = System(self.model, self.integrator)
        self.compile_s = self.system.compile_s + self.system.chunk(CHUNK_STEPS, 25).compile_s
        self.build_s = time.perf_counter() - t0 - self.compile_s
        self.traj = None

    def solve(self) -> None:
        self.traj = simulate(
            self.model,
            self.integrator,
            t_end=self.t_end,
            dt=self.dt,
            store_every=10**9,
            system=self.system,
            halvings=self.halvings,
        )

    def report(self) -> dict:
        tr = self.traj
        tip = self.model.point(tr.q(len(tr.t) - 1), PL)[0]
        out = {"tip": [float(v) for v in tip[:2]], "status": tr.status.value, "loop": tr.time_loop}
        out["iterations_per_step"] = tr.newton_iterations / max(tr.steps, 1)
        return out | {"t_reached": float(tr.t[-1]), "split_steps": tr.rejected, "step_path": tr.step_path}


class Theirs(ExudynPendulum):
    def __init__(self, n: int, t_end: float):
        super().__init__("cable", n)
        self.settings.linearSolverType = exu.LinearSolverType.EigenSparse
        self.settings.timeIntegration.endTime = t_end
        self.settings.timeIntegration.numberOfSteps = round(t_end / DT)
        self.path = f"Exudyn {exu.__version__} (EigenSparse)"
        self.compile_s = 0.0

    def report(self) -> dict:
        it = self.mbs.sys["dynamicSolver"].it  # the statistics of the last solve (SolveDynamic stores its solver)
        steps = max(it.currentStepIndex - 1, 1)
        out = super().report() | {"iterations_per_step": it.newtonStepsCount / steps}
        return out | {"jacobians": it.newtonJacobiCount, "rejected": it.rejectedModifiedNewtonSteps}


def parts(n: int, options: CompileOptions) -> dict:
    """Microseconds per call of what a chunk's Newton iteration is made of, each compiled alone (-O level of
    ``options``) and called through buffers at a state of the run: the step residual, the step Jacobian (on
    its symmetric sparsity), the factorisation the chunk uses for that size and one solve with it."""
    from ancf_casadi.kernels.compiled import FastCall, compile_function
    from ancf_casadi.solvers.dynamics.alpha import step_graph
    from ancf_casadi.solvers.dynamics.chunk_graph import _factor_functions

    model = compiled(pendulum.build("cable", n), options)
    system = System(model, GeneralizedAlpha(0.8))
    inputs, _, res, jac = step_graph(system)
    sp = jac.sparsity() + jac.sparsity().T
    factor, solve, n_factor = _factor_functions(sp)
    fns = [
        ca.Function("dyn_parts_residual", inputs, [res]),
        ca.Function("dyn_parts_jacobian", inputs, [ca.project(jac, sp)]),
        factor,
        solve,
    ]
    calls = [FastCall(compile_function(f, options).function) for f in fns]
    state = system.stepper.initial(0.0, np.zeros(system.n), np.zeros(system.n))
    up, _, ap = system.support(DT)
    coef = GeneralizedAlpha(0.8).coefficients()
    args = [state.x + DT**2 * state.a, state.x, state.v, state.a, state.f, DT, coef, up, ap, ap, system.mat, DT, []]
    J = calls[1](*args)[0].copy()
    F = calls[2](J)[0].copy()
    rhs = calls[0](*args)[0].copy()
    runs = {"residual": lambda: calls[0](*args), "jacobian": lambda: calls[1](*args)}
    runs |= {"factor": lambda: calls[2](J), "solve": lambda: calls[3](F, rhs)}
    # the chunk's own calls in the same process, taking turns with the parts (the load changes by the minute)
    fn = system.chunk(CHUNK_STEPS, 25).numeric
    trigger, spent = fn._eval, [0.0]

    def timed() -> None:
        t0 = time.perf_counter()
        trigger()
        spent[0] += time.perf_counter() - t0

    fn._eval = timed
    samples: dict[str, list[float]] = {k: [] for k in [*runs, "chunk_per_step"]}
    per_step = 0.0
    for _ in range(5):
        for k, f in runs.items():
            samples[k].append(1e6 * per_call(f, 0.1))
        spent[0] = 0.0
        tr = simulate(model, system.integrator, t_end=0.1, dt=DT, store_every=10**9, system=system)
        samples["chunk_per_step"].append(1e6 * spent[0] / tr.steps)
        per_step = tr.newton_iterations / tr.steps
    fn._eval = trigger
    out = {k: float(np.median(v)) for k, v in samples.items()}
    out["parts_per_step"] = out["jacobian"] + out["factor"] + per_step * (out["residual"] + out["solve"])
    return {"unknowns": system.n, "factor_size": n_factor, "iterations_per_step": per_step, "us": out}


def fit(ns, ts) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def exponents(rows: list[dict], n_min: int) -> dict[str, float]:
    """The fitted k of t ~ n^k over the sizes from ``n_min`` on, for each side measured at all of them."""
    rs = [r for r in rows if r["n_elements"] >= n_min and r["ours"]["status"] == "converged"]
    if len(rs) < 2:
        return {}
    return {
        k: fit([r["n_elements"] for r in rs], [r[k]["solve_s"] for r in rs])
        for k in ("ours", "exudyn")
        if all(k in r for r in rs)
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 30, 100, 300, 1000])
    p.add_argument("--t-end", type=float, default=0.1)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--opt", default="2", help="the -O level of the compiled path")
    p.add_argument("--cache-dir", default=None)
    p.add_argument("--readme", action="store_true")
    p.add_argument("--halvings", type=int, default=0, help="split a failed step at most this many times (ours)")
    p.add_argument("--out", type=Path, default=HERE / "results" / "dyn_scaling.json")
    p.add_argument("--parts", action="store_true", help="only time the parts of a Newton iteration per size")
    args = p.parse_args(argv)
    options = CompileOptions(flags=(f"-O{args.opt}",), cache_dir=args.cache_dir)
    if args.parts:
        got = {n: parts(n, options) for n in args.sizes}
        for n, g in got.items():
            print(n, json.dumps(g), flush=True)
        path = args.out.with_name("dyn_scaling_parts.json")
        path.write_text(json.dumps({"flags": f"-O{args.opt}", "sizes": got}, indent=2))
        return 0
    rows = []
    for n in args.sizes:
        makers = {"ours": lambda n=n: Ours(n, options, args.t_end, args.halvings)}
        if exu is not None:
            makers["exudyn"] = lambda n=n: Theirs(n, args.t_end)
        built = {k: make() for k, make in makers.items()}
        samples: dict[str, list[float]] = {k: [] for k in built}
        for _ in range(args.repeats):
            for k, obj in built.items():
                t0 = time.perf_counter()
                obj.solve()
                samples[k].append(time.perf_counter() - t0)
        row = {"n_elements": n}
        for k, obj in built.items():
            row[k] = {"solve_s": float(np.median(samples[k])), "build_s": obj.build_s, "compile_s": obj.compile_s}
            row[k].update(obj.report())
        half = Ours(n, options, args.t_end, args.halvings, DT / 2)  # our own reference: the step halved
        half.solve()
        a, b = row["ours"]["tip"], half.report()["tip"]
        row["tip_vs_half_step_m"] = float(math.hypot(a[0] - b[0], a[1] - b[1]))
        if "exudyn" in row:
            a, b = row["ours"]["tip"], row["exudyn"]["tip"]
            row["tip_difference_m"] = float(math.hypot(a[0] - b[0], a[1] - b[1]))
            row["ratio"] = row["ours"]["solve_s"] / row["exudyn"]["solve_s"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    result = {
        "machine": f"{platform.node()} {platform.processor() or platform.machine()}",
        "casadi": ca.CasadiMeta.version(),
        "exudyn": exu.__version__ if exu else None,
        "t_end": args.t_end,
        "dt": DT,
        "repeats": args.repeats,
        "halvings": args.halvings,
        "flags": f"-O{args.opt}",
        "rows": rows,
        "exponent": exponents(rows, 0),
        "exponent_from_100": exponents(rows, 100),
    }
    print("fitted exponent t ~ n^k:", result["exponent"])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    if args.readme:
        write_readme(result)
    return 0


def table(result: dict) -> str:
    lines = [
        f"Cable pendulum, generalized-alpha, dt = {result['dt']:g}, {result['t_end']:g} s "
        f"({result['flags']}, medians of {result['repeats']}, interleaved):",
        "",
        "| elements | ours (s) | Exudyn (s) | ratio | Newton iterations per step: ours / Exudyn (its Jacobians) "
        "| compile (s) | tip ours - Exudyn (m) | tip ours, dt - dt/2 (m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        o, ex = r["ours"], r.get("exudyn")
        it = f"{o['iterations_per_step']:.2f}"
        fail = "" if o["status"] == "converged" else f" ({o['status']} at t = {o['t_reached']:g})"
        if ex:
            it += f" / {ex['iterations_per_step']:.2f} ({ex['jacobians']})"
            lines.append(
                f"| {r['n_elements']} | {o['solve_s']:.4g}{fail} | {ex['solve_s']:.4g} | {r['ratio']:.2f} | {it} | "
                f"{o['compile_s']:.1f} | {r['tip_difference_m']:.1e} | {r['tip_vs_half_step_m']:.1e} |"
            )
        else:
            lines.append(
                f"| {r['n_elements']} | {o['solve_s']:.4g}{fail} | - | - | {it} | {o['compile_s']:.1f} | - | "
                f"{r['tip_vs_half_step_m']:.1e} |"
            )
    lines.append("")
    for key, what in (("exponent", "all sizes"), ("exponent_from_100", "100 elements on")):
        if result.get(key):
            lines.append(
                f"Fitted exponent t ~ n^k ({what}): " + ", ".join(f"{k} {v:.2f}" for k, v in result[key].items())
            )
            lines.append("")
    return "\n".join(lines).rstrip()


def write_readme(result: dict) -> None:
    path = HERE / "README.md"
    text = path.read_text()
    start, end = "<!-- dyn-scaling:start -->", "<!-- dyn-scaling:end -->"
    if start not in text:
        cmd = "`python benchmarks/bench_dyn_scaling.py --readme`"
        text += f"\n## Dynamics scaling against Exudyn\n\n{cmd}\n\n{start}\n{end}\n"
    head, rest = text.split(start)
    _, tail = rest.split(end)
    path.write_text(head + start + "\n" + table(result) + "\n" + end + tail)


if __name__ == "__main__":
    raise SystemExit(main())
