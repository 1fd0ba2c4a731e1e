"""Strain energy densities: the continuum one of the paper, and those of the elements that go beyond it.

An energy density is ``density(field, law, mat) -> psi`` (energy per reference volume) evaluated at each
quadrature point of the element; ``mat = [E, nu, k_s]`` is symbolic.

* :func:`continuum` — St. Venant–Kirchhoff on the full Green–Lagrange strain (paper Eqs. 14–17).
* :func:`assumed_strain` — the same law with chosen strain components replaced by their values sampled at
  a few axial stations and interpolated (assumed natural strains).  Sampling eps_y at the nodes removes the
  spurious thickness strain that the linear interpolation of a rotating r_Y creates inside an element;
  sampling gamma_xy at the element centre removes the shear constraint between the quadratic rotation of
  r_X and the linear one of r_Y.  Green strains at any point are invariant under rigid motions, so the
  element stays objective.
* :func:`euler_bernoulli` — the cable: axial strain and curvature of the centreline only,
  ``psi A = EA eps^2 / 2 + EI kappa^2 / 2`` with ``eps = (|r_X|^2 - 1) / 2`` and
  ``kappa = (r_X x r_XX) / |r_X|^3``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca

from .fields import PointField
from .materials import Law, elasticity_matrix, voigt_strain

Density = Callable[[PointField, Law, ca.SX], ca.SX]

# Voigt component names per dimension
COMPONENTS = {2: ("eps_x", "eps_y", "gamma_xy"), 3: ("eps_x", "eps_y", "eps_z", "gamma_yz", "gamma_xz", "gamma_xy")}


def continuum(field: PointField, law: Law, mat) -> ca.SX:
    eps = voigt_strain(field.displacement_gradient())
    return 0.5 * ca.dot(eps, elasticity_matrix(law, mat) @ eps)


def _lagrange(stations: Sequence[float], xi):
    """Lagrange basis through ``stations`` evaluated at ``xi``."""
    basis = []
    for i, si in enumerate(stations):
        b = 1.0
        for j, sj in enumerate(stations):
            if j != i:
                b = b * (xi - sj) / (si - sj)
        basis.append(b)
    return basis


@dataclass(frozen=True)
class AssumedStrain:
    """A strain component replaced by its interpolation through samples at axial stations ``stations``."""

    component: str
    stations: tuple[float, ...]


def assumed_strain(*rules: AssumedStrain) -> Density:
    """An energy density with the given assumed strain components (see the module documentation)."""

    def density(field: PointField, law: Law, mat) -> ca.SX:
        names = COMPONENTS[field.element.dim]
        eps = voigt_strain(field.displacement_gradient())
        comps = [eps[i] for i in range(eps.numel())]
        for rule in rules:
            k = names.index(rule.component)
            samples = [voigt_strain(field.displacement_gradient(xi=s))[k] for s in rule.stations]
            comps[k] = sum(b * s for b, s in zip(_lagrange(rule.stations, field.xi), samples, strict=True))
        e = ca.vertcat(*comps)
        return 0.5 * ca.dot(e, elasticity_matrix(law, mat) @ e)

    density.rules = rules  # type: ignore[attr-defined]
    return density


def euler_bernoulli(field: PointField, law: Law, mat) -> ca.SX:
    """Axial + bending energy per unit volume of a shear-rigid planar centreline (h = section height)."""
    E = mat[0]
    height = field.geom[1]
    r_x = ca.vertcat(1, 0) + field.derivative(1, 0, 0)
    r_xx = field.derivative(2, 0, 0)
    eps = 0.5 * (ca.dot(r_x, r_x) - 1)
    norm2 = ca.dot(r_x, r_x)
    kappa = (r_x[0] * r_xx[1] - r_x[1] * r_xx[0]) / (norm2 * ca.sqrt(norm2))
    return 0.5 * E * eps**2 + 0.5 * E * height**2 / 12 * kappa**2


@dataclass(frozen=True)
class EnhancedMode:
    """One enhanced strain mode: ``component`` += alpha * (section coordinate ``along``) * N(xi), with
    N = 1 - xi or xi (``node`` 0 or 1).  The modes are odd in the section coordinate, so they integrate to
    zero over the element (the patch test holds)."""

    component: str
    along: str  # "Y" or "Z"
    node: int


def enhanced_strain(*modes: EnhancedMode):
    """An element energy with enhanced assumed strains condensed at element level (EAS).

    Per Gauss point the strain is ``eps(q) + G alpha``; the energy is quadratic in the internal parameters
    alpha, ``U = U0 + alpha . b + alpha . A alpha / 2``, so their condensation is exact and explicit:
    ``U(q) = U0 - b . A^-1 b / 2``.  Green strains and alpha are frame-indifferent, so the element keeps
    rigid-motion invariance; the derivatives follow by AD.
    """

    def energy(element, law: Law, u, geom, mat, points, weights) -> ca.SX:
        names = COMPONENTS[element.dim]
        D = elasticity_matrix(law, mat)
        length, height, width = geom[0], geom[1], geom[2]
        n = len(modes)
        A = ca.SX.zeros(n, n)
        b = ca.SX.zeros(n, 1)
        U0 = 0
        for (xi, eta, zeta), wt in zip(points, weights, strict=True):
            y, z = eta * height, zeta * width
            field = PointField(element, u, xi, y, z, geom)
            eps = voigt_strain(field.displacement_gradient())
            G = ca.SX.zeros(len(names), n)
            for j, m in enumerate(modes):
                s = y if m.along == "Y" else z
                G[names.index(m.component), j] = s * ((1 - xi) if m.node == 0 else xi)
            De = D @ eps
            U0 += wt * 0.5 * ca.dot(eps, De)
            b += wt * (G.T @ De)
            A += wt * (G.T @ D @ G)
        vol = length * height * width
        return vol * (U0 - 0.5 * ca.dot(b, ca.solve(A, b)))

    energy.modes = modes  # type: ignore[attr-defined]
    return energy
