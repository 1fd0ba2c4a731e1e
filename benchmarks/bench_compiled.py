"""Compiled against interpreted evaluation: element kernels, assembled residual/tangent, one dynamic step.

    python benchmarks/bench_compiled.py [--repeats 5] [--opt-levels 0 1 2 3] [--opt 1] [--elements cable ne shen]
                                        [--parts kernels assembly step] [--out benchmarks/results]

Measures (seconds per call, medians of interleaved repetitions; compile times apart):
  kernels    energy, gradient and Hessian of one element of ``cable``, ``ne`` and ``shen``: interpreted (SX
             virtual machine) against compiled (C, loaded with ca.external); compile time per -O level for
             ``cable`` and ``ne`` (fresh cache each), ``shen`` at the first level only;
  assembly   the model's residual and tangent at 10/100/1000 elements of ``cable`` and ``ne``: interpreted,
             ``kernel``: the compiled kernel mapped over the mesh (f.map(n) of an external Function; the
             library is mesh-independent) and ``whole``: the whole mapped-and-scattered Function compiled
             (one library per mesh);
  step       one generalized-alpha Newton iteration of the pendulum (residual and increment): interpreted
             (csparse), kernel-compiled (csparse outside), and the whole step compiled with casadi's sparse
             QR (``csparse`` is not code-generatable).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import KernelOnlyAlpha, compiled, compiled_kernel_of, interleaved, law_of, per_call

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompileOptions, FastCall, compile_function, compile_kernel, path_of
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, NewtonFunctions, System
from ancf_casadi.solvers.dynamics.alpha import step_graph
from ancf_casadi_studies import pendulum

GEOM, MAT = np.array([0.1, 0.01, 0.01]), np.array([2e11, 0.3, 1.0])
N_MAPPED = 1000  # elements of the mapped kernel timing


def mapped(f: ca.Function, n: int) -> ca.Function:
    """``f(u, geom, mat)`` mapped over ``n`` columns of ``u``, geometry and material shared (as in the model)."""
    u, geom, mat = ca.MX.sym("u", f.size1_in(0), n), ca.MX.sym("geom", 3), ca.MX.sym("mat", 3)
    return ca.Function(f"{f.name()}_x{n}", [u, geom, mat], f.map(n).call([u, geom, mat]))


def bench_kernels(
    repeats: int, levels: tuple[str, ...], cache: str | None, levels_of: dict, elements: tuple[str, ...]
) -> list[dict]:
    rows = []
    rng = np.random.default_rng(0)
    for element in elements:
        el = ac.get_element(element)
        t0 = time.perf_counter()
        kernel = element_kernel(el, law_of(element))
        build_s = time.perf_counter() - t0
        u = 1e-3 * rng.standard_normal(el.n_dofs)
        for level in levels_of.get(element, levels):
            # into the cache: compile_s is the time of this run's compile, 0 when the library was there (the
            # compile-time sweep of a cold cache is benchmarks/results/compile_sweep.log)
            ck = compile_kernel(kernel, CompileOptions(flags=(level,), cache_dir=cache))
            compile_s = [p.compile_s for p in ck.parts]
            cands = {}
            um = np.tile(u[:, None], (1, N_MAPPED))
            for part in ("energy", "gradient", "hessian"):
                fi, fc = getattr(kernel, part), getattr(ck.kernel, part)
                for label, f in (("interpreted", fi), ("compiled", fc)):
                    one, many = FastCall(f), FastCall(mapped(f, N_MAPPED))
                    cands[f"{part}_{label}"] = lambda c=one, u=u: per_call(lambda: c(u, GEOM, MAT))
                    cands[f"{part}_{label}_mapped"] = lambda c=many, u=um: per_call(lambda: c(u, GEOM, MAT)) / N_MAPPED
                    cands[f"{part}_{label}_plaincall"] = lambda f=f, u=u: per_call(lambda: f(u, GEOM, MAT))
            t = interleaved(cands, repeats)
            row = {
                "element": element,
                "flags": level,
                "path": ck.path,
                "build_s": build_s,
                "compile_s": dict(zip(("energy", "gradient", "hessian"), compile_s, strict=True)),
                **{k: v for k, v in t.items()},
            }
            rows.append(row)
            print(
                f"{element:5} {level}  compile E/G/H {compile_s[0]:6.2f} {compile_s[1]:6.2f} {compile_s[2]:6.2f} s  "
                + "  ".join(
                    f"{p} {1e6 * t[p + '_interpreted']:7.2f} -> {1e6 * t[p + '_compiled']:7.2f} us "
                    f"(mapped, per element {1e6 * t[p + '_interpreted_mapped']:7.2f} -> "
                    f"{1e6 * t[p + '_compiled_mapped']:7.2f} us)"
                    for p in ("energy", "gradient", "hessian")
                ),
                flush=True,
            )
    return rows


def cantilever(element: str, n: int) -> ac.Model:
    el = ac.get_element(element)
    if el.dim == 3:
        mat = ac.isotropic(E=2e11, nu=0.3, shear_factor=ac.paper_shear_factor(0.3))
        cons, force = [ac.Clamp(at=0.0), ac.Symmetry()], (0.0, -10.0, 0.0)
    else:
        mat = ac.plane_stress(E=2e11, nu=0.3, shear_factor=ac.paper_shear_factor(0.3))
        cons, force = [ac.Clamp(at=0.0)], (0.0, -10.0)
    return ac.Model(ac.Beam(el, 1.0, 0.01, 0.01, n), mat, cons, [ac.PointForce(at=1.0, value=force)])


def bench_assembly(repeats: int, sizes: tuple[int, ...], options: CompileOptions) -> list[dict]:
    rows = []
    for element in ("cable", "ne"):
        ck = compiled_kernel_of(element, options)
        for n in sizes:
            ref = cantilever(element, n)
            fast = compiled(cantilever(element, n), options)
            x = 1e-4 * np.random.default_rng(n).standard_normal(ref.n_free)
            fr, ff = ref.functions, fast.functions
            args = (ref.mat, 0.0, ref.p_default)
            row = {"element": element, "n_elements": n, "kernel_path": ck.path}
            cands = {}
            # the whole Function is one library per mesh; ne's takes minutes to compile, so only its first mesh
            whole_too = element == "cable" or n == sizes[0]
            for name in ("residual", "tangent"):
                fi, fk = getattr(fr, name), getattr(ff, name)
                row[f"{name}_kernel_abs_diff"] = float(ca.norm_inf(ca.densify(fk(x, 1.0, *args) - fi(x, 1.0, *args))))
                variants = [
                    ("interpreted", fi),
                    ("interpreted_fastcall", FastCall(fi)),
                    ("kernel", fk),
                    ("kernel_fastcall", FastCall(fk)),
                ]
                if whole_too:
                    t0 = time.perf_counter()
                    whole = compile_function(fi, options)
                    row[f"{name}_whole_compile_s"] = time.perf_counter() - t0 if not whole.cache_hit else 0.0
                    row[f"{name}_whole_path"] = whole.path
                    variants.append(("whole_fastcall", FastCall(whole.function)))
                for label, f in variants:
                    cands[f"{name}_{label}"] = lambda f=f, x=x, a=args: per_call(lambda: f(x, 1.0, *a))
            row.update(interleaved(cands, repeats))
            rows.append(row)
            for name in ("residual", "tangent"):
                print(
                    f"{element:5} n={n:5} {name:8} "
                    + "  ".join(
                        f"{k[len(name) + 1 :]} {1e3 * v:8.3f} ms"
                        for k, v in row.items()
                        if k.startswith(name + "_") and isinstance(v, float) and not k.endswith(("_s", "_diff"))
                    )
                    + (f"  (whole compile {row[name + '_whole_compile_s']:.1f} s)" if whole_too else ""),
                    flush=True,
                )
    return rows


def step_args(system: System) -> list[np.ndarray]:
    """Inputs of the alpha step of ``system`` at a perturbed state (dense vectors, for the buffer interface)."""
    n, npf = system.n, system.n_fixed
    x = 1e-3 * np.random.default_rng(3).standard_normal(n)
    z = np.zeros(n)
    coef = np.array(GeneralizedAlpha(0.8).coefficients())
    h, t1 = np.array([1e-3]), np.array([1e-3])
    return [x, x, z, z, z, h, coef, *(np.zeros(npf),) * 3, system.mat, t1, system.p_default]


def bench_step(repeats: int, options: CompileOptions) -> list[dict]:
    """One Newton iteration of the pendulum's generalized-alpha step, through the buffer interface:
    interpreted (sparse LU), compiled kernels with the sparse LU outside, the whole step compiled with
    sparse QR (the default) and with LDL^T."""
    rows = []
    for element, n in (("cable", 10), ("cable", 40), ("ne", 10)):
        model = pendulum.build(element, n)
        fast_model = compiled(model, options)
        kernel_integ = KernelOnlyAlpha(0.8)
        interp = System(model, GeneralizedAlpha(0.8))
        kernel = System(fast_model, kernel_integ)
        t0 = time.perf_counter()
        whole = System(fast_model, GeneralizedAlpha(0.8))  # the step compiled with sparse QR
        build_qr = time.perf_counter() - t0
        t0 = time.perf_counter()
        ldl = NewtonFunctions("alpha_step_ldl", *step_graph(whole), options, linsol="ldl")
        build_ldl = time.perf_counter() - t0
        fns = {
            "interpreted": interp.stepper.function,
            "kernel": kernel.stepper.function,
            "whole_qr": whole.stepper.function,
            "whole_ldl": ldl.function,
        }
        args = step_args(interp)
        calls = {k: FastCall(f) for k, f in fns.items()}
        dx_ref = calls["interpreted"](*args)[1].copy()
        diffs = {k: float(np.max(np.abs(c(*args)[1] - dx_ref)) / np.max(np.abs(dx_ref))) for k, c in calls.items()}
        t = interleaved({k: (lambda c=c, a=args: per_call(lambda: c(*a))) for k, c in calls.items()}, repeats)
        row = {
            "element": element,
            "n_elements": n,
            "paths": {k: path_of(f) for k, f in fns.items()},
            "whole_qr_compile_s": whole.compile_s,
            "whole_ldl_compile_s": ldl.compile_s,
            "whole_qr_build_s": build_qr,
            "whole_ldl_build_s": build_ldl,
        }
        row.update({f"{k}_s": v for k, v in t.items()}, rel_diff=diffs)
        rows.append(row)
        print(
            f"step {element:5} n={n:3}  "
            + "  ".join(f"{k} {1e6 * v:8.1f} us" for k, v in t.items())
            + f"  (compile qr {whole.compile_s:.1f} s, ldl {ldl.compile_s:.1f} s; {row['paths']})"
            + f"  rel. diff of dx {max(diffs.values()):.1e}",
            flush=True,
        )
    return rows


def tables(results: dict) -> str:
    us = 1e6
    out = []
    if "kernels" in results:
        out += [
            "Element kernels, one element, microseconds per call through the buffer interface (in brackets: per "
            f"element of the kernel mapped over {N_MAPPED} elements); compile time of energy + gradient + Hessian.",
            "",
            "| element | flags | compile (s) | energy | gradient | Hessian | Hessian speed-up (mapped) |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in results["kernels"]:
            cells = [
                f"{us * r[p + '_interpreted']:.1f} -> {us * r[p + '_compiled']:.1f} "
                f"({us * r[p + '_interpreted_mapped']:.2f} -> {us * r[p + '_compiled_mapped']:.2f})"
                for p in ("energy", "gradient", "hessian")
            ]
            comp = sum(r["compile_s"].values())
            ratio = r["hessian_interpreted_mapped"] / r["hessian_compiled_mapped"]
            out.append(f"| `{r['element']}` | {r['flags']} | {comp:.1f} | " + " | ".join(cells) + f" | {ratio:.1f}x |")
        out.append("")
    if "assembly" in results:
        out += [
            "Assembled residual and tangent of the static cantilever, milliseconds per call: interpreted (plain "
            "call / buffer), compiled kernel mapped (plain / buffer), whole Function compiled (buffer; one "
            "library per mesh, compile time in brackets).",
            "",
            "| element | n | what | interpreted | interp. buffer | kernel compiled | kernel buffer | whole compiled |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in results["assembly"]:
            for name in ("residual", "tangent"):
                whole = (
                    f"{1e3 * r[name + '_whole_fastcall']:.3f} ({r[name + '_whole_compile_s']:.0f} s)"
                    if name + "_whole_fastcall" in r
                    else "-"
                )
                out.append(
                    f"| `{r['element']}` | {r['n_elements']} | {name} | "
                    + " | ".join(
                        f"{1e3 * r[f'{name}_{k}']:.3f}"
                        for k in ("interpreted", "interpreted_fastcall", "kernel", "kernel_fastcall")
                    )
                    + f" | {whole} |"
                )
        out.append("")
    if "step" in results:
        out += [
            "One generalized-alpha Newton iteration of the pendulum (residual, Jacobian, solve), microseconds per "
            "call through the buffer interface: interpreted (sparse LU), kernels compiled (sparse LU outside), "
            "whole step compiled with sparse QR (the default of a compiled step) and with LDL^T; compile times "
            "(0 on a warm cache).",
            "",
            "| element | n | interpreted | kernel compiled | whole, QR | whole, LDL | compile QR / LDL (s) |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in results["step"]:
            out.append(
                f"| `{r['element']}` | {r['n_elements']} | {us * r['interpreted_s']:.0f} | {us * r['kernel_s']:.0f} | "
                f"{us * r['whole_qr_s']:.0f} | {us * r['whole_ldl_s']:.0f} | "
                f"{r['whole_qr_compile_s']:.1f} / {r['whole_ldl_compile_s']:.1f} |"
            )
    return "\n".join(out)


def write_readme(results: dict) -> None:
    path = Path(__file__).resolve().parent / "README.md"
    text = path.read_text()
    start, end = "<!-- compiled-table:start -->", "<!-- compiled-table:end -->"
    head, rest = text.split(start)
    _, tail = rest.split(end)
    path.write_text(head + start + "\n" + tables(results) + "\n" + end + tail)


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--opt-levels", nargs="+", default=["0", "1", "2", "3"], help="gcc -O levels of the kernel sweep")
    p.add_argument("--opt", default="1", help="the -O level of the compiled path in the assembly and step runs")
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000])
    p.add_argument("--parts", nargs="+", default=["kernels", "assembly", "step"])
    p.add_argument("--elements", nargs="+", default=["cable", "ne", "shen"], help="elements of the kernel part")
    p.add_argument("--cache-dir", default=None)
    p.add_argument("--readme", action="store_true", help="write the tables into benchmarks/README.md")
    p.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = p.parse_args(argv)
    options = CompileOptions(flags=(f"-O{args.opt}",), cache_dir=args.cache_dir)
    results = {}
    if "kernels" in args.parts:
        results["kernels"] = bench_kernels(
            args.repeats,
            tuple(f"-O{k}" for k in args.opt_levels),
            args.cache_dir,
            {"ne": ("-O0", "-O1"), "shen": ("-O0",)},  # their Hessians take minutes (shen: 10 min at -O0)
            tuple(args.elements),
        )
    if "assembly" in args.parts:
        results["assembly"] = bench_assembly(args.repeats, tuple(args.sizes), options)
    if "step" in args.parts:
        results["step"] = bench_step(args.repeats, options)
    if args.readme:
        write_readme(results)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "compiled.json"
    path.write_text(json.dumps(results, indent=2))
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
