"""The Newton step of long slender cable meshes, made accurate against a tangent applied in extended precision.

What loses double precision on the slender cantilever (``benchmarks/bench_precision.py``, comparing with an
independent evaluation in ``longdouble``, :mod:`ancf_casadi.diagnostics.extended`): not the residual (from
the element chords, :mod:`ancf_casadi.kernels.energies`, its error moves the tip by 1e-11 at 10^5 elements), but
the Newton step.  The tangent's condition grows as ``n^4`` (``E I / l_e^3`` against the smooth mode's
``E I / L^3``); its entries at the deformed state, each rounded to double, no longer keep the structure that
made the reference tangent's LDL^T accurate, and the step's tip component is off by 2 % of itself at 10^4
elements, 5 times its size at 5 x 10^4 and 90 times at 10^5.  Newton then converges ever more slowly and
wanders from 7 x 10^4 elements on.

Here the LDL^T factorisation in double ``M`` is kept as a preconditioner, and the step is corrected by GMRES
on ``M^-1 K`` with ``K v`` formed element by element in ``longdouble`` from the element Hessians (each
element's vector relative to its first node's translation, which the Hessian annihilates exactly, so that a
smooth ``v`` does not cancel to the tiny smooth-mode force), until the preconditioned residual, a measure of
the step's error, is below :data:`SWEEP_TOL` of the step.  Plain refinement (``dx += M^-1 (-R - K dx)``)
is not enough: at 10^5 elements ``I - M^-1 K`` has eigenvalues beyond 1 and it diverges; GMRES corrects those
few directions.  The Hessians are the model's own kernel in double (``hessian_precision="double"``, measured
enough at 10^5 elements) or the independent evaluation in longdouble (``"extended"``, slower: it is written
out in numpy, not compiled; see ``benchmarks/bench_precision.py``).

It applies where the extended-precision Hessians make the whole tangent
(:func:`ancf_casadi.diagnostics.extended.covers`: the planar ``cable`` on the straight reference with the Green
measure, Gauss kernels, dead loads and no joints), and only where the mesh's round-off estimate exceeds
:data:`REFINE_FLOOR` (below, the plain step converges as fast, and the refinement would only cost time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ancf_casadi.diagnostics.extended import cable_hessian, covers
from ancf_casadi.kernels.blas import single_threaded

REFINE_FLOOR = 0.1  # the round-off estimate (E I / L^2) above which the step is refined
REUSE_STEP = 1e-7  # extended Hessians are reused while the state stays this close (scaled) to theirs
CHUNK = 4096  # elements per block of the extended-precision Hessians (bounds the temporaries' memory)
# GMRES steps per restart (each to GMRES_TOL), restarts at most; stop when the preconditioned residual (K in
# extended precision) is below SWEEP_TOL of the step, or when STAGNANT restarts have not halved the best one
KRYLOV, OUTER, SWEEP_TOL, STAGNANT, GMRES_TOL = 15, 4, 1e-5, 1, 1e-5
HESSIAN_PRECISIONS = ("double", "extended")


@dataclass
class RefinedStep:
    """``(x, lam, mat, t, p) -> (R, dx)`` like the Newton step Function, with ``dx`` refined (module docs)."""

    model: Any
    krylov: int = KRYLOV
    hessian_precision: str = "double"  # or "extended": the independent evaluation in longdouble (slower)
    history: list = field(default_factory=list)  # per call: the preconditioned residual / step per restart

    def __post_init__(self) -> None:
        m = self.model
        self.edofs = m.dofs.element_dofs()
        self.free = m.free
        self.n_dofs = m.dofs.n_dofs
        self.geom = m.beam.geom
        n_el = len(self.edofs)
        self._chain = self.n_dofs == 4 * (n_el + 1) and np.array_equal(
            self.edofs, 4 * np.arange(n_el)[:, None] + np.arange(8)[None, :]
        )
        self.u_fixed = np.asarray(m.u_fixed, dtype=float)
        f = m.functions
        from ancf_casadi.kernels.compiled import FastCall

        # through casadi's buffers: a DM conversion per call copies every value, which on long meshes costs
        # more than the LDL^T solve it feeds (benchmarks/bench_static_scaling.py)
        self._residual, self._tangent = FastCall(f.residual), FastCall(f.tangent)
        K, b = ca.MX.sym("K", f.tangent.sparsity_out(0)), ca.MX.sym("b", m.n_free)
        self._solve = FastCall(ca.Function("refine_ldl", [K, b], [ca.solve(K, b, "ldl")]))
        # the tangent is written straight into the solve's input: one copy of its nonzeros less
        self._tangent.write_output_into(0, self._solve.inputs[0])
        self.d = m.dofs.scales()[self.free]
        self._cached: tuple[np.ndarray, list, np.ndarray] | None = None
        self._hess_double: Any = None
        if self.hessian_precision not in HESSIAN_PRECISIONS:
            raise ValueError(
                f"hessian_precision: must be one of {', '.join(HESSIAN_PRECISIONS)}, got {self.hessian_precision!r}"
            )

    def _element_u(self, x) -> np.ndarray:
        u = self.u_fixed.astype(np.longdouble)
        u[self.free] += np.asarray(x, dtype=np.longdouble)
        return u[self.edofs]

    def double_hessians(self, x, mat) -> np.ndarray:
        """The element Hessians of the model's own kernel (compiled where the model is), in double."""
        if self._hess_double is None:
            from ancf_casadi.assembly.functions import compiled_kernel
            from ancf_casadi.kernels.compiled import FastCall
            from ancf_casadi.kernels.preintegration import select_kernel

            m = self.model
            law, measure = m.material.law, m.material.measure
            kernel = select_kernel(m.beam.element, law, measure=measure, integration=m.integration)
            if m.compiled is not None:
                kernel = compiled_kernel(kernel, m.compiled).kernel
            self._hess_double = FastCall(kernel.hessian.map(len(self.edofs), [False, True, True], [False]))
        ue = np.asarray(self._element_u(x), dtype=float)
        out = self._hess_double(ue.T, self.geom, mat)[0]
        return out.reshape(len(ue), 8, 8).astype(np.longdouble)

    def hessians(self, x, mat) -> np.ndarray:
        """(n_el, 8, 8) element Hessians in longdouble at the free displacements ``x``
        (:func:`ancf_casadi.diagnostics.extended.cable_element`, in blocks of :data:`CHUNK` elements)."""
        ue = self._element_u(x)
        out = np.empty((len(ue), 8, 8), dtype=np.longdouble)
        for s in range(0, len(ue), CHUNK):
            out[s : s + CHUNK] = cable_hessian(ue[s : s + CHUNK], self.geom, mat, np.longdouble)
        return out

    def _hessians_near(self, x, mat) -> np.ndarray:
        """The element Hessians at ``x``, or those of an earlier call within :data:`REUSE_STEP` (scaled) of it:
        the refinement then solves with a tangent that differs by about that much, which Newton's next step
        absorbs."""
        x = np.asarray(x, dtype=float)
        near = (
            self._cached is not None
            and list(self._cached[1]) == list(mat)
            and float(np.max(np.abs(x - self._cached[0]) / self.d, initial=0.0)) <= REUSE_STEP
        )
        if not near:
            h = self.double_hessians(x, mat) if self.hessian_precision == "double" else self.hessians(x, mat)
            self._cached = (x.copy(), list(mat), h)
        assert self._cached is not None
        return self._cached[2]

    def product(self, hess: np.ndarray, v) -> np.ndarray:
        """``K v`` on the free unknowns, in longdouble, from the element Hessians (elastic part only: the dead
        loads have no tangent)."""
        full = np.zeros(self.n_dofs, dtype=np.longdouble)
        full[self.free] = v
        ve = full[self.edofs]
        p1 = ve[:, 0:2].copy()  # relative to node 1's translation, which the Hessian annihilates exactly
        ve[:, 0:2] = 0
        ve[:, 4:6] -= p1
        ye = np.einsum("ekl,el->ek", hess, ve)
        out = np.zeros(self.n_dofs, dtype=np.longdouble)
        if self._chain:  # element e spans coordinates 4e .. 4e + 7: two shifted slices instead of a scatter
            nodes = out.reshape(-1, 4)
            nodes[:-1] += ye[:, :4]
            nodes[1:] += ye[:, 4:]
        else:
            np.add.at(out, self.edofs.ravel(), ye.ravel())
        return out[self.free]

    def __call__(self, x, lam, mat, t, p) -> tuple[np.ndarray, np.ndarray]:
        # one BLAS thread: the Krylov vectors' dot products are too small for a second thread, which would only
        # spin beside the work (benchmarks/bench_static_scaling.py)
        with single_threaded():
            return self._step(x, lam, mat, t, p)

    def _step(self, x, lam, mat, t, p) -> tuple[np.ndarray, np.ndarray]:
        r = self._residual(x, lam, mat, t, p)[0].copy()
        knz = self._tangent(x, lam, mat, t, p)[0]  # the solve's input buffer: every solve reads it in place

        def solve(b) -> np.ndarray:  # LDL^T of K (casadi's, which refactorises at every call)
            return self._solve(knz, np.asarray(b, dtype=float))[0].copy()

        hess = self._hessians_near(x, mat)
        rhs = -r.astype(np.longdouble)
        dx = solve(-r).astype(np.longdouble)  # the plain step: kept where its residual is small already
        hist: list[float] = []
        best, best_rel = dx, math.inf
        for _ in range(OUTER):  # restarts, each on the residual in extended precision
            c = solve(rhs - self.product(hess, dx))  # the preconditioned residual: about the step's error
            rel = float(np.max(np.abs(c)) / (np.max(np.abs(np.asarray(dx, dtype=float))) or 1.0))
            hist.append(rel)
            if rel < best_rel:
                best, best_rel = dx, rel
            if rel < SWEEP_TOL or _stagnant(hist):
                break
            dx = dx + _gmres(lambda v: solve(self.product(hess, v)), c, self.krylov)
        self.history.append(hist)
        return r, np.asarray(best, dtype=float)


