"""Element kernels: the strain energy of one element as a casadi graph, and its AD derivatives.

``U_e(u_e, geom, mat) = sum_gp w_gp psi(E(H_gp)) L h w`` for the nodal displacements ``u_e`` from the
straight reference (where F = I): ``H = [u_X u_Y (u_Z)]`` from the shape functions, the Green–Lagrange
strain ``E = (H + H^T + H^T H) / 2`` (Eq. 17 without the cancellation of ``|r_X|^2 - 1``, so round-off
scales with the strain, not with the modulus) and the law's energy density ``psi = 1/2 eps^T D eps``.
Geometry ``geom = [L, h, w]`` and material ``mat = [E, nu, k_s]`` are symbolic inputs: one kernel per
(element, law) serves every mesh, section, material and load step.  Gradient and Hessian are taken here,
at element level, so that assembly only scatters.

On a curved reference (``curved=True``) the kernels take a fourth input ``ref``, the element's reference
nodal coordinates (numeric data, mapped over the mesh with the displacements): the strain is measured from
that reference in its local frame and the volume is the reference's (:mod:`ancf_casadi.kernels.fields`).  The
straight beam along X keeps the three-input kernels.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.energies import check_measure, continuum
from ancf_casadi.kernels.fields import PointField
from ancf_casadi.kernels.materials import Law, Measure
from ancf_casadi.kernels.quadrature import tensor_rule


def energy_density_at(element: Element, law: Law, u, xi, y, z, geom, mat, measure: Measure = Measure.GREEN, ref=None):
    """psi at a point for nodal displacements ``u`` from the reference (straight: F = I + H; ``ref`` the
    curved reference's coordinates), by the element's own energy density (the continuum one unless it
    declares another) under ``measure``; with ``ref``, also the volume factor."""
    density = element.energy_density or continuum
    extra = {} if measure is Measure.GREEN else {"measure": measure}
    field = PointField(element, u, xi, y, z, geom, ref)
    psi = density(field, law, mat, **extra)
    return psi if ref is None else psi * field.volume_factor()


def _check_law(element: Element, law: Law) -> None:
    if law.dim != element.dim:
        raise ValueError(f"law: {law.value!r} is for {law.dim}D elements; element {element.name!r} is {element.dim}D")


def _tag(element: Element, law: Law, measure: Measure, curved: bool) -> str:
    return (
        f"{element.name}_{law.value}"
        + ("" if measure is Measure.GREEN else f"_{measure.value}")
        + ("_curved" if curved else "")
    )


@cache
def strain_energy(
    element: Element,
    law: Law,
    quadrature: tuple[int, ...] | None = None,
    measure: Measure = Measure.GREEN,
    curved: bool = False,
) -> ca.Function:
    """``U(u, geom, mat) -> energy`` of one element (SX graph, built once per element, law, rule, measure);
    ``curved``: ``U(u, geom, mat, ref)`` on the reference ``ref`` (the element's reference coordinates)."""
    _check_law(element, law)
    check_measure(element, measure)
    q = ca.SX.sym("u", element.n_dofs)
    geom = ca.SX.sym("geom", 3)
    mat = ca.SX.sym("mat", 3)
    ref = ca.SX.sym("ref", element.n_dofs) if curved else None
    pts, wts = tensor_rule(quadrature or element.quadrature)
    length, height, width = geom[0], geom[1], geom[2]
    if element.element_energy is not None:
        extra = {} if ref is None else {"ref": ref}
        energy = element.element_energy(element, law, q, geom, mat, pts, wts, **extra)
    else:
        energy = 0
        for (xi, eta, zeta), wt in zip(pts, wts, strict=True):
            energy += wt * energy_density_at(element, law, q, xi, eta * height, zeta * width, geom, mat, measure, ref)
        energy *= length * height * width
    args, names = [q, geom, mat], ["u", "geom", "mat"]
    if ref is not None:
        args, names = [*args, ref], [*names, "ref"]
    name = f"U_{element.name}_{law.value}" + ("" if measure is Measure.GREEN else f"_{measure.value}")
    return ca.Function(name + ("_curved" if curved else ""), args, [energy], names, ["U"])


@dataclass(frozen=True)
class Kernel:
    """The element's energy graphs, each an SX Function of ``(u, geom, mat)``, built from one expression.

    Separate Functions for the energy, the gradient and the Hessian, so that evaluating the energy (in a
    line search, say) does not pay for the Hessian.
    """

    energy: ca.Function  # -> U
    gradient: ca.Function  # -> (U, grad)
    hessian: ca.Function  # -> hess (dense, symmetric)


def element_kernel(
    element: Element,
    law: Law,
    quadrature: tuple[int, ...] | None = None,
    measure: Measure = Measure.GREEN,
    curved: bool = False,
) -> Kernel:
    """The :class:`Kernel` of ``element`` under ``law`` (built once per element, law, rule, measure and
    reference kind); ``curved``: the Functions take ``(u, geom, mat, ref)``."""
    return _element_kernel(element, law, quadrature, measure, curved)


@cache
def _element_kernel(
    element: Element, law: Law, quadrature: tuple[int, ...] | None, measure: Measure, curved: bool = False
) -> Kernel:
    U = strain_energy(element, law, quadrature, measure, curved)
    u = ca.SX.sym("u", element.n_dofs)
    geom = ca.SX.sym("geom", 3)
    mat = ca.SX.sym("mat", 3)
    args, names = [u, geom, mat], ["u", "geom", "mat"]
    if curved:
        args, names = [*args, ca.SX.sym("ref", element.n_dofs)], [*names, "ref"]
    energy = U(*args)
    hess, grad = ca.hessian(energy, u)
    tag = _tag(element, law, measure, curved)
    return Kernel(
        energy=U,
        gradient=ca.Function(f"gU_{tag}", args, [energy, grad], names, ["U", "grad"]),
        hessian=ca.Function(f"hU_{tag}", args, [ca.densify(hess)], names, ["hess"]),
    )


element_kernel.cache_info = _element_kernel.cache_info  # type: ignore[attr-defined]
