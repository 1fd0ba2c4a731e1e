"""The planar cable's element energy, gradient and Hessian in numpy at any float precision.

An independent evaluation of the ``cable`` kernel (Green measure, straight reference:
``psi A = EA eps^2 / 2 + EI kappa^2 / 2``, ``eps = (|r_X|^2 - 1) / 2``, ``kappa = (r_X x r_XX) / |r_X|^3``, the
element's Gauss rule), written by hand with the chain rule, vectorised over the elements, for
``dtype=np.longdouble`` (64-bit significand on x86: three digits more than double).  The centreline
derivatives are formed from the chord ``d = p2 - p1`` and the nodal slopes, so that no sum of terms of size
``|p| / l_e^2`` cancels to the curvature (:mod:`ancf_casadi.kernels.energies`).  Used to measure where the double
kernels and the assembly lose digits (``benchmarks/bench_precision.py``) and in the tests.
"""

from __future__ import annotations

import numpy as np

from ancf_casadi.kernels.materials import Measure
from ancf_casadi.kernels.quadrature import tensor_rule
from ancf_casadi.model.loads import Gravity, PointForce

_J = np.array([[0.0, 1.0], [-1.0, 0.0]])  # c = r_x^T J r_xx = r_x[0] r_xx[1] - r_x[1] r_xx[0]


def _rows(xi: np.ndarray, length, dtype):
    """(B1, B2): (n_points, 2, 8) maps of the element displacements to u_X and u_XX at ``xi``."""
    xi = xi.astype(dtype)
    length = dtype(length)
    a = np.stack([-6 * xi * (1 - xi) / length, 1 - 4 * xi + 3 * xi**2, 6 * xi * (1 - xi) / length, 3 * xi**2 - 2 * xi])
    b = np.stack([-(6 - 12 * xi) / length**2, (6 * xi - 4) / length, (6 - 12 * xi) / length**2, (6 * xi - 2) / length])
    eye = np.eye(2, dtype=dtype)
    b1 = np.einsum("kg,ij->gikj", a, eye).reshape(len(xi), 2, 8)
    b2 = np.einsum("kg,ij->gikj", b, eye).reshape(len(xi), 2, 8)
    return b1, b2


def _centreline(ue: np.ndarray, xi: np.ndarray, length, dtype):
    """u_X and u_XX (n_el, n_points, 2) from the chord and the slopes (no cancellation of positions)."""
    d = ue[:, 4:6] - ue[:, 0:2]
    t1, t2 = ue[:, 2:4], ue[:, 6:8]
    xi = xi.astype(dtype)[None, :, None]
    length = dtype(length)
    ux = 6 * xi * (1 - xi) / length * d[:, None] + (1 - 4 * xi + 3 * xi**2) * t1[:, None]
    ux = ux + (3 * xi**2 - 2 * xi) * t2[:, None]
    uxx = (6 - 12 * xi) / length**2 * (d[:, None] - length * (t1 + t2)[:, None] / 2) + ((t2 - t1) / length)[:, None]
    return ux, uxx


