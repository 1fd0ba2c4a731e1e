"""Pre-integrated element kernels (:mod:`ancf_casadi.kernels.preintegration`) against the Gauss-point kernels.

    python benchmarks/bench_preintegration.py kernels [--elements ne patsh omsh shen] [--flags=-O1,-O2]
    python benchmarks/bench_preintegration.py studies [--studies table2 table3 table5] [--repeats 1]

``kernels``: per element, SX instruction counts and seconds per call (through the buffer interface) of the
energy, gradient and Hessian of one element, interpreted and compiled at each optimisation level, with the
compile time of each library (0 and ``cached`` on a cache hit; ``--cache-dir`` for a cold cache), and the
largest relative difference of the two kernels.  Candidates are interleaved within each repetition, medians.
A Gauss-point Function with more than ``--max-compile-instructions`` SX instructions is not compiled (the
``shen`` Hessian, 837507 instructions, did not compile at -O1 within 10 minutes).

``studies``: the CPU time (user + system, all threads) of ``ancf-casadi study NAME`` with every model's
kernels chosen under each ``--modes`` (default ``gauss`` and ``auto``, the library's default: ``shen``'s
tangent pre-integrated), each in a fresh process, the modes alternating; ``--elements shen`` runs only that
element's models of the table (``--modes gauss preintegrated auto`` compares the three for it).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import interleaved, law_of, per_call

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompileOptions, FastCall, compile_function, compile_functions
from ancf_casadi.kernels.kernel import Kernel, element_kernel
from ancf_casadi.kernels.preintegration import preintegrated_kernel

GEOM = np.array([0.1, 0.01, 0.01])
MAT = np.array([2e11, 0.3, ac.paper_shear_factor(0.3)])
PARTS = ("energy", "gradient", "hessian")
RESULTS = Path(__file__).resolve().parent / "results"


def _compile(kernel: Kernel, flags: str, cache_dir: str | None, max_instr: int) -> dict:
    """Each Function of ``kernel`` compiled as :func:`ancf_casadi.kernels.compiled.compile_kernel` does (the energy
    with its reverse derivative), so that the libraries are the ones the models load."""
    opts = CompileOptions(flags=(flags,), cache_dir=cache_dir)
    out = {}
    for part in PARTS:
        f = getattr(kernel, part)
        if f.n_instructions() > max_instr:
            out[part] = {"function": None, "compile_s": None, "cached": False, "skipped": True}
            continue
        c = compile_functions([f, f.reverse(1)], opts)[0] if part == "energy" else compile_function(f, opts)
        out[part] = {"function": c.function if c.compiled else None, "compile_s": c.compile_s, "cached": c.cache_hit}
        print(f"  {f.name()} {flags}: {'cache hit' if c.cache_hit else f'{c.compile_s:.1f} s'} ({c.path})", flush=True)
    return out


def _rel_diff(a: ca.Function, b: ca.Function, u) -> float:
    x = np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in a.call([u, GEOM, MAT])])
    y = np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in b.call([u, GEOM, MAT])])
    return float(np.max(np.abs(x - y)) / np.max(np.abs(x)))


def run_kernels(element_name: str, flags: list[str], repeats: int, cache_dir: str | None, max_instr: int) -> dict:
    el, law = ac.get_element(element_name), law_of(element_name)
    t0 = time.process_time()
    gauss = element_kernel(el, law)
    build_gauss = time.process_time() - t0
    t0 = time.process_time()
    pre = preintegrated_kernel(el, law)
    build_pre = time.process_time() - t0
    rng = np.random.default_rng(0)
    u = 1e-2 * rng.standard_normal(el.n_dofs)
    row: dict = {
        "element": element_name,
        "gauss_points": int(np.prod(el.quadrature)),
        "build_cpu_s": {"gauss": build_gauss, "pre": build_pre},
        "instructions": {
            kind: {part: getattr(kern, part).n_instructions() for part in PARTS}
            for kind, kern in (("gauss", gauss), ("pre", pre))
        },
        "rel_diff": {part: _rel_diff(getattr(gauss, part), getattr(pre, part), u) for part in PARTS},
        "compile": {},
        "per_call_s": {},
    }
    funcs: dict[str, object] = {}
    for kind, kern in (("gauss", gauss), ("pre", pre)):
        for part in PARTS:
            funcs[f"{part}/{kind}/interpreted"] = getattr(kern, part)
        for fl in flags:
            comp = _compile(kern, fl, cache_dir, max_instr)
            row["compile"][f"{kind}{fl}"] = {
                part: {k: v for k, v in c.items() if k != "function"} for part, c in comp.items()
            }
            for part, c in comp.items():
                if c["function"] is not None:
                    funcs[f"{part}/{kind}/{fl}"] = c["function"]
    cands = {}
    for key, f in funcs.items():
        fc = FastCall(f)  # type: ignore[arg-type]
        cands[key] = lambda c=fc: per_call(lambda: c(u, GEOM, MAT))
    row["per_call_s"] = interleaved(cands, repeats)
    t = row["per_call_s"]
    for part in PARTS:
        line = [f"{element_name} {part:8}"]
        for path in ["interpreted", *flags]:
            g, p = t.get(f"{part}/gauss/{path}"), t.get(f"{part}/pre/{path}")
            gs = f"{1e6 * g:8.1f}" if g else "       -"
            ps = f"{1e6 * p:8.1f}" if p else "       -"
            ratio = f"{g / p:5.2f}x" if g and p else "    -"
            line.append(f"{path}: Gauss {gs} pre {ps} us ({ratio})")
        print("  ".join(line), flush=True)
    return row


# the study with every model's kernels chosen under one integration mode (auto: the library's default)
_STUDY = """
import sys
import ancf_casadi.assembly.functions as asm
import ancf_casadi.kernels.preintegration as pi
mode, name, out, elements = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
asm.select_kernel = lambda *a, integration=None, **k: pi.select_kernel(*a, integration=mode, **k)
# the tables build each element's kernel up front (its build time reported apart): build the one that runs
import ancf_casadi as ac
ac.element_kernel = lambda *a, **k: pi.select_kernel(*a, integration=mode, **k)
if elements:  # one table's models of these elements only
    from ancf_casadi_studies import static_tables
    case = {"table2": "slender_force", "table3": "slender_moment", "table5": "thick_force"}[name]
    static_tables.run_table(case, elements=tuple(elements), progress=False)
    raise SystemExit(0)
