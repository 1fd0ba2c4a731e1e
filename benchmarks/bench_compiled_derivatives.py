"""How a compiled gradient kernel gets its derivatives: the options measured against each other.

    python benchmarks/bench_compiled_derivatives.py [--elements cable ne] [--opt -O1] [--repeats 5]
                                                    [--out benchmarks/results]

A Function loaded from a library (``ca.external``) has the derivatives the library ships, and none else.
For the element gradient kernel ``gU`` (``(u, geom, mat) -> (U, grad)``) this compares
  library   ``gU`` alone in its library (no derivatives: what the compiled path shipped before);
  fwd_adj   ``gU`` with ``fwd1_gU`` and ``adj1_gU`` generated into the same library (first order only: their own
            derivatives are not there);
  jac       ``gU`` with ``jac_gU`` (all blocks of its Jacobian) in the library (first order only);
  wrapper   ``gU`` alone, loaded, mapped and wrapped by :func:`ancf_casadi.kernels.compiled.mapped_with_derivatives`
            (what a compiled model uses): the interpreted kernel's Jacobian declared as the wrapper's (all
            orders; no extra compile; the Jacobian's SX graph built once per process).
Measured: compile seconds (fresh cache folder each, the run's flags), the wrapper's build seconds (first
build of the interpreted Jacobian in this process), and per call at 1000 mapped elements: the gradient
(the hot path: must not pay for the wrapper) and its Jacobian with respect to the displacements.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import interleaved, law_of, per_call

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompileOptions, compile_functions, mapped_with_derivatives
from ancf_casadi.kernels.kernel import element_kernel

GEOM, MAT = np.array([0.1, 0.01, 0.01]), np.array([2e11, 0.3, 1.0])
N_MAPPED = 1000


def _mapped(gm: ca.Function, n: int, rows: int) -> tuple[ca.Function, ca.Function | None]:
    """The gradient of the mapped kernel ``gm``, and its Jacobian w.r.t. the displacements (None: not there)."""
    u, mat = ca.MX.sym("u", rows * n), ca.MX.sym("mat", 3)
    grad = ca.vec(gm(ca.reshape(u, rows, n), ca.DM(GEOM), mat)[1])
    value = ca.Function("value", [u, mat], [grad])
    try:
        jac = ca.Function("jacobian", [u, mat], [ca.jacobian(grad, u)])
    except RuntimeError:
        jac = None
    return value, jac


def _second_order(gm: ca.Function, rows: int) -> bool:
    u = ca.MX.sym("u", rows * 2)
    try:
        ca.hessian(ca.sumsqr(gm(ca.reshape(u, rows, 2), ca.DM(GEOM), ca.DM(MAT))[1]), u)
    except RuntimeError:
        return False
    return True


def bench(element: str, flags: tuple[str, ...], repeats: int) -> dict:
    kernel = element_kernel(ac.get_element(element), law_of(element))
    g = kernel.gradient
    t0 = time.perf_counter()
    g.jacobian()  # what the wrapper builds (once per process: casadi keeps it with the kernel)
    row: dict = {"element": element, "flags": list(flags), "wrapper_build_s": time.perf_counter() - t0}
    variants = {"library": [g], "fwd_adj": [g, g.forward(1), g.reverse(1)], "jac": [g, g.jacobian()]}
    row["compile_s"], row["loaded"] = {}, {}
    loaded = {}
    for name, fs in variants.items():
        with tempfile.TemporaryDirectory() as cache:
            t0 = time.perf_counter()
            parts = compile_functions(fs, CompileOptions(flags=flags, cache_dir=cache))
            row["compile_s"][name] = time.perf_counter() - t0
            loaded[name] = parts[0].function  # the library stays loaded after its file is gone
            row["loaded"][name] = parts[0].path
    row["compile_s"]["wrapper"] = row["compile_s"]["library"]
    t0 = time.perf_counter()
    wrapped = mapped_with_derivatives(loaded["library"], g, N_MAPPED)
    row["wrapper_map_build_s"] = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    rows = g.size1_in(0)
    u = 1e-3 * rng.standard_normal(rows * N_MAPPED)
    calls = {k: _mapped(f.map(N_MAPPED), N_MAPPED, rows) for k, f in [("interpreted", g), *loaded.items()]}
    calls["wrapper"] = _mapped(wrapped, N_MAPPED, rows)
    row["first_order"] = {k: jac is not None for k, (_, jac) in calls.items()}
    small = {k: f.map(2) for k, f in [("interpreted", g), *loaded.items()]}
    small["wrapper"] = mapped_with_derivatives(loaded["library"], g, 2)
    row["second_order"] = {k: _second_order(f, rows) for k, f in small.items()}
    row["value_s"] = interleaved({k: (lambda v=v: per_call(lambda: v(u, MAT))) for k, (v, _) in calls.items()}, repeats)
    row["jacobian_s"] = interleaved(
        {k: (lambda j=j: per_call(lambda: j(u, MAT))) for k, (_, j) in calls.items() if j is not None}, repeats
    )
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--elements", nargs="+", default=["cable", "ne"])
    ap.add_argument("--opt", default="-O1")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = ap.parse_args()
    rows = [bench(e, (args.opt,), args.repeats) for e in args.elements]
    for r in rows:
        print(json.dumps(r, indent=1))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "compiled_derivatives.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
