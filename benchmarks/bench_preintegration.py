"""Pre-integrated St. Venant–Kirchhoff energy of ``ne`` against its Gauss-point kernel (an experiment).

    python benchmarks/bench_preintegration.py [--repeats 5] [--element ne]

With the Green strain ``E = (H + H^T + H^T H) / 2`` and ``H = sum_a u_a grad(s_a)^T`` (``u_a`` the nodal
vector of shape function ``a``), each Voigt strain at a point is linear in ``u`` plus linear in the Gram
matrix ``G_ab = u_a . u_b``:  ``eps_p = A_p u + B_p g`` with ``g`` the n_s (n_s + 1) / 2 distinct ``G_ab``.
So the energy is

    U(u) = 1/2 u^T K2 u + u^T K3 g(u) + 1/2 g(u)^T K4 g(u),
    K2 = sum_p w_p A_p^T D A_p,  K3 = sum_p w_p A_p^T D B_p,  K4 = sum_p w_p B_p^T D B_p,

with the three matrices integrated once per element type, section and material (Chrono's pre-integrated
ANCF elements do the same).  The cost of an evaluation no longer depends on the number of Gauss points.
The matrices are computed here from the element's own strain expression at each Gauss point (A_p from its
Jacobian, B_p from its Hessian), so both kernels integrate with the same rule and agree to round-off.

Measures: SX instruction counts, seconds per call (interpreted, through the buffer interface) of the energy,
gradient and Hessian of one element, and the relative difference of the two.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import casadi as ca
import numpy as np
from _common import interleaved, law_of, per_call

import ancf_casadi as ac
from ancf_casadi.compiled import FastCall
from ancf_casadi.fields import PointField
from ancf_casadi.kernel import element_kernel
from ancf_casadi.materials import elasticity_matrix, voigt_strain
from ancf_casadi.quadrature import tensor_rule

GEOM = np.array([0.1, 0.01, 0.01])
MAT = np.array([2e11, 0.3, ac.paper_shear_factor(0.3)])


def preintegrated_kernel(element: ac.Element, law: ac.Law, geom, mat):
    """(energy, gradient, Hessian) Functions of ``u`` alone (geometry and material fixed)."""
    dim, ns, n = element.dim, element.n_shape, element.n_dofs
    u = ca.SX.sym("u", n)
    D = np.array(ca.evalf(elasticity_matrix(law, ca.DM(mat))))
    length, height, width = geom
    pairs = [(a, b) for a in range(ns) for b in range(a, ns)]
    K2, K3, K4 = np.zeros((n, n)), np.zeros((n, len(pairs))), np.zeros((len(pairs), len(pairs)))
    pts, wts = tensor_rule(element.quadrature)
    for (xi, eta, zeta), wt in zip(pts, wts, strict=True):
        field = PointField(element, u, xi, eta * height, zeta * width, ca.DM(geom))
        eps = voigt_strain(field.displacement_gradient())
        A = np.array(ca.evalf(ca.substitute(ca.jacobian(eps, u), u, ca.DM.zeros(n))))
        B = np.zeros((eps.numel(), len(pairs)))
        for m in range(eps.numel()):
            hm = np.array(ca.evalf(ca.hessian(eps[m], u)[0]))  # constant: kron(M_m, I_dim)
            Mm = hm[::dim, ::dim]  # the x-x block: d2 eps_m / du_a,x du_b,x
            for k, (a, b) in enumerate(pairs):
                B[m, k] = 0.5 * Mm[a, a] if a == b else Mm[a, b]
        w = wt * length * height * width
        K2 += w * A.T @ D @ A
        K3 += w * A.T @ D @ B
        K4 += w * B.T @ D @ B
    nodal = ca.reshape(u, dim, ns)
    g = ca.vertcat(*[ca.dot(nodal[:, a], nodal[:, b]) for a, b in pairs])
    energy = 0.5 * ca.bilin(ca.DM(K2), u, u) + ca.dot(u, ca.DM(K3) @ g) + 0.5 * ca.bilin(ca.DM(K4), g, g)
    hess, grad = ca.hessian(energy, u)
    tag = f"{element.name}_{law.value}_pre"
    return (
        ca.Function(f"U_{tag}", [u], [energy]),
        ca.Function(f"gU_{tag}", [u], [energy, grad]),
        ca.Function(f"hU_{tag}", [u], [ca.densify(hess)]),
    )


def run(element_name: str, repeats: int) -> dict:
    el = ac.get_element(element_name)
    law = law_of(element_name)
    t0 = time.perf_counter()
    pre = preintegrated_kernel(el, law, GEOM, MAT)
    pre_build_s = time.perf_counter() - t0
    gauss = element_kernel(el, law)
    rng = np.random.default_rng(0)
    u = 1e-2 * rng.standard_normal(el.n_dofs)  # displacements of 1 % of the element length and more
    diffs = {}
    for name, fg, fp in zip(
        ("energy", "gradient", "hessian"), (gauss.energy, gauss.gradient, gauss.hessian), pre, strict=True
    ):
        a = np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in fg.call([u, GEOM, MAT])])
        b = np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in fp.call([u])])
        diffs[name] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    cands = {}
    for name, fg, fp in zip(
        ("energy", "gradient", "hessian"), (gauss.energy, gauss.gradient, gauss.hessian), pre, strict=True
    ):
        cg, cp = FastCall(fg), FastCall(fp)
        cands[f"{name}_gauss"] = lambda c=cg: per_call(lambda: c(u, GEOM, MAT))
        cands[f"{name}_pre"] = lambda c=cp: per_call(lambda: c(u))
    t = interleaved(cands, repeats)
    row = {
        "element": element_name,
        "gauss_points": len(tensor_rule(el.quadrature)[1]),
        "preintegration_build_s": pre_build_s,
        "instructions_gauss": {
            k: f.n_instructions()
            for k, f in zip(
                ("energy", "gradient", "hessian"), (gauss.energy, gauss.gradient, gauss.hessian), strict=True
            )
        },
        "instructions_pre": {
            k: f.n_instructions() for k, f in zip(("energy", "gradient", "hessian"), pre, strict=True)
        },
        "rel_diff": diffs,
        **t,
    }
    for name in ("energy", "gradient", "hessian"):
        print(
            f"{element_name} {name:8}: Gauss {row['instructions_gauss'][name]:6} instr. "
            f"{1e6 * t[name + '_gauss']:8.1f} us"
            f"  pre-integrated {row['instructions_pre'][name]:6} instr. {1e6 * t[name + '_pre']:8.1f} us"
            f"  ({t[name + '_gauss'] / t[name + '_pre']:.1f}x)  rel. diff {diffs[name]:.1e}",
            flush=True,
        )
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--element", default="ne")
    p.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = p.parse_args(argv)
    row = run(args.element, args.repeats)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"preintegration_{args.element}.json"
    path.write_text(json.dumps(row, indent=2))
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
