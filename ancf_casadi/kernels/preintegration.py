"""Pre-integrated element kernels: St. Venant–Kirchhoff on the Green strain as a quartic in the coordinates.

With ``H = sum_a u_a grad(s_a)^T`` (``u_a`` the nodal vector of shape function ``a``) the Green strain
``(H + H^T + H^T H) / 2`` is linear in ``u`` plus linear in the distinct Gram products ``g_ab = u_a . u_b``,
so the element energy is a quadratic form in ``z = [u; g(u)]`` whose matrix is integrated once per element
type (as Chrono's pre-integrated ANCF elements do); forces and tangents then need no sum over the Gauss
points (125 for the spatial 5x5x5 rules).

Geometry and material stay symbolic inputs, as in :mod:`ancf_casadi.kernels.kernel`:

* Geometry.  Every shape function of the continuum elements here is a monomial ``c_a = L^p h^q w^r`` times a
  function ``phi_a`` of the normalised coordinates ``(xi, Y/h, Z/w)`` (checked numerically per element,
  :func:`shape_scaling`).  Then ``H_ij = r_j (H~)_ij`` with ``r = (1/L, 1/h, 1/w)`` and ``u~_a = c_a u_a``, and
  each Voigt strain component ``(j, k)`` is ``r_j r_k`` times a fixed linear function of
  ``z = [u^, g(u~)]``, ``u^_(a,i) = l_i u~_(a,i)`` (``l = (L, h, w)``).  The matrices are integrated once on
  the unit element; per call the geometry enters through dof scalings and a few scalar factors.
* Material.  The energy density ``1/2 eps^T D eps`` is linear in the entries of ``D``: one matrix per
  structurally nonzero entry ``D_pq`` (p <= q) of the law (4 planar, 9 spatial), combined per call with the
  scalar coefficients ``L h w r_p r_q D_pq(mat)``.

Both kernels sum over the same Gauss rule, so the pre-integrated one equals the Gauss-point kernel to
round-off (but see :class:`Integration` for the precision of energy and gradient on a rotating beam, and
why ``auto`` pre-integrates the tangent only).  The Hessian is written in closed form,
``J^T K J + (dU/dg) . d2g/du2`` with ``J = dz/du`` linear in ``u`` (AD of the quartic gives a larger
graph).  Applies to the elements with the continuum density of
:mod:`ancf_casadi.kernels.energies` on a straight reference (not the cables, the assumed- or enhanced-strain
variants, nor a curved reference); :func:`select_kernel` picks it where it pays (``integration="auto"``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.kernel import Kernel, element_kernel, strain_energy
from ancf_casadi.kernels.materials import Law, Measure, elasticity_matrix
from ancf_casadi.kernels.quadrature import tensor_rule
from ancf_casadi.kernels.shapes import shape_derivative, shape_function

# Voigt components (j, k) in the order of materials.voigt_strain
_VOIGT = {2: ((0, 0), (1, 1), (0, 1)), 3: ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))}
_DROP = 1e-12  # |M_ij| below this times sqrt(M_ii M_jj) is quadrature round-off of an exact zero
# auto: pre-integrate the tangent where the Gauss rule has at least this many points, the spatial rules
# (there the closed-form Hessian is a fraction of the Gauss-point graph; for the planar elements the gain is
# small, not worth replacing their compiled libraries in the caches: benchmarks/bench_preintegration.py)
AUTO_MIN_POINTS = 45


class Integration(enum.Enum):
    """How the element kernel integrates: ``gauss`` everything at the Gauss points; ``preintegrated``
    energy, gradient and Hessian from the quartic form; ``preintegrated_tangent`` the Hessian from the
    quartic form, energy and gradient at the Gauss points; ``auto`` ``preintegrated_tangent`` where it
    applies and pays (:func:`pays`), else ``gauss``.

    Why the energy and gradient stay at the Gauss points: the quadratic form in ``z = [u, g(u)]`` sums
    terms of the size of the rotation that cancel down to the strain, so on a slender beam that rotates
    (rotation / strain ~ 1e2-1e4) the energy loses ``(rotation / strain)^2`` and the gradient ``rotation /
    strain`` of its relative precision, and IPOPT's line search needs more iterations near the solution
    (Table 3, ``shen``, 20 elements: 23 instead of 13).  The Gauss-point kernel squares the strain itself.
    The tangent only directs the Newton step: its relative error of 1e-12 at worst changes nothing.
    """

    GAUSS = "gauss"
    PREINTEGRATED = "preintegrated"
    PREINTEGRATED_TANGENT = "preintegrated_tangent"
    AUTO = "auto"

    @classmethod
    def parse(cls, value: Integration | str) -> Integration:
        if isinstance(value, Integration):
            return value
        try:
            return cls(value)
        except ValueError:
            known = ", ".join(m.value for m in cls)
            raise ValueError(f"integration: unknown integration {value!r}; known: {known}") from None


def shape_scaling(element: Element) -> np.ndarray | None:
    """Exponents ``(n_shape, 3)`` of ``L, h, w`` with ``s_a(xi, eta h, zeta w; L, h, w) = L^p h^q w^r
    phi_a(xi, eta, zeta)``, checked at random points and geometries; None if a shape function does not
    factor so."""
    return _shape_scaling(element)


@cache
def _shape_scaling(element: Element) -> np.ndarray | None:
    S = shape_function(element)
    rng = np.random.default_rng(12345)
    pts = [(rng.uniform(0, 1), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)) for _ in range(6)]

    def values(geom, point):
        xi, eta, zeta = point
        return np.asarray(S(xi, eta * geom[1], zeta * geom[2], ca.DM(geom))[0]).ravel()

    unit = np.array([values((1.0, 1.0, 1.0), p) for p in pts])  # (n_pts, n_shape)
    best = np.argmax(np.abs(unit), axis=0)
    if np.any(np.abs(unit[best, np.arange(unit.shape[1])]) < 1e-8):
        return None
    exps = np.zeros((unit.shape[1], 3))
    for k in range(3):
        geom = np.ones(3)
        geom[k] = 2.0
        ratio = np.array([values(geom, pts[b])[a] / unit[b, a] for a, b in enumerate(best)])
        if np.any(ratio <= 0):
            return None
        exps[:, k] = np.log2(ratio)
    if np.max(np.abs(exps - np.round(exps))) > 1e-9:
        return None
    exps = np.round(exps)
    for _ in range(3):  # the factorisation at random geometries and points
        geom = rng.uniform(0.3, 3.0, 3)
        scale = np.prod(geom[None, :] ** exps, axis=1)
        for p, ref in zip(pts, unit, strict=True):
            got = values(geom, p)
            if np.max(np.abs(got - scale * ref)) > 1e-12 * max(1.0, np.max(np.abs(got))):
                return None
    return exps


def applies(element: Element, law: Law, measure: Measure = Measure.GREEN, curved: bool = False) -> bool:
    """Whether the pre-integrated kernel represents ``element``'s energy under ``law`` exactly: the continuum
    St. Venant–Kirchhoff density on the Green strain, a straight reference, shape functions that factor into
    a geometry monomial and a function of the normalised coordinates."""
    return (
        element.energy_density is None
        and element.element_energy is None
        and measure is Measure.GREEN
        and not curved
        and law.dim == element.dim
        and shape_scaling(element) is not None
    )


def pays(element: Element, quadrature: tuple[int, ...] | None = None) -> bool:
    """Whether ``auto`` pre-integrates the tangent: where the Gauss rule is large (the crossover
    of ``benchmarks/bench_preintegration.py``)."""
    return int(np.prod(quadrature or element.quadrature)) >= AUTO_MIN_POINTS


def select_kernel(
    element: Element,
    law: Law,
    quadrature: tuple[int, ...] | None = None,
    measure: Measure = Measure.GREEN,
    curved: bool = False,
    integration: Integration | str = Integration.AUTO,
) -> Kernel:
    """The element kernel under ``integration`` (:class:`Integration`): ``gauss`` the Gauss-point kernel of
    :func:`~ancf_casadi.kernels.kernel.element_kernel`; ``preintegrated`` :func:`preintegrated_kernel`;
    ``preintegrated_tangent`` :func:`preintegrated_tangent_kernel`; ``auto`` the latter where it applies
    and :func:`pays`.  A curved reference, which the pre-integration does not represent, keeps the Gauss
    kernel; an element or law it does not apply to raises ValueError (``auto``: the Gauss kernel)."""
    mode = Integration.parse(integration)
    if mode is Integration.AUTO:
        auto = applies(element, law, measure, curved) and pays(element, quadrature)
        mode = Integration.PREINTEGRATED_TANGENT if auto else Integration.GAUSS
    if mode is Integration.GAUSS or curved:
        return element_kernel(element, law, quadrature, measure, curved)
    check_applies(element, law, measure)
    if mode is Integration.PREINTEGRATED:
        return preintegrated_kernel(element, law, quadrature)
    return preintegrated_tangent_kernel(element, law, quadrature)


def check_applies(element: Element, law: Law, measure: Measure = Measure.GREEN) -> None:
    """Raise a ValueError naming ``integration`` if the pre-integrated kernel does not apply."""
    if not applies(element, law, measure):
        raise ValueError(
            f"integration: 'preintegrated' applies to the continuum St. Venant–Kirchhoff elements on the Green "
            f"strain only; element {element.name!r} with measure {measure.value!r} has another energy "
            f"(use 'gauss' or 'auto')"
        )


@dataclass(frozen=True)
class Preintegrated:
    """The integrated matrices on the unit element: ``K = sum_c coef_c M_c`` over the classes ``c = (p, q)``
    of the elasticity matrix, each ``M_c`` over ``z = [u^, g]`` stored as its upper-triangle nonzeros
    ``rows, cols`` (shared by all classes) and values ``values[:, c]``."""

    exps: np.ndarray  # (n_shape, 3) geometry exponents of the shape functions
    pairs: tuple[tuple[int, int], ...]  # the distinct Gram products (a, b), a <= b
    classes: tuple[tuple[int, int], ...]  # (p, q), p <= q, with D_pq structurally nonzero
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray  # (nnz, n_classes)


def _strain_rows(element: Element, pts: np.ndarray, pairs) -> np.ndarray:
    """(n_pts, n_voigt, n + n_pairs): at each point, each normalised strain component as a linear function
    of ``z = [u^, g]``."""
    dim, ns, n = element.dim, element.n_shape, element.n_dofs
    m = len(pts)
    unit = ca.repmat(ca.DM.ones(3), 1, m)
    dphi = np.zeros((m, dim, ns))  # d phi_a / d(xi, eta, zeta)_j on the unit element
    for j in range(dim):
        order = tuple(1 if k == j else 0 for k in range(3))
        f = shape_derivative(element, order).map(m)
        vals = f(pts[:, 0].reshape(1, -1), pts[:, 1].reshape(1, -1), pts[:, 2].reshape(1, -1), unit)
        dphi[:, j, :] = np.asarray(vals).reshape(m, ns)
    a_idx = np.array([a for a, _ in pairs])
    b_idx = np.array([b for _, b in pairs])
    same = np.where(a_idx == b_idx, 0.5, 1.0)
    voigt = _VOIGT[dim]
    e = np.zeros((m, len(voigt), n + len(pairs)))
    for p, (j, k) in enumerate(voigt):
        e[:, p, j:n:dim] += dphi[:, k, :]  # H_jk: the j components of the nodal vectors
        if j != k:
            e[:, p, k:n:dim] += dphi[:, j, :]  # H_kj
        # (H^T H)_jk = sum_ab g_ab phi_a,j phi_b,k over the distinct pairs (g_aa once), halved in a normal strain
        sym = dphi[:, j, a_idx] * dphi[:, k, b_idx] + dphi[:, j, b_idx] * dphi[:, k, a_idx]
        e[:, p, n:] = (0.5 if j == k else 1.0) * same * sym
    return e


def _law_classes(law: Law) -> tuple[tuple[int, int], ...]:
    mat = ca.SX.sym("mat", 3)
    D = ca.Function("D", [mat], [elasticity_matrix(law, mat)])
    num = np.asarray(D(ca.DM([2.3, 0.27, 0.81])))
    return tuple((p, q) for p in range(num.shape[0]) for q in range(p, num.shape[0]) if num[p, q] != 0)


def preintegrate(element: Element, law: Law, quadrature: tuple[int, ...] | None = None) -> Preintegrated:
    """The matrices of the pre-integrated energy of ``element`` under ``law`` (numeric, once per element,
    law and rule)."""
    return _preintegrate(element, law, tuple(quadrature or element.quadrature))


@cache
def _preintegrate(element: Element, law: Law, quadrature: tuple[int, ...]) -> Preintegrated:
    check_applies(element, law)
    exps = shape_scaling(element)
    assert exps is not None
    ns = element.n_shape
    pairs = tuple((a, b) for a in range(ns) for b in range(a, ns))
    pts, wts = tensor_rule(quadrature)
    E = _strain_rows(element, pts, pairs)  # (n_pts, n_voigt, n_z)
    classes = _law_classes(law)
    mats = []
    for p, q in classes:
        M = np.einsum("k,ki,kj->ij", wts, E[:, p], E[:, q])
        mats.append(0.5 * (M + M.T))
    # drop the round-off of exact zeros, scale-free: against the diagonals of the classes' own squares
    diag = np.einsum("k,kpi->pi", wts, E**2)  # (n_voigt, n_z): int e_p,i^2
    keep = np.zeros(mats[0].shape, dtype=bool)
    for (p, q), M in zip(classes, mats, strict=True):
        bound = np.sqrt(np.outer(diag[p], diag[q]))
        bound = np.maximum(bound, bound.T)
        M[np.abs(M) <= _DROP * bound] = 0.0
        keep |= M != 0
    rows, cols = np.nonzero(np.triu(keep))
    values = np.stack([M[rows, cols] for M in mats], axis=1)
    return Preintegrated(exps, pairs, classes, rows, cols, values)


def preintegrated_kernel(element: Element, law: Law, quadrature: tuple[int, ...] | None = None) -> Kernel:
    """The pre-integrated :class:`~ancf_casadi.kernels.kernel.Kernel` of ``element`` under ``law``: the same
    Functions and inputs ``(u, geom, mat)`` as the Gauss-point kernel (built once per element, law, rule)."""
    return _preintegrated_kernel(element, law, tuple(quadrature or element.quadrature))


@cache
def _preintegrated_kernel(element: Element, law: Law, quadrature: tuple[int, ...]) -> Kernel:
    pre = preintegrate(element, law, quadrature)
    dim, ns, n = element.dim, element.n_shape, element.n_dofs
    voigt = _VOIGT[dim]
    u = ca.SX.sym("u", n)
    geom = ca.SX.sym("geom", 3)
    mat = ca.SX.sym("mat", 3)
    ell = [geom[0], geom[1], geom[2]]
    # dof scalings: u~ = c u, u^ = l_i c u
    c = [ca.SX(1) for _ in range(ns)]
    for a in range(ns):
        for k in range(3):
            e = int(pre.exps[a, k])
            if e:
                c[a] = c[a] * ell[k] ** e
    c_dof = ca.vertcat(*[c[a] for a in range(ns) for _ in range(dim)])
    s_dof = ca.vertcat(*[c[a] * ell[i] for a in range(ns) for i in range(dim)])
    ut = c_dof * u
    uh = s_dof * u
    nodal = ca.reshape(ut, dim, ns)
    g = ca.vertcat(*[ca.dot(nodal[:, a], nodal[:, b]) for a, b in pre.pairs])
    z = ca.vertcat(uh, g)
    nz = n + len(pre.pairs)
    # per-call coefficients of the classes: L h w r_p r_q D_pq (twice off the diagonal of D)
    D = elasticity_matrix(law, mat)
    vol = geom[0] * geom[1] * geom[2]
    coef = []
    for p, q in pre.classes:
        (j, k), (jj, kk) = voigt[p], voigt[q]
        coef.append((1 if p == q else 2) * vol * D[p, q] / (ell[j] * ell[k] * ell[jj] * ell[kk]))
    kvals = ca.mtimes(ca.DM(pre.values), ca.vertcat(*coef))  # the upper-triangle nonzeros of K
    K = _symmetric(kvals, pre.rows, pre.cols, nz)
    Kz = ca.mtimes(K, z)
    energy = 0.5 * ca.dot(z, Kz)
    alpha, beta = Kz[:n], Kz[n:]
    # d g / d u~ and the Gram products' second derivatives: B_ab = beta_ab (a != b), 2 beta_aa
    B = ca.SX(ns, ns)
    for m, (a, b) in enumerate(pre.pairs):
        if a == b:
            B[a, a] = 2 * beta[m]
        else:
            B[a, b] = beta[m]
            B[b, a] = beta[m]
    grad = s_dof * alpha + c_dof * ca.vec(ca.mtimes(nodal, B))
    Jg = ca.jacobian(g, u)  # linear in u (c-scaled), sparse: 2 dim entries a row
    Jz = ca.vertcat(ca.diag(s_dof), Jg)
    hess = _upper_product(Jz, ca.mtimes(K, Jz)) + ca.diag(c_dof) @ ca.kron(B, ca.SX.eye(dim)) @ ca.diag(c_dof)
    hess = ca.triu(hess) + ca.triu(hess, False).T  # exactly symmetric
    args, names = [u, geom, mat], ["u", "geom", "mat"]
    tag = f"{element.name}_{law.value}_pre"
    return Kernel(
        energy=ca.Function(f"U_{tag}", args, [energy], names, ["U"]),
        gradient=ca.Function(f"gU_{tag}", args, [energy, grad], names, ["U", "grad"]),
        hessian=ca.Function(f"hU_{tag}", args, [ca.densify(hess)], names, ["hess"]),
    )


def preintegrated_tangent_kernel(element: Element, law: Law, quadrature: tuple[int, ...] | None = None) -> Kernel:
    """The Gauss-point energy and gradient (the Functions of :func:`~ancf_casadi.kernels.kernel.element_kernel`, so
    that compiled libraries are shared) with the pre-integrated Hessian; the Gauss-point Hessian, the
    costly one, is never built."""
    return _tangent_kernel(element, law, tuple(quadrature) if quadrature else None)


@cache
def _tangent_kernel(element: Element, law: Law, quadrature: tuple[int, ...] | None) -> Kernel:
    hessian = preintegrated_kernel(element, law, quadrature).hessian
    U = strain_energy(element, law, quadrature, Measure.GREEN, False)
    u, geom, mat = ca.SX.sym("u", element.n_dofs), ca.SX.sym("geom", 3), ca.SX.sym("mat", 3)
    energy = U(u, geom, mat)
    # the graph and name of the Gauss kernel's gradient Function (the same serialisation: the same library)
    gradient = ca.Function(
        f"gU_{element.name}_{law.value}",
        [u, geom, mat],
        [energy, ca.gradient(energy, u)],
        ["u", "geom", "mat"],
        ["U", "grad"],
    )
    return Kernel(energy=U, gradient=gradient, hessian=hessian)


def _symmetric(vals: ca.SX, rows: np.ndarray, cols: np.ndarray, n: int) -> ca.SX:
    """The symmetric SX matrix with upper-triangle nonzeros ``vals`` at ``(rows, cols)``."""
    off = rows != cols
    r = np.concatenate([rows, cols[off]])
    cc = np.concatenate([cols, rows[off]])
    src = np.concatenate([np.arange(rows.size), np.nonzero(off)[0]])
    order = np.lexsort((r, cc))  # column-major
    r, cc, src = r[order], cc[order], src[order]
    colind = np.searchsorted(cc, np.arange(n + 1))
    sp = ca.Sparsity(n, n, colind.tolist(), r.tolist())
    return ca.SX(sp, vals[src.tolist()])


def _upper_product(J: ca.SX, P: ca.SX) -> ca.SX:
    """``J^T P`` for a symmetric product, from its upper triangle (exactly symmetric, half the work)."""
    n = J.size2()
    cols = [J[:, i] for i in range(n)]
    pcols = [P[:, j] for j in range(n)]
    rows, cc, vals = [], [], []
    for j in range(n):
        for i in range(j + 1):
            v = ca.dot(cols[i], pcols[j])
            rows.append(i)
            cc.append(j)
            vals.append(v)
            if i != j:
                rows.append(j)
                cc.append(i)
                vals.append(v)
    return ca.SX.triplet(rows, cc, ca.vertcat(*vals), n, n)
