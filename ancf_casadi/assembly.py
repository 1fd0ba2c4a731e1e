"""Assembly: one element kernel mapped over the mesh, scattered into global vectors and sparse matrices.

The scatter operators are constant sparse 0/1 matrices computed once from the connectivity:
``grad = A_g @ vec(G_e)`` and ``nonzeros(K) = A_h @ vec(H_e)``, where ``G_e`` and ``H_e`` are the
element gradients and Hessians of the mapped kernel.  No global symbolic differentiation of the elastic
energy happens, so building stays cheap for long meshes.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .dofs import DofMap
from .quadrature import tensor_rule
from .shapes import expand, shape_values


@dataclass(frozen=True)
class Scatter:
    """Index maps from element blocks to the free coordinates."""

    grad: ca.DM  # (n_free, n_el * n_e)
    hess: ca.DM  # (nnz, n_el * n_e * n_e)
    sparsity: ca.Sparsity

    @classmethod
    def build(cls, elem_dofs: np.ndarray, free_index: np.ndarray, n_free: int) -> Scatter:
        n_el, n_e = elem_dofs.shape
        loc = free_index[elem_dofs]  # (n_el, n_e), -1 where fixed
        e_idx, a_idx = np.nonzero(loc >= 0)
        grad = ca.DM.triplet(
            loc[e_idx, a_idx].tolist(), (e_idx * n_e + a_idx).tolist(), ca.DM.ones(len(e_idx)), n_free, n_el * n_e
        )
        # Hessian entries (e, a, b) with both coordinates free
        I = np.broadcast_to(loc[:, :, None], (n_el, n_e, n_e))
        J = np.broadcast_to(loc[:, None, :], (n_el, n_e, n_e))
        mask = (I >= 0) & (J >= 0)
        e, a, b = np.nonzero(mask)
        rows, cols = I[mask], J[mask]
        # column-compressed order of the unique (row, col) pairs
        key = cols.astype(np.int64) * n_free + rows
        uniq, nz = np.unique(key, return_inverse=True)
        u_cols, u_rows = uniq // n_free, uniq % n_free
        colind = np.searchsorted(u_cols, np.arange(n_free + 1))
        sparsity = ca.Sparsity(n_free, n_free, colind.tolist(), u_rows.tolist())
        flat = e * n_e * n_e + b * n_e + a  # column-major vec of each element Hessian
        hess = ca.DM.triplet(nz.tolist(), flat.tolist(), ca.DM.ones(len(nz)), len(uniq), n_el * n_e * n_e)
        return cls(grad, hess, sparsity)


def sparse_dm(rows, cols, vals, n_rows: int, n_cols: int) -> ca.DM:
    """A sparse DM from triplets, summing duplicates (``DM.triplet`` keeps only one of them)."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    key = cols * n_rows + rows
    uniq, inv = np.unique(key, return_inverse=True)
    summed = np.bincount(inv, weights=np.asarray(vals, dtype=float), minlength=uniq.size)
    return ca.DM.triplet((uniq % n_rows).tolist(), (uniq // n_rows).tolist(), ca.DM(summed), n_rows, n_cols)


def element_mass(dofs: DofMap, density: float) -> np.ndarray:
    """Consistent element mass ``rho * int S^T S dV`` (paper Eqs. 11–12); constant."""
    beam = dofs.beam
    el = beam.element
    pts, wts = tensor_rule(el.quadrature)
    m = np.zeros((el.n_shape, el.n_shape))
    for (xi, eta, zeta), wt in zip(pts, wts, strict=True):
        s = shape_values(el, beam.geom, xi, eta * beam.height, zeta * beam.width)[0]
        m += wt * np.outer(s, s)
    m *= density * beam.element_length * beam.area
    return np.kron(m, np.eye(el.dim))


def mass_matrix(dofs: DofMap, density: float) -> ca.DM:
    """The global consistent mass matrix (sparse DM, all coordinates)."""
    me = element_mass(dofs, density)
    rows, cols, vals = [], [], []
    for idx in dofs.element_dofs():
        rr, cc = np.meshgrid(idx, idx, indexing="ij")
        rows.append(rr.ravel())
        cols.append(cc.ravel())
        vals.append(me.ravel())
    n = dofs.n_dofs
    return sparse_dm(np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), n, n)


def point_matrix(dofs: DofMap, x: float, what: str = "at") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(element dofs, S, S_X) at the centreline point X = ``x``: r = S q_e, r_X = S_X q_e."""
    beam = dofs.beam
    e, xi = beam.locate(x, what)
    vals = shape_values(beam.element, beam.geom, xi)
    return dofs.element_dofs()[e], expand(vals[0], beam.dim), expand(vals[1], beam.dim)