def _gmres(apply, b, m: int, tol: float = GMRES_TOL) -> np.ndarray:
    """``e`` with ``A e ~ b`` by GMRES of at most ``m`` steps, for the left-preconditioned ``A = M^-1 K``
    (``K`` applied in extended precision): its residual measures the error of the step, not the force."""
    b = np.asarray(b, dtype=np.float64)
    beta = float(np.linalg.norm(b))
    if beta == 0:
        return np.zeros_like(b)
    V = [b / beta]
    H = np.zeros((m + 1, m))
    y: np.ndarray = np.zeros(0)
    for j in range(m):
        w = np.asarray(apply(V[j]), dtype=float)
        for i in range(j + 1):  # modified Gram–Schmidt
            H[i, j] = float(np.dot(V[i], w))
            w = w - H[i, j] * V[i]
        H[j + 1, j] = float(np.linalg.norm(w))
        e1 = np.zeros(j + 2)
        e1[0] = beta
        y, *_ = np.linalg.lstsq(H[: j + 2, : j + 1], e1, rcond=None)
        if float(np.linalg.norm(H[: j + 2, : j + 1] @ y - e1)) < tol * beta or H[j + 1, j] <= 1e-300 * beta:
            break
        V.append(w / H[j + 1, j])
    out = np.zeros_like(b)
    for yi, vi in zip(y, V, strict=False):
        out += yi * vi
    return out


def _stagnant(hist: list[float]) -> bool:
    if len(hist) <= STAGNANT:
        return False
    return min(hist[-STAGNANT:]) > 0.5 * min(hist[:-STAGNANT])


def refined_step(model, call, floor: float):
    """The refined step for ``model`` where it applies and the round-off estimate ``floor`` exceeds
    :data:`REFINE_FLOOR`; otherwise ``call`` unchanged."""
    if floor <= REFINE_FLOOR or not covers(model):
        return call
    return RefinedStep(model)
