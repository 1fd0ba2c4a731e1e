"""The Newton step of long slender cable meshes, refined against the tangent in extended precision.

The tangent of ``n`` cubic cable elements has a condition number growing as ``n^4`` (bending stiffness
``E I / l_e^3`` against the smooth mode's ``E I / L^3``), and at the deformed state its entries, rounded to
double, no longer keep the exact structure that makes the reference tangent solvable: measured on the slender
cantilever (``benchmarks/bench_precision.py``), the LDL^T step at the state after the first Newton step is off
by 5 times its own size at 5 x 10^4 elements, which lets Newton wander from 7 x 10^4 elements on.  The
residual (formed from element chords, :mod:`ancf_casadi.energies`) stays accurate.  So the step ``K dx = -R``
is refined: ``dx += K_d^-1 (-R - K dx)`` with the double factorisation ``K_d`` and the product ``K dx`` from
the element Hessians evaluated and applied in ``longdouble`` (:mod:`ancf_casadi.diagnostics.extended`), each
element's vector taken relative to its first node's translation (which the Hessian annihilates exactly).

It applies to the planar ``cable`` on the straight reference with the Green measure, Gauss kernels, dead
loads and no joints, and only where the mesh's round-off estimate exceeds :data:`REFINE_FLOOR` (below, the
plain step converges and the refinement would only cost time).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from .assembly import _compiled_kernel
from .compiled import FastCall
from .loads import Gravity, PointForce
from .materials import Measure
from .preintegration import select_kernel

REFINE_FLOOR = 0.1  # the round-off estimate (E I / L^2) above which the step is refined
SWEEPS, SWEEP_TOL = 12, 1e-13  # refinement sweeps at most; stop when the residual of the step is this fraction


def applies(model) -> bool:
    """Whether the refined step applies to ``model`` (see the module documentation)."""
    beam, mat = model.beam, model.material
    integration = getattr(model.integration, "value", model.integration)
    return (
        beam.element.name == "cable"
        and beam.plain
        and mat.measure is Measure.GREEN
        and integration in ("auto", "gauss")
        and all(isinstance(ld, (PointForce, Gravity)) for ld in model.loads)  # dead loads: no load tangent
        and np.asarray(model.joints[0]).size == 0
        and len(list(model.dofs.views())) == 1
    )


@dataclass
class RefinedStep:
    """``(x, lam, mat, t, p) -> (R, dx)`` like the Newton step Function, with ``dx`` refined (module docs)."""

    model: Any
    sweeps: int = SWEEPS
    history: list = field(default_factory=list)  # per call: the relative residuals of the sweeps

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
        self._residual, self._tangent = f.residual, f.tangent
        self.linsol = ca.Linsol("refine_ldl", "ldl", f.tangent.sparsity_out(0))
        kernel = select_kernel(m.beam.element, m.material.law, measure=m.material.measure, integration=m.integration)
        if m.compiled is not None:
            kernel = _compiled_kernel(kernel, m.compiled).kernel
        self._hess = FastCall(kernel.hessian.map(n_el, [False, True, True], [False]))  # geom, mat shared
        self._symbolic = False

    def _element_u(self, x) -> np.ndarray:
        u = self.u_fixed.astype(np.longdouble)
        u[self.free] += np.asarray(x, dtype=np.longdouble)
        return u[self.edofs]

    def hessians(self, x, mat) -> np.ndarray:
        """(n_el, 8, 8) element Hessians at the free displacements ``x``: the model's kernel (compiled where the
        model is), in double, each element's own (not yet summed into shared entries), as longdouble."""
        ue = np.asarray(self._element_u(x), dtype=float)
        out = self._hess(ue, self.geom, mat)[0]
        return out.reshape(len(ue), 8, 8).astype(np.longdouble)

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
        r = np.array(self._residual(x, lam, mat, t, p)).ravel()
        K = self._tangent(x, lam, mat, t, p)
        if not self._symbolic:
            self.linsol.sfact(K)
            self._symbolic = True
        self.linsol.nfact(K)

        def solve(b) -> np.ndarray:
            return np.array(self.linsol.solve(K, ca.DM(np.asarray(b, dtype=float)))).ravel()

        dx = solve(-r).astype(np.longdouble)
        hess = self.hessians(x, mat)
        rhs = -r.astype(np.longdouble)
        scale = float(np.max(np.abs(r))) or 1.0
        hist = []
        for _ in range(self.sweeps):
            res = rhs - self.product(hess, dx)
            rel = float(np.max(np.abs(res))) / scale
            hist.append(rel)
            if rel < SWEEP_TOL or (len(hist) > 2 and rel > 0.5 * hist[-2]):
                break
            dx = dx + solve(res)
        self.history.append(hist)
        return r, np.asarray(dx, dtype=float)


def refined_step(model, call, floor: float):
    """The refined step for ``model`` where it applies and the round-off estimate ``floor`` exceeds
    :data:`REFINE_FLOOR`; otherwise ``call`` unchanged."""
    if floor <= REFINE_FLOOR or not applies(model):
        return call
    return RefinedStep(model)
