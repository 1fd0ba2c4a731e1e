"""Where the time of a compiled dynamic step goes: Python loop, casadi calls, linear solve.

    python benchmarks/profile_step.py [--scenes cable:10 cable:40 ne:10] [--opt 2] [--cache-dir DIR]

The pendulum (paper Table 7), 1 s at dt = 1e-3, generalized-alpha, full Newton, with the whole step compiled
(``Model(compiled=...)``).  Each casadi call of the run is timed through a timer around the buffer trigger of
the system's Functions (the step Function and the force Function; the instances only, nothing in the
library changes); the rest of the wall time is the Python time loop.  The linear solve inside the step is
timed apart: the step's own linear solve (``ca.solve(J, r, linsol)``: casadi's LDL^T for a conservative
model, QR otherwise, on the step's Jacobian sparsity) compiled alone,
called on the Jacobian of the step's first state.  Medians of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import compiled, per_call

from ancf_casadi.kernels.compiled import CompileOptions, FastCall, compile_function
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from ancf_casadi_studies import pendulum


class Timed:
    """Wraps a buffer trigger: calls it and adds up the time spent."""

    def __init__(self, trigger):
        self.trigger, self.seconds, self.calls = trigger, 0.0, 0

    def __call__(self):
        t0 = time.perf_counter()
        self.trigger()
        self.seconds += time.perf_counter() - t0
        self.calls += 1


def linear_solve_s(system: System, options: CompileOptions) -> float:
    """Seconds per call of the step's linear solve alone, compiled, on the step's Jacobian sparsity."""
    fns = system.stepper.functions
    jac = fns.jacobian_function
    args = [np.zeros(jac.nnz_in(i)) for i in range(jac.n_in())]
    args[0] = 1e-3 * np.random.default_rng(0).standard_normal(system.n)
    args[5][:], args[6][:], args[10][:] = 1e-3, GeneralizedAlpha(0.8).coefficients(), system.mat
    J = np.array(FastCall(jac)(*args)[0]).reshape(system.n, system.n, order="F")
    sp = ca.sparsify(ca.DM(J)).sparsity()  # the numerical nonzeros (a subset of the structural ones)
    Js, r = ca.MX.sym("J", sp), ca.MX.sym("r", system.n)
    linsol = "ldl" if system.model.conservative else "qr"  # as AlphaStepper chooses
    solve = compile_function(ca.Function(f"{linsol}_solve", [Js, r], [ca.solve(Js, r, linsol)]), options)
    call = FastCall(solve.function)
    rows, cols = sp.get_triplet()  # in the order of the nonzeros
    nz = J[np.array(rows), np.array(cols)]
    rhs = np.ones(system.n)
    return per_call(lambda: call(nz, rhs), 0.3)


def profile(element: str, n: int, options: CompileOptions, repeats: int) -> dict:
    model = compiled(pendulum.build(element, n), options)
    integ = GeneralizedAlpha(0.8)
    system = System(model, integ)
    step_fn, force_fn = system.stepper.functions.full, system._force
    rows = []
    for _ in range(repeats):
        step_t, force_t = Timed(step_fn._eval), Timed(force_fn._eval)
        step_fn._eval, force_fn._eval = step_t, force_t
        try:
            tr = simulate(model, integ, t_end=1.0, dt=1e-3, store_every=1000, system=system, time_loop="per_step")
        finally:
            step_fn._eval, force_fn._eval = step_t.trigger, force_t.trigger
        rows.append((tr.wall_s, step_t.seconds, force_t.seconds, tr.steps, tr.newton_iterations))
    wall, step_s, force_s, steps, iters = (statistics.median(c) for c in zip(*rows, strict=True))
    solve = linear_solve_s(system, options)
    out = {
        "element": element,
        "n_elements": n,
        "path": system.step_path,
        "wall_s": wall,
        "steps": steps,
        "iterations": iters,
        "step_calls_s": step_s,
        "force_calls_s": force_s,
        "python_s": wall - step_s - force_s,
        "linear_solve_per_call_s": solve,
        "linear_solve_s": solve * iters,
    }
    us = 1e6
    print(
        f"{element} {n}: {1e3 * wall:.0f} ms for {steps:.0f} steps, {iters:.0f} iterations: step calls "
        f"{us * step_s / iters:.1f} us each ({step_s / wall:.0%}; of it the linear solve {us * solve:.1f} us, "
        f"{solve * iters / wall:.0%}), force {us * force_s / steps:.1f} us per step ({force_s / wall:.0%}), "
        f"Python {us * out['python_s'] / steps:.1f} us per step ({out['python_s'] / wall:.0%})",
        flush=True,
    )
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--scenes", nargs="+", default=["cable:10", "cable:40", "ne:10"], help="element:n")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--opt", default="2", help="the -O level of the compiled step")
    p.add_argument("--cache-dir", default=None)
    p.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results" / "profile_step.json")
    args = p.parse_args(argv)
    options = CompileOptions(flags=(f"-O{args.opt}",), cache_dir=args.cache_dir)
    rows = [profile(e, int(k), options, args.repeats) for e, k in (s.split(":") for s in args.scenes)]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=2))
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
