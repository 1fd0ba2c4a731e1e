"""Where double precision is lost on the slender `cable` cantilever (that of bench_static_scaling.py).

    python benchmarks/bench_precision.py --n 50000 [--newton 6] [--out FILE]

At the state after the first Newton step (right, measured) of an ``n``-element mesh, the double evaluation is
compared with an independent one in extended precision (numpy ``longdouble``,
:mod:`ancf_casadi.diagnostics.extended`):

(a) kernel: the element gradients and Hessians (largest error relative to the element's largest entry);
(b) assembly: the assembled residual and ``K v`` for the smooth ``v`` = the first step, each error mapped to
    the tip by the reference tangent (exact there): how far the solution would move;
(c) the LDL^T step at that state against the step from the extended-precision residual and ``K v``
    (iterative refinement preconditioned by the double factorisation);
and then ``--newton`` Newton iterations in double report the tip and the scaled residual per iteration.
Run one size per process (RAM).  ``--exudyn`` instead solves the same cantilever with Exudyn's ANCFCable2D
(``benchmarks/_exudyn_scenes.py``; its relative tolerance there is 1e-4 from 10^4 elements on) and reports
whether it converged, its time and tip.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from bench_static_scaling import L, cantilever  # noqa: E402

from ancf_casadi.diagnostics.extended import assemble, cable_element, tangent_product

LD = np.longdouble


class Problem:
    """The cantilever's double Functions and their extended-precision counterparts."""

    def __init__(self, n: int):
        self.model = model = cantilever(n, compiled=True)
        f = model.functions
        self.f = f
        self.mat, self.p = model.mat, model.p_default
        self.edofs = model.dofs.element_dofs()
        self.free = model.free
        self.n_dofs = model.dofs.n_dofs
        self.geom = model.beam.geom
        self.load = -np.array(f.residual(np.zeros(model.n_free), 1.0, self.mat, 0.0, self.p)).ravel()
        self.tip = self.free.searchsorted(self.edofs[-1, 5])  # u_y of the tip node among the free unknowns
        self.d, self.s = self.scaling()

    def scaling(self):
        from ancf_casadi.diagnostics.scaling import scaling

        return scaling(self.model)

    def full(self, x) -> np.ndarray:
        u = np.zeros(self.n_dofs, dtype=np.asarray(x).dtype)
        u[self.free] = x
        return u

    def residual(self, x) -> np.ndarray:
        return np.array(self.f.residual(x, 1.0, self.mat, 0.0, self.p)).ravel()

    def tangent(self, x) -> ca.DM:
        return self.f.tangent(x, 1.0, self.mat, 0.0, self.p)

    def extended(self, x, hessian=True):
        """(R, element Hessians) in longdouble at the double state ``x``."""
        ue = self.full(np.asarray(x, dtype=LD))[self.edofs]
        _, g, h = cable_element(ue, self.geom, self.mat, LD, hessian=hessian)
        return assemble(self.edofs, g, self.n_dofs)[self.free] - self.load.astype(LD), h

    def kv(self, h, v) -> np.ndarray:
        return tangent_product(self.edofs, h, self.full(np.asarray(v, dtype=LD)), self.n_dofs)[self.free]

    def scaled(self, r) -> float:
        return float(np.max(np.abs(self.s * self.d * np.asarray(r, dtype=float))))


class Factor:
    """An LDL^T factorisation of a sparse DM (casadi's Linsol), reused for solves."""

    def __init__(self, K: ca.DM):
        self.K = K
        self.ls = ca.Linsol("ls", "ldl", K.sparsity())
        self.ls.sfact(K)
        self.ls.nfact(K)

    def solve(self, b) -> np.ndarray:
        return np.array(self.ls.solve(self.K, ca.DM(np.asarray(b, dtype=float)))).ravel()


def kernel_errors(pb: Problem, x) -> dict:
    """(a): the double element kernel against the extended one at ``x``."""
    from ancf_casadi.kernels.kernel import element_kernel

    m = pb.model
    k = element_kernel(m.beam.element, m.material.law)
    ue = pb.full(x)[pb.edofs]
    n = len(ue)
    _, g = k.gradient.map(n)(ue.T, pb.geom, pb.mat)
    h = np.array(k.hessian.map(n)(ue.T, pb.geom, pb.mat)).reshape(8, n, 8).transpose(1, 2, 0)
    _, g_ld, h_ld = cable_element(ue.astype(LD), pb.geom, pb.mat, LD)
    g = np.array(g).T
    gs = np.abs(g_ld).max(axis=1)
    hs = np.abs(h_ld).reshape(n, -1).max(axis=1)
    return {
        "gradient_rel": float(np.max(np.abs(g - g_ld).max(axis=1) / gs)),
        "hessian_rel": float(np.max(np.abs(h - h_ld).reshape(n, -1).max(axis=1) / hs)),
        "hessian_translation_rel": float(np.max(np.abs(h[:, :, 0] + h[:, :, 4]) / hs[:, None])),
        "hessian_translation_rel_ld": float(np.max(np.abs(h_ld[:, :, 0] + h_ld[:, :, 4]) / hs[:, None])),
    }


