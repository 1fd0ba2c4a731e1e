"""The sanity of a static result: largest strain, stability of the equilibrium, and plain warnings.

* ``max_strain``: the largest magnitude of a Green–Lagrange strain component (tensor shears) over the
  element's Gauss points; for a cable (no section) the fibre strain ``eps + kappa Y`` at ``Y = +-h/2``.
  St. Venant–Kirchhoff is a large-rotation, small-strain law: beyond ``|E| = 0.05`` (:data:`STRAIN_LIMIT`)
  its stress no longer resembles that of real materials (in compression it even softens to zero at a
  stretch of 1/sqrt(3)), so such a result is flagged.
* ``stable``: whether the scaled tangent of the free coordinates is positive definite (a minimum of the
  potential).  Up to :data:`DENSE_LIMIT` unknowns its lowest eigenvalue comes from a dense symmetric
  eigensolve; above, the inertia of a sparse LDL^T factorisation counts the negative eigenvalues (and,
  when there are none, inverse iteration on the same factorisation gives the lowest one).
* the material crossing a clamp: centreline points behind the clamp's plane (the side the beam does not
  occupy in the reference) within a section height of its axis, i.e. inside the support;
* a huge stretch: a centreline longer than :data:`STRETCH_LIMIT` times (or shorter than its inverse) the
  beam's length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from ancf_casadi.diagnostics.scaling import scaling
from ancf_casadi.kernels.blas import single_threaded
from ancf_casadi.kernels.fields import PointField
from ancf_casadi.kernels.materials import voigt_strain
from ancf_casadi.kernels.quadrature import tensor_rule
from ancf_casadi.model.constraints import Clamp

STRAIN_LIMIT = 0.05
STRETCH_LIMIT = 1.5
DENSE_LIMIT = 600


@dataclass(frozen=True)
class Sanity:
    """What a result says about itself; ``warnings`` are one sentence each."""

    max_strain: float
    stretch: float  # deformed centreline length (nodal chords) / beam length
    min_eig: float | None  # lowest eigenvalue of the scaled constrained tangent (None: not computed)
    negative_eigenvalues: int
    stable: bool
    warnings: tuple[str, ...]


@cache
def _element_strain(element, curved: bool = False) -> ca.Function:
    """``(u_e, geom) -> max |E|`` over the element's Gauss points (one SX Function per element type);
    ``curved``: ``(u_e, geom, ref)``, the strain from the element's reference coordinates ``ref``."""
    u = ca.SX.sym("u", element.n_dofs)
    geom = ca.SX.sym("geom", 3)
    ref = ca.SX.sym("ref", element.n_dofs) if curved else None
    pts, _ = tensor_rule(element.quadrature)
    values = []

    def bend(r_x, r_xx):  # |r' x r''| / |r'|^3 (signed in the plane)
        n2 = ca.dot(r_x, r_x)
        cross = r_x[0] * r_xx[1] - r_x[1] * r_xx[0] if element.dim == 2 else ca.norm_2(ca.cross(r_x, r_xx))
        return cross / (n2 * ca.sqrt(n2))

    if not element.has_section:
        for xi in sorted({float(p[0]) for p in pts}):
            f = PointField(element, u, xi, 0.0, 0.0, geom, ref)
            if ref is None:
                r0x, r0xx = ca.DM.zeros(element.dim), ca.DM.zeros(element.dim)
                r0x[0] = 1
            else:
                r0x, r0xx = f.reference_derivative(1, 0, 0), f.reference_derivative(2, 0, 0)
            du = f.derivative(1, 0, 0)
            r_x, r_xx = r0x + du, r0xx + f.derivative(2, 0, 0)
            eps = 0.5 * ca.dot(du, 2 * r0x + du) / ca.dot(r0x, r0x)
            kappa = bend(r_x, r_xx) - (0 if ref is None else bend(r0x, r0xx))
            values += [ca.fabs(eps) + ca.fabs(kappa) * geom[1] / 2]
    else:
        dim = element.dim
        for xi, eta, zeta in pts:
            f = PointField(element, u, float(xi), eta * geom[1], zeta * geom[2], geom, ref)
            e = voigt_strain(f.displacement_gradient())
            half = [1.0] * dim + [0.5] * (e.numel() - dim)
            values += [ca.fabs(e[i]) * half[i] for i in range(e.numel())]
    args = [u, geom] + ([ref] if ref is not None else [])
    return ca.Function(f"max_strain_{element.name}", args, [ca.mmax(ca.vertcat(*values))])


@cache
def _mapped_strain(element, n_elements: int, curved: bool = False) -> ca.Function:
    return _element_strain(element, curved).map(n_elements)


def max_strain(model, x) -> float:
    """Largest Green strain magnitude over the Gauss points of every element at the free displacements x
    (from the reference, member by member in a structure)."""
    u = model.full(x) - model.q_ref
    out = []
    for view in model.dofs.views():
        beam = view.beam
        ue = u[view.element_dofs()].T
        data = [ca.DM(model.q_ref[view.element_dofs()].T)] if not beam.plain else []
        f = _mapped_strain(beam.element, beam.n_elements, not beam.plain)
        out.append(float(np.max(np.asarray(f(ue, ca.DM(beam.geom), *data)))))
    return max(out)


