"""Element kernels: the strain energy of one element as a casadi graph, and its AD derivatives.

``U_e(q_e, geom, mat) = sum_gp w_gp psi(E(F_gp)) L h w`` with ``F = [r_X r_Y (r_Z)]`` from the shape
functions, the Green–Lagrange strain ``E`` and the law's energy density ``psi = 1/2 eps^T D eps``.
Geometry ``geom = [L, h, w]`` and material ``mat = [E, nu, k_s]`` are symbolic inputs: one kernel per
(element, law) serves every mesh, section, material and load step.  Gradient and Hessian are taken here,
at element level, so that assembly only scatters.
"""

from __future__ import annotations

from functools import cache

import casadi as ca

from .elements.base import Element
from .materials import Law, elasticity_matrix, voigt_strain
from .quadrature import tensor_rule
from .shapes import shape_function


def deformation_gradient(element: Element, q, xi, y, z, geom):
    """F = [r_X, r_Y(, r_Z)] at a point, for element coordinates ``q`` (node-major)."""
    _, s_x, s_y, s_z = shape_function(element)(xi, y, z, geom)
    qm = ca.reshape(q, element.dim, element.n_shape)
    cols = [s_x, s_y, s_z][: element.dim]
    return qm @ ca.vertcat(*cols).T


def energy_density_at(element: Element, law: Law, q, xi, y, z, geom, mat):
    D = elasticity_matrix(law, mat)
    eps = voigt_strain(deformation_gradient(element, q, xi, y, z, geom))
    return 0.5 * ca.dot(eps, D @ eps)


def _check_law(element: Element, law: Law) -> None:
    if law.dim != element.dim:
        raise ValueError(
            f"law: {law.value!r} is for {law.dim}D elements; element {element.name!r} is {element.dim}D"
        )


@cache
def strain_energy(element: Element, law: Law, quadrature: tuple[int, ...] | None = None) -> ca.Function:
    """``U(q, geom, mat) -> energy`` of one element (SX graph, built once per element, law and rule)."""
    _check_law(element, law)
    q = ca.SX.sym("q", element.n_dofs)
    geom = ca.SX.sym("geom", 3)
    mat = ca.SX.sym("mat", 3)
    pts, wts = tensor_rule(quadrature or element.quadrature)
    length, height, width = geom[0], geom[1], geom[2]
    energy = 0
    for (xi, eta, zeta), wt in zip(pts, wts):
        energy += wt * energy_density_at(element, law, q, xi, eta * height, zeta * width, geom, mat)
    energy *= length * height * width
    return ca.Function(f"U_{element.name}_{law.value}", [q, geom, mat], [energy],
                       ["q", "geom", "mat"], ["U"])


@cache
def energy_derivatives(element: Element, law: Law, quadrature: tuple[int, ...] | None = None) -> ca.Function:
    """``(q, geom, mat) -> (U, grad U, hess U)`` of one element; Hessian dense and symmetric."""
    U = strain_energy(element, law, quadrature)
    q = ca.SX.sym("q", element.n_dofs)
    geom = ca.SX.sym("geom", 3)
    mat = ca.SX.sym("mat", 3)
    energy = U(q, geom, mat)
    hess, grad = ca.hessian(energy, q)
    return ca.Function(f"dU_{element.name}_{law.value}", [q, geom, mat], [energy, grad, ca.densify(hess)],
                       ["q", "geom", "mat"], ["U", "grad", "hess"])
