"""Compiled against interpreted evaluation: element kernels, assembled residual/tangent, one dynamic step.

    python benchmarks/bench_compiled.py [--repeats 5] [--opt-levels 0 1 2 3] [--opt 1] [--out benchmarks/results]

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
import contextlib
import json
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import compiled_kernel_of, compiled_models, interleaved, law_of, per_call

import ancf_casadi as ac
from ancf_casadi.compiled import CompileOptions, FastCall, compile_function, compile_kernel, path_of
from ancf_casadi.kernel import element_kernel
from studies import pendulum

GEOM, MAT = np.array([0.1, 0.01, 0.01]), np.array([2e11, 0.3, 1.0])
N_MAPPED = 1000  # elements of the mapped kernel timing


def mapped(f: ca.Function, n: int) -> ca.Function:
    """``f(u, geom, mat)`` mapped over ``n`` columns of ``u``, geometry and material shared (as in the model)."""
    u, geom, mat = ca.MX.sym("u", f.size1_in(0), n), ca.MX.sym("geom", 3), ca.MX.sym("mat", 3)
    return ca.Function(f"{f.name()}_x{n}", [u, geom, mat], f.map(n).call([u, geom, mat]))


def bench_kernels(repeats: int, levels: tuple[str, ...], cache: str | None, levels_of: dict) -> list[dict]:
    rows = []
    rng = np.random.default_rng(0)
    for element in ("cable", "ne", "shen"):
        el = ac.get_element(element)
        t0 = time.perf_counter()
        kernel = element_kernel(el, law_of(element))
        build_s = time.perf_counter() - t0
        u = 1e-3 * rng.standard_normal(el.n_dofs)
        for level in levels_of.get(element, levels):
            # into the cache: compile_s is the time of this run's compile, 0 when the library was there (the
            # compile-time sweep of a cold cache is benchmarks/results/compile_sweep.log)
            with contextlib.nullcontext():
                ck = compile_kernel(kernel, CompileOptions(flags=(level,), cache_dir=cache))
                compile_s = [p.compile_s for p in ck.parts]
                cands = {}
                um = np.tile(u[:, None], (1, N_MAPPED))
                for part in ("energy", "gradient", "hessian"):
                    fi, fc = getattr(kernel, part), getattr(ck.kernel, part)
                    for label, f in (("interpreted", fi), ("compiled", fc)):
                        one, many = FastCall(f), FastCall(mapped(f, N_MAPPED))
                        cands[f"{part}_{label}"] = lambda c=one, u=u: per_call(lambda: c(u, GEOM, MAT))
                        cands[f"{part}_{label}_mapped"] = lambda c=many, u=um: (
                            per_call(lambda: c(u, GEOM, MAT)) / N_MAPPED
                        )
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
            with compiled_models({element: ck}):
                fast = cantilever(element, n)
                fast.functions  # noqa: B018 - built inside the block
            x = 1e-4 * np.random.default_rng(n).standard_normal(ref.n_free)
            fr, ff = ref.functions, fast.functions
            row = {"element": element, "n_elements": n, "kernel_path": ck.path}
            cands = {}
            # the whole Function is one library per mesh; ne's takes minutes to compile, so only its first mesh
            whole_too = element == "cable" or n == sizes[0]
            for name in ("residual", "tangent"):
                fi, fk = getattr(fr, name), getattr(ff, name)
                row[f"{name}_kernel_abs_diff"] = float(
                    ca.norm_inf(ca.densify(fk(x, 1.0, ref.mat) - fi(x, 1.0, ref.mat)))
                )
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
                    cands[f"{name}_{label}"] = lambda f=f, x=x, m=ref.mat: per_call(lambda: f(x, 1.0, m))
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


def alpha_step_function(model, linsol: str) -> ca.Function:
    """The alpha-family Newton iteration of ``dynamics._System.alpha_step`` (no damping) with the linear solve
    ``linsol``: same inputs and outputs, so it can stand in for it."""
    f = model.functions
    M = model.mass
    free, fixed = model.free.tolist(), model.fixed.tolist()
    M_ff = M[free, free]
    M_fp = M[free, fixed] if fixed else ca.DM(len(free), 0)
    n, npf = model.n_free, len(fixed)
    mat = ca.MX.sym("mat", 3)
    x1, x0, v0, a0, f0 = (ca.MX.sym(s, n) for s in ("x1", "x0", "v0", "a0", "f0"))
    h, cf = ca.MX.sym("h"), ca.MX.sym("coef", 4)
    up1, ap1, ap0 = (ca.MX.sym(s, npf) for s in ("up1", "ap1", "ap0"))
    R1 = f.residual_up(x1, up1, 1.0, mat)
    K1 = f.tangent_up(x1, up1, 1.0, mat)
    am, af, beta, gamma = cf[0], cf[1], cf[2], cf[3]
    a1 = (x1 - x0 - h * v0 - h**2 * (0.5 - beta) * a0) / (beta * h**2)
    v1 = v0 + h * ((1 - gamma) * a0 + gamma * a1)
    res = ca.MX(M_ff) @ ((1 - am) * a1 + am * a0) + (1 - af) * R1 + af * f0
    if npf:
        res += ca.MX(M_fp) @ ((1 - am) * ap1 + am * ap0)
    jac = ((1 - am) / (beta * h**2)) * ca.MX(M_ff) + (1 - af) * K1
    dx = -ca.solve(jac, res, linsol)
    return ca.Function("alpha_step", [x1, x0, v0, a0, f0, h, cf, up1, ap1, ap0, mat], [res, dx, a1, v1, R1])


def step_args(model):
    n, npf = model.n_free, model.fixed.size
    rng = np.random.default_rng(3)
    x = 1e-3 * rng.standard_normal(n)
    return (
        x,
        x,
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        1e-3,
        ac_coefficients(),
        np.zeros(npf),
        np.zeros(npf),
        np.zeros(npf),
        model.mat,
    )


def ac_coefficients():
    from ancf_casadi.solvers.dynamics import GeneralizedAlpha

    return GeneralizedAlpha(0.8).coefficients()


def bench_step(repeats: int, options: CompileOptions) -> list[dict]:
    from ancf_casadi.solvers.dynamics import _System

    rows = []
    for element, n in (("cable", 10), ("cable", 40), ("ne", 10)):
        ck = compiled_kernel_of(element, options)
        model = pendulum.build(element, n)
        interp = _System(model, None).alpha_step
        with compiled_models({element: ck}):
            kmodel = pendulum.build(element, n)
            kstep = _System(kmodel, None).alpha_step
        t0 = time.perf_counter()
        whole = compile_function(alpha_step_function(model, "qr"), options)
        compile_s = time.perf_counter() - t0
        args = step_args(model)
        dx_ref = np.asarray(interp(*args)[1]).ravel()
        diffs = {
            label: float(np.max(np.abs(np.asarray(f(*args)[1]).ravel() - dx_ref)) / np.max(np.abs(dx_ref)))
            for label, f in (("kernel", kstep), ("whole", whole.function))
        }
        t = interleaved(
            {
                label: (lambda f=f, a=args: per_call(lambda: f(*a)))
                for label, f in (("interpreted", interp), ("kernel", kstep), ("whole", whole.function))
            },
            repeats,
        )
        row = {"element": element, "n_elements": n, "kernel_path": path_of(kstep), "whole_path": whole.path}
        row["whole_compile_s"] = compile_s
        row.update({f"{k}_s": v for k, v in t.items()}, rel_diff=diffs)
        rows.append(row)
        print(
            f"step {element:5} n={n:3}  interpreted {1e6 * t['interpreted']:8.1f} us  kernel-compiled "
            f"{1e6 * t['kernel']:8.1f} us  whole compiled (qr) {1e6 * t['whole']:8.1f} us "
            f"(compile {compile_s:.1f} s, {whole.path})  rel. diff of dx {diffs}",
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
            "plain call: interpreted (csparse), kernel compiled (csparse outside), whole step compiled (sparse QR).",
            "",
            "| element | n | interpreted | kernel compiled | whole compiled | compile (s) |",
            "|---|---|---|---|---|---|",
        ]
        for r in results["step"]:
            out.append(
                f"| `{r['element']}` | {r['n_elements']} | {us * r['interpreted_s']:.0f} | {us * r['kernel_s']:.0f} | "
                f"{us * r['whole_s']:.0f} | {r['whole_compile_s']:.1f} |"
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