def _centreline_nodes(model, q) -> np.ndarray:
    el, dofs = model.beam.element, model.dofs
    idx = np.array([[dofs.index(n, "r", a) for a in range(el.dim)] for n in range(model.beam.n_nodes)])
    return np.asarray(q, dtype=float)[idx]


def stability(model, x, lam: float) -> tuple[float | None, int]:
    """(lowest eigenvalue or None, number of negative eigenvalues) of the scaled, symmetrised tangent."""
    d, s = scaling(model)
    K = model.functions.tangent(x, lam, model.mat, 0.0, model.p_default)
    D = ca.diag(ca.DM(d))
    Ks = s * (D @ K @ D)
    Ks = 0.5 * (Ks + Ks.T)
    n = Ks.shape[0]
    if n == 0:
        return None, 0
    kmax = float(np.max(np.abs(np.asarray(Ks.nonzeros())), initial=0.0)) if Ks.nnz() else 0.0
    tol = 1e3 * np.finfo(float).eps * max(kmax, 1.0)
    if n <= DENSE_LIMIT:
        with single_threaded():
            lowest = float(np.linalg.eigvalsh(np.array(ca.densify(Ks)))[0])
        return lowest, int(lowest < -tol)
    ls = ca.Linsol("stability", "ldl", Ks.sparsity())
    ls.sfact(Ks)
    ls.nfact(Ks)
    neg = int(ls.neig(Ks))
    if neg:
        return None, neg
    v = np.ones(n) / math.sqrt(n)
    ev: float | None = None
    for _ in range(30):
        w = np.asarray(ls.solve(Ks, ca.DM(v))).ravel()
        nw = float(np.linalg.norm(w))
        if not math.isfinite(nw) or nw == 0:
            return None, 0
        ev_new = 1.0 / nw
        v = w / nw
        if ev is not None and abs(ev_new - ev) <= 1e-6 * ev_new:
            ev = ev_new
            break
        ev = ev_new
    return ev, 0


def crossing_supports(model, q) -> list[str]:
    """Sentences for each clamp whose support region (behind its plane, within a section height of its
    axis) holds centreline points of the beam."""
    beam = model.beam
    if not beam.plain:  # the test below assumes the straight beam along X
        return []
    nodes = _centreline_nodes(model, q)
    out = []
    for c in model.constraints:
        if not isinstance(c, Clamp):
            continue
        k = beam.node_at(c.at)
        r0 = nodes[k]
        xs = beam.node_x
        for side in (1.0, -1.0):
            sel = (xs - xs[k]) * side > 0
            if not np.any(sel):
                continue
            rel = nodes[sel] - r0
            behind = -side * rel[:, 0]
            lateral = np.linalg.norm(rel[:, 1:], axis=1)
            inside = (behind > beam.height) & (lateral < beam.height)
            if np.any(inside):
                first = float(xs[sel][np.argmax(inside)])
                out.append(
                    f"material crosses the clamp at X = {c.at:g}: the point X = {first:g} lies "
                    f"{float(np.max(behind[inside])):.3g} m behind it, inside the support"
                )
    return out


def assess_state(model, x, lam: float) -> Sanity:
    """The :class:`Sanity` of the equilibrium ``x`` of ``model`` at load factor ``lam``."""
    x = np.asarray(x, dtype=float)
    q = model.full(x)
    strain = max_strain(model, x)
    nodes = _centreline_nodes(model, q)
    ref_nodes = _centreline_nodes(model, model.q_ref)
    keep = np.ones(len(nodes) - 1, dtype=bool)  # chords within a member, not from one member to the next
    keep[np.asarray(getattr(model.beam, "node_offsets", [0]))[1:] - 1] = False
    stretch = float(
        np.sum(np.linalg.norm(np.diff(nodes, axis=0), axis=1)[keep])
        / np.sum(np.linalg.norm(np.diff(ref_nodes, axis=0), axis=1)[keep])
    )
    min_eig, neg = stability(model, x, lam)
    warnings = []
    if not math.isfinite(strain) or strain > STRAIN_LIMIT:
        warnings.append(
            f"strain: the largest Green strain {strain:.3g} is beyond the small-strain range of "
            f"St. Venant-Kirchhoff (|E| <= {STRAIN_LIMIT:g}); the result is not that of a real material"
        )
    if neg:
        eig = f" (lowest eigenvalue {min_eig:.3g})" if min_eig is not None else ""
        warnings.append(
            f"stability: the equilibrium is unstable, the tangent has {neg} negative eigenvalue"
            f"{'s' if neg > 1 else ''}{eig}; a small disturbance leaves it"
        )
    if not (1 / STRETCH_LIMIT <= stretch <= STRETCH_LIMIT):
        warnings.append(f"stretch: the centreline is {stretch:.3g} times the beam's length")
    warnings += [f"support: {w}" for w in crossing_supports(model, q)]
    return Sanity(strain, stretch, min_eig, neg, neg == 0, tuple(warnings))


def assess(solution) -> Sanity:
    """The :class:`Sanity` of a :class:`~ancf_casadi.results.solution.StaticSolution`."""
    return assess_state(solution.model, solution.x, solution.lam)
