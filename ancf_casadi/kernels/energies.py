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
* :func:`euler_bernoulli`, :func:`euler_bernoulli_3d` — the planar and spatial cables: axial strain and
  curvature of the centreline only, ``psi A = EA eps^2 / 2 + EI kappa^2 / 2``, under one of two measures
  (:class:`~ancf_casadi.kernels.materials.Measure`):

  - ``green`` (default): ``eps = (|r_X|^2 - 1) / 2`` and ``kappa = |r_X x r_XX| / |r_X|^3`` (per deformed
    length).  The cable converges to the *Green rod*, the hyperelastic rod with stored energy
    ``EA ((lambda^2 - 1) / 2)^2 / 2 + EI (theta' / lambda)^2 / 2`` per reference length
    (``lambda = |r'|``, ``theta'`` the rotation per reference length): axial force
    ``lambda (EA (lambda^2 - 1) / 2 - m^2 / EI)``, moment ``m = EI theta' / lambda^2``.
  - ``reissner``: ``eps = |r_X| - 1`` and ``kappa = |r_X x r_XX| / |r_X|^2`` (per reference length): the
    extensible Reissner/Kirchhoff rod, axial force ``EA (lambda - 1)``, moment ``EI theta'``.

  The two agree to first order and differ at the order of the axial strain.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import casadi as ca

from ancf_casadi.kernels.fields import PointField
from ancf_casadi.kernels.materials import Law, Measure, elasticity_matrix, voigt_strain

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
            comps[k] = sum((b * s for b, s in zip(_lagrange(rule.stations, field.xi), samples, strict=True)), ca.SX(0))
        e = ca.vertcat(*comps)
        return 0.5 * ca.dot(e, elasticity_matrix(law, mat) @ e)

    density.rules = rules  # type: ignore[attr-defined]
    return density


def _chord_relative(field: PointField) -> PointField:
    """The field with the first node's position subtracted from both nodes' positions: the same derivatives
    (the position shape functions sum to one), formed from the chord ``p2 - p1`` (exact in floating point for
    neighbouring nodes) instead of sums of terms of size ``|p| / l_e^2`` that cancel to the curvature.

    Measured on the slender cantilever (``benchmarks/bench_precision.py``,
    tests/diagnostics/test_precision_cable.py): on 10^4 elements at the deformed state the element gradient was off
    by up to 4e-4 of its largest entry with the positions, 7e-8 from the chords; the Hessian entries 1e-13 and
    1e-15.  (The Newton step's own loss, the tangent's condition, is another matter:
    :mod:`ancf_casadi.solvers.refine`.)"""
    el = field.element
    dim = el.dim
    per_node = len(el.coordinates) * dim
    pos = [k for k, c in enumerate(el.parsed) if c.order == 0]
    if len(pos) != 1 or field.u.numel() != el.nodes * per_node:
        return field
    off = pos[0] * dim
    u = ca.vertcat(*[field.u[i] for i in range(field.u.numel())])
    p1 = u[off : off + dim]
    parts = []
    for node in range(el.nodes):
        base = node * per_node
        for k in range(per_node):
            i = base + k
            if off <= k < off + dim:
                parts.append(ca.SX(0) if node == 0 else u[i] - p1[k - off])
            else:
                parts.append(u[i])
    return replace(field, u=ca.vertcat(*parts))


def _cable_terms(u_x, r_x, cross_sq, measure: Measure):
    """(axial strain, squared curvature) of a centreline with tangent ``r_x = e_1 + u_x`` under ``measure``;
    ``cross_sq = |r_x x r_xx|^2``.  ``|r_x|^2 - 1 = 2 u_x[0] + |u_x|^2`` without the cancellation of the 1."""
    norm2 = ca.dot(r_x, r_x)
    dn2 = 2 * u_x[0] + ca.dot(u_x, u_x)
    if measure is Measure.REISSNER:
        # |r'| - 1 = (|r'|^2 - 1) / (|r'| + 1), curvature per reference length
        return dn2 / (1 + ca.sqrt(norm2)), cross_sq / norm2**2
    return 0.5 * dn2, cross_sq / norm2**3  # Green strain, curvature per deformed length


def _curved_cable(field: PointField, mat, measure: Measure, planar: bool) -> ca.SX:
    """The cable energy density on a curved reference r0 (per reference volume): stretch relative to
    ``|r0'|``, the rotation of the tangent per reference length less the reference's (planar: signed;
    spatial: the change of its magnitude)."""
    E, height = mat[0], field.geom[1]
    r0x, r0xx = field.reference_derivative(1, 0, 0), field.reference_derivative(2, 0, 0)
    rel = _chord_relative(field)
    dx = rel.derivative(1, 0, 0)
    r_x, r_xx = r0x + dx, r0xx + rel.derivative(2, 0, 0)
    n2, n02 = ca.dot(r_x, r_x), ca.dot(r0x, r0x)
    dn2 = ca.dot(dx, 2 * r0x + dx)  # n2 - n02 without cancellation
    if planar:
        c = r_x[0] * r_xx[1] - r_x[1] * r_xx[0]
        c0 = r0x[0] * r0xx[1] - r0x[1] * r0xx[0]
        turn = c / n2 - c0 / n02  # rotation per parametric length, less the reference's
        turn2 = turn**2
    else:
        # without a section the twist is free, so the bending strain is the change of the curvature's
        # magnitude: (|k| - |k0|)^2, the isotropic rod with GJ = 0 minimised over the twist; the straight
        # reference (k0 = 0) keeps the smooth |k|^2, a curvature through zero its (regularised) kink
        c, c0 = ca.cross(r_x, r_xx), ca.cross(r0x, r0xx)
        a, b = ca.dot(c, c) / n2**2, ca.dot(c0, c0) / n02**2
        turn2 = a + b - 2 * ca.if_else(b > 0, ca.sqrt(a * b + 1e-24 * b * b), 0)
    if measure is Measure.REISSNER:  # |r'| / |r0'| - 1 and the turn per reference length
        eps = dn2 / (ca.sqrt(n02) * (ca.sqrt(n2) + ca.sqrt(n02)))
        kappa2 = turn2 / n02
    else:  # Green strain of the stretch, the turn per deformed length (the Green rod)
        eps = 0.5 * dn2 / n02
        kappa2 = turn2 / n2
    return 0.5 * E * eps**2 + 0.5 * E * height**2 / 12 * kappa2


def euler_bernoulli(field: PointField, law: Law, mat, measure: Measure = Measure.GREEN) -> ca.SX:
    """Axial + bending energy per unit volume of a shear-rigid planar centreline (h = section height)."""
    if field.ref is not None:
        return _curved_cable(field, mat, measure, planar=True)
    E = mat[0]
    height = field.geom[1]
    rel = _chord_relative(field)
    u_x = rel.derivative(1, 0, 0)
    r_x = ca.vertcat(1, 0) + u_x
    r_xx = rel.derivative(2, 0, 0)
    if measure is Measure.GREEN:  # signed curvature (the paper's expression), strain without cancellation
        eps = u_x[0] + 0.5 * ca.dot(u_x, u_x)
        norm2 = ca.dot(r_x, r_x)
        kappa = (r_x[0] * r_xx[1] - r_x[1] * r_xx[0]) / (norm2 * ca.sqrt(norm2))
        return 0.5 * E * eps**2 + 0.5 * E * height**2 / 12 * kappa**2
    eps, kappa2 = _cable_terms(u_x, r_x, (r_x[0] * r_xx[1] - r_x[1] * r_xx[0]) ** 2, measure)
    return 0.5 * E * eps**2 + 0.5 * E * height**2 / 12 * kappa2


def euler_bernoulli_3d(field: PointField, law: Law, mat, measure: Measure = Measure.GREEN) -> ca.SX:
    """Axial + bending energy per unit volume of a shear-rigid spatial centreline without torsion.

    ``psi A = EA eps^2 / 2 + EI |kappa|^2 / 2`` with the curvature vector's magnitude from
    ``|r_X x r_XX|^2`` (smooth where the curvature vanishes) and ``I = w h^3 / 12``, the stiffness of
    bending in the X–Y plane, so that an in-plane load reproduces the planar cable.  A centreline has no
    section orientation: only the magnitude of the curvature is frame-indifferent, so the bending is
    isotropic (exact for sections with I_y = I_z; for a rectangle bent out of the X–Y plane the stiffness
    is E w h^3 / 12, not E h w^3 / 12).
    """
    if field.ref is not None:
        return _curved_cable(field, mat, measure, planar=False)
    E = mat[0]
    height = field.geom[1]
    rel = _chord_relative(field)
    u_x = rel.derivative(1, 0, 0)
    r_x = ca.vertcat(1, 0, 0) + u_x
    r_xx = rel.derivative(2, 0, 0)
    c = ca.cross(r_x, r_xx)
    eps, kappa2 = _cable_terms(u_x, r_x, ca.dot(c, c), measure)
    return 0.5 * E * eps**2 + 0.5 * E * height**2 / 12 * kappa2


euler_bernoulli.measures = tuple(Measure)  # type: ignore[attr-defined]
euler_bernoulli_3d.measures = tuple(Measure)  # type: ignore[attr-defined]


def measures_of(density: Callable | None) -> tuple[Measure, ...]:
    """The strain measures an energy density accepts (the continuum densities: Green only)."""
    return getattr(density, "measures", (Measure.GREEN,))


def check_measure(element, measure: Measure) -> None:
    """Raise a ValueError naming ``measure`` if ``element``'s energy does not offer ``measure``."""
    known = measures_of(element.energy_density)
    if measure not in known:
        raise ValueError(
            f"measure: {measure.value!r} applies to the cable elements only; element {element.name!r} uses "
            f"the Green–Lagrange strain (measure 'green')"
        )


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

    def energy(element, law: Law, u, geom, mat, points, weights, ref=None) -> ca.SX:
        names = COMPONENTS[element.dim]
        D = elasticity_matrix(law, mat)
        length, height, width = geom[0], geom[1], geom[2]
        n = len(modes)
        A = ca.SX.zeros(n, n)
        b = ca.SX.zeros(n, 1)
        U0 = 0
        for (xi, eta, zeta), wt in zip(points, weights, strict=True):
            y, z = eta * height, zeta * width
            field = PointField(element, u, xi, y, z, geom, ref)
            eps = voigt_strain(field.displacement_gradient())
            wt = wt * field.volume_factor()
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