from ancf_casadi.app.cli import main
raise SystemExit(main(["study", name, "--out", out]))
"""


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_study(name: str, mode: str, elements: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as out:
        c0, w0 = _child_cpu(), time.perf_counter()
        cmd = [sys.executable, "-c", _STUDY, mode, name, os.path.join(out, "o"), *elements]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        cpu, wall = _child_cpu() - c0, time.perf_counter() - w0
    return {
        "study": name,
        "elements": elements or "all",
        "mode": mode,
        "cpu_s": cpu,
        "wall_s": wall,
        "exit": proc.returncode,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="what", required=True)
    k = sub.add_parser("kernels")
    k.add_argument("--elements", nargs="+", default=["ne", "patsh", "omsh", "shen"])
    k.add_argument("--flags", default="-O1,-O2", help="comma-separated optimisation levels ('' for none)")
    k.add_argument("--repeats", type=int, default=5)
    k.add_argument("--cache-dir", default=None, help="compile into this cache (default: the shared one)")
    k.add_argument("--max-compile-instructions", type=int, default=300000)
    s = sub.add_parser("studies")
    s.add_argument("--studies", nargs="+", default=["table2", "table3", "table5"])
    s.add_argument("--repeats", type=int, default=1)
    s.add_argument("--elements", nargs="*", default=[], help="only these elements' models of the table")
    s.add_argument("--modes", nargs="+", default=["gauss", "auto"])
    args = p.parse_args(argv)
    RESULTS.mkdir(parents=True, exist_ok=True)
    if args.what == "kernels":
        for name in args.elements:
            flags = [f for f in args.flags.split(",") if f]
            row = run_kernels(name, flags, args.repeats, args.cache_dir, args.max_compile_instructions)
            path = RESULTS / f"preintegration_{name}.json"
            path.write_text(json.dumps(row, indent=2))
            print(path)
        return 0
    rows = []
    for _ in range(args.repeats):
        for name in args.studies:
            for mode in args.modes:
                rows.append(run_study(name, mode, args.elements))
                r = rows[-1]
                print(f"{name} {mode:6}: CPU {r['cpu_s']:6.1f} s  wall {r['wall_s']:6.1f} s  exit {r['exit']}")
    path = RESULTS / f"preintegration_studies{'_' + '_'.join(args.elements) if args.elements else ''}.json"
    path.write_text(json.dumps(rows, indent=2))
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