def refined_step(pb: Problem, fac: Factor, r_ld, h_ld, sweeps=30) -> tuple[np.ndarray, list[float]]:
    """(c): K dx = -R with R and K v in longdouble, by iterative refinement on the double factorisation."""
    dx = fac.solve(-np.asarray(r_ld, dtype=float)).astype(LD)
    hist = []
    for _ in range(sweeps):
        res = -r_ld - pb.kv(h_ld, dx)
        rel = float(np.max(np.abs(res)) / np.max(np.abs(r_ld)))
        hist.append(rel)
        if rel < 1e-14:
            break
        dx = dx + fac.solve(res).astype(LD)
    return dx, hist


def measure(n: int, newton: int) -> dict:
    t0 = time.perf_counter()
    pb = Problem(n)
    out: dict = {"n_elements": n, "build_s": time.perf_counter() - t0}
    x0 = np.zeros(pb.model.n_free)
    K0 = Factor(pb.tangent(x0))
    x1 = K0.solve(pb.load)  # the first Newton step from the exact residual -load
    out["tip_after_first_step"] = float(x1[pb.tip])
    out["kernel"] = kernel_errors(pb, x1)
    # (b) the assembled residual and K v at x1
    r_d = pb.residual(x1)
    r_ld, h_ld = pb.extended(x1)
    err = r_d - np.asarray(r_ld, dtype=float)
    tip_scale = abs(x1[pb.tip])
    out["residual"] = {
        "scaled_double": pb.scaled(r_d),
        "scaled_extended": pb.scaled(r_ld),
        "scaled_error": pb.scaled(err),
        "tip_shift_rel": float(abs(K0.solve(err)[pb.tip]) / tip_scale),
    }
    K1 = pb.tangent(x1)
    v = x1
    kv_d = np.array(ca.mtimes(K1, ca.DM(v))).ravel()
    kv_ld = pb.kv(h_ld, v)
    kerr = kv_d - np.asarray(kv_ld, dtype=float)
    out["Kv"] = {
        "rel_max": float(np.max(np.abs(kerr)) / np.max(np.abs(np.asarray(kv_ld, dtype=float)))),
        "tip_shift_rel": float(abs(K0.solve(kerr)[pb.tip]) / tip_scale),
    }
    # (c) the double LDL^T step at x1 against the refined one
    fac1 = Factor(K1)
    dx_d = fac1.solve(-r_d)
    dx_ld, hist = refined_step(pb, fac1, r_ld, h_ld)
    dref = np.asarray(dx_ld, dtype=float)
    out["step"] = {
        "double_tip": float(dx_d[pb.tip]),
        "refined_tip": float(dref[pb.tip]),
        "double_max_scaled": float(np.max(np.abs(dx_d / pb.d))),
        "refined_max_scaled": float(np.max(np.abs(dref / pb.d))),
        "error_max_scaled": float(np.max(np.abs((dx_d - dref) / pb.d))),
        "refinement_history": hist,
        # the double step from the extended residual: separates the residual's digits from the factorisation's
        "double_solve_of_extended_residual_tip": float(fac1.solve(-np.asarray(r_ld, dtype=float))[pb.tip]),
    }
    del fac1, K1, h_ld
    # Newton in double from zero
    x, its = x0.copy(), []
    for _ in range(newton):
        r = pb.residual(x)
        fac = Factor(pb.tangent(x))
        dx = fac.solve(-r)
        its.append({"tip": float(x[pb.tip]), "scaled_residual": pb.scaled(r), "step": float(np.max(np.abs(dx / pb.d)))})
        x = x + dx
        del fac
    out["newton"] = its
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    out["L"] = L
    return out


def exudyn(n: int) -> dict:
    """Exudyn's ANCFCable2D on the same cantilever: converged or not, solve time, tip."""
    import exudyn as exu
    from _exudyn_scenes import ExudynStatic

    scene = ExudynStatic("cable", n)
    t0 = time.perf_counter()
    try:
        ok = bool(exu.SolveStatic(scene.mbs, scene.settings))  # from the reference, as ExudynStatic.solve
        error = ""
    except Exception as exc:  # noqa: BLE001 - Exudyn raises its own errors for a failed static solve
        ok, error = False, str(exc)[:300]
    out = {"n_elements": n, "path": scene.path, "build_s": scene.build_s, "solve_s": time.perf_counter() - t0}
    out.update(scene.report(), returned=ok, error=error)
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--n", type=int, required=True)
    p.add_argument("--newton", type=int, default=6)
    p.add_argument("--exudyn", action="store_true", help="solve with Exudyn's ANCFCable2D instead")
    p.add_argument("--out", type=Path)
    args = p.parse_args(argv)
    res = exudyn(args.n) if args.exudyn else measure(args.n, args.newton)
    text = json.dumps(res, indent=1)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