def cable_element(ue, geom, mat, dtype=np.longdouble, hessian: bool = True, quadrature: tuple[int, ...] = (5, 1)):
    """(energy (n_el,), gradient (n_el, 8), Hessian (n_el, 8, 8) or None) of planar ``cable`` elements with
    displacements ``ue`` (n_el, 8) from the straight reference, ``geom = [l_e, h, w]``, ``mat = [E, ...]``,
    evaluated in ``dtype``."""
    ue = np.asarray(ue).astype(dtype)
    length, height, width = (dtype(g) for g in geom)
    young = dtype(mat[0])
    pts, wts = tensor_rule(quadrature)
    xi, wt = pts[:, 0], wts.astype(dtype)
    b1, b2 = _rows(xi, length, dtype)
    ux, uxx = _centreline(ue, xi, length, dtype)
    rx = ux.copy()
    rx[..., 0] += 1
    jj = _J.astype(dtype)
    n2 = (rx * rx).sum(axis=2)
    eps = (2 * ux[..., 0] + (ux * ux).sum(axis=2)) / 2  # (|r_x|^2 - 1) / 2 without cancellation
    c = rx[..., 0] * uxx[..., 1] - rx[..., 1] * uxx[..., 0]
    inv = 1 / n2
    p32 = inv / np.sqrt(n2)  # n2^-1.5, n2^-2.5, n2^-3.5 without pow
    p52, p72 = p32 * inv, p32 * inv * inv
    kap = c * p32
    ea, ei = young * height * width, young * height**3 * width / 12
    vol = length * wt  # the Gauss weights times the element length
    energy = ((ea * eps**2 + ei * kap**2) / 2 * vol).sum(axis=1)
    # d eps / du and d c / du: the maps are Kronecker products [a_k I] and [b_k I], so the vectors are products
    a, b = b1[:, 0, 0::2], b2[:, 0, 0::2]  # (n_points, 4): the scalar coefficients of the four shape functions
    deps = (a[None, :, :, None] * rx[:, :, None, :]).reshape(len(ue), len(xi), 8)
    j_uxx = np.stack([uxx[..., 1], -uxx[..., 0]], axis=-1)  # J r_xx
    jt_rx = np.stack([-rx[..., 1], rx[..., 0]], axis=-1)  # J^T r_x
    dc = (a[None, :, :, None] * j_uxx[:, :, None, :] + b[None, :, :, None] * jt_rx[:, :, None, :]).reshape(deps.shape)
    dn = 2 * deps
    dkap = p32[..., None] * dc - 1.5 * (c * p52)[..., None] * dn
    grad = np.einsum("g,egk->ek", vol, ea * eps[..., None] * deps + ei * kap[..., None] * dkap)
    if not hessian:
        return energy, grad, None
    # the Hessian as per-point scalars times constant matrices plus three outer products (dn = 2 deps)
    d2eps = np.einsum("gik,gil->gkl", b1, b1)  # per point, the same for all elements
    d2c = np.einsum("gik,ij,gjl->gkl", b1, jj, b2)
    d2c = d2c + np.swapaxes(d2c, 1, 2)
    w_ei = vol * ei * kap
    n_el, n_pt = eps.shape

    def weighted(w, mats):  # sum_g w[e, g] mats[g]
        return (w @ mats.reshape(n_pt, 64)).reshape(n_el, 8, 8)

    def outer(a, b):  # sum_g a[e, g, :] b[e, g, :]^T
        return np.matmul(np.swapaxes(a, 1, 2), b)

    hess = weighted(vol * ea * eps - 3 * w_ei * c * p52, d2eps) + weighted(w_ei * p32, d2c)
    hess += outer((vol * ea + 15 * w_ei * c * p72)[..., None] * deps, deps)
    mixed = outer((-3 * w_ei * p52)[..., None] * dc, deps)
    hess += mixed + np.swapaxes(mixed, 1, 2)
    hess += outer((vol * ei)[..., None] * dkap, dkap)
    return energy, grad, hess


def assemble(element_dofs: np.ndarray, values: np.ndarray, n_dofs: int) -> np.ndarray:
    """Scatter element vectors (n_el, 8) into a global vector of ``n_dofs``, in the values' dtype."""
    out = np.zeros(n_dofs, dtype=values.dtype)
    np.add.at(out, element_dofs.ravel(), values.ravel())
    return out


def tangent_product(element_dofs: np.ndarray, hess: np.ndarray, v: np.ndarray, n_dofs: int) -> np.ndarray:
    """``K v`` from the element Hessians (n_el, 8, 8) without forming K, in the Hessians' dtype."""
    ve = np.asarray(v).astype(hess.dtype)[element_dofs]
    return assemble(element_dofs, np.einsum("ekl,el->ek", hess, ve), n_dofs)


def cable_hessian(ue, geom, mat, dtype=np.longdouble) -> np.ndarray:
    """The element Hessians (n_el, 8, 8) alone (:func:`cable_element`)."""
    return cable_element(ue, geom, mat, dtype)[2]


def covers(model) -> bool:
    """Whether the element Hessians evaluated here make the whole tangent of ``model``: one member of the planar
    ``cable`` on the straight reference, the Green measure, Gauss kernels, dead loads (no load tangent), no
    joints.  Where they do, :mod:`ancf_casadi.solvers.refine` refines the Newton step against them."""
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
