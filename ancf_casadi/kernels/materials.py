"""Linear elastic laws acting on the Green–Lagrange strain (St. Venant–Kirchhoff; paper Eqs. 14–17).

Each law is a frozen dataclass; its elasticity matrix is built from a parameter vector ``[E, nu, k_s]`` so
that one element graph serves any material of that law (the parameters are symbolic inputs).
Strains are in Voigt form with engineering shears: planar ``(eps_x, eps_y, gamma_xy)``, spatial
``(eps_x, eps_y, eps_z, gamma_yz, gamma_xz, gamma_xy)``.  The shear entries are multiplied by the shear
correction factor ``k_s`` (1 by default; :func:`paper_shear_factor` gives the value that reproduces the
paper's tables).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import casadi as ca


class Measure(enum.Enum):
    """The strain measures of the cables (:mod:`ancf_casadi.kernels.energies`); the continuum elements use the
    Green–Lagrange strain of the paper and accept only ``GREEN``."""

    GREEN = "green"  # eps = (|r'|^2 - 1) / 2, curvature per deformed length |r' x r''| / |r'|^3
    REISSNER = "reissner"  # eps = |r'| - 1, curvature per reference length |r' x r''| / |r'|^2


class Law(enum.Enum):
    PLANE_STRESS = "plane_stress"
    PLANE_STRAIN = "plane_strain"
    ISOTROPIC = "isotropic"

    @property
    def dim(self) -> int:
        return 3 if self is Law.ISOTROPIC else 2


def _check_finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def paper_shear_factor(nu: float) -> float:
    """Timoshenko's factor for a rectangle, 10(1+nu)/(12+11nu): the paper's (unstated) choice.

    ``nu`` must be a Poisson's ratio of an isotropic material, in (-1, 0.5) as for :class:`Material`
    (the formula's pole at -12/11 and its zero at -1 lie outside).
    """
    v = _check_finite("nu", nu)
    if not -1.0 < v < 0.5:
        raise ValueError(f"nu: Poisson's ratio must lie in (-1, 0.5), got {nu}")
    return 10.0 * (1.0 + v) / (12.0 + 11.0 * v)


@dataclass(frozen=True)
class Material:
    """An isotropic St. Venant–Kirchhoff material.

    Args:
        law: plane stress, plane strain (planar elements) or 3D isotropic (spatial elements).
        E: Young's modulus (Pa), > 0.
        nu: Poisson's ratio, in (-1, 0.5).
        density: mass density (kg/m^3), needed for gravity and dynamics.
        shear_factor: multiplies the shear moduli; ``paper_shear_factor(nu)`` reproduces the paper.
        measure: the strain measure of the cable elements (``"green"`` or ``"reissner"``).  ``green``
            (the default) is the Green axial strain with the curvature per deformed length, the cable of
            the ANCF literature and the one the paper's tables are reproduced with; ``reissner`` is the
            extensible Reissner/Kirchhoff rod (axial force EA(|r'| - 1), moment EI times the curvature per
            reference length), as in Exudyn's cable.  The two differ at the order of the axial strain.
            The continuum elements accept only ``green``; the model rejects ``reissner`` for them.
    """

    law: Law
    E: float
    nu: float
    density: float | None = None
    shear_factor: float = 1.0
    measure: Measure = Measure.GREEN

    def __post_init__(self) -> None:
        if not isinstance(self.law, Law):
            try:
                object.__setattr__(self, "law", Law(self.law))
            except ValueError:
                known = ", ".join(m.value for m in Law)
                raise ValueError(f"law: unknown material law {self.law!r}; known: {known}") from None
        E = _check_finite("E", self.E)
        nu = _check_finite("nu", self.nu)
        if E <= 0:
            raise ValueError(f"E: Young's modulus must be positive, got {self.E}")
        if not -1.0 < nu < 0.5:
            raise ValueError(f"nu: Poisson's ratio must lie in (-1, 0.5), got {self.nu}")
        if self.density is not None:
            rho = _check_finite("density", self.density)
            if rho <= 0:
                raise ValueError(f"density: must be positive, got {self.density}")
        if not isinstance(self.measure, Measure):
            try:
                object.__setattr__(self, "measure", Measure(self.measure))
            except (ValueError, TypeError):
                known = ", ".join(m.value for m in Measure)
                raise ValueError(f"measure: unknown strain measure {self.measure!r}; known: {known}") from None
        ks = _check_finite("shear_factor", self.shear_factor)
        if ks <= 0:
            raise ValueError(f"shear_factor: must be positive, got {self.shear_factor}")

    @property
    def params(self) -> list[float]:
        """The parameter vector ``[E, nu, k_s]`` fed to the element graphs."""
        return [float(self.E), float(self.nu), float(self.shear_factor)]

    @property
    def lame(self) -> tuple[float, float]:
        E, nu = self.E, self.nu
        return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))

    def with_params(self, **changes) -> Material:
        values = {f: getattr(self, f) for f in ("law", "E", "nu", "density", "shear_factor", "measure")}
        values.update(changes)
        return Material(**values)


def plane_stress(E: float, nu: float, density: float | None = None, shear_factor: float = 1.0) -> Material:
    return Material(Law.PLANE_STRESS, E, nu, density, shear_factor)


def plane_strain(E: float, nu: float, density: float | None = None, shear_factor: float = 1.0) -> Material:
    return Material(Law.PLANE_STRAIN, E, nu, density, shear_factor)


def isotropic(E: float, nu: float, density: float | None = None, shear_factor: float = 1.0) -> Material:
    return Material(Law.ISOTROPIC, E, nu, density, shear_factor)


def elasticity_matrix(law: Law, params) -> ca.SX:
    """The Voigt elasticity matrix D of ``law`` for ``params = [E, nu, k_s]`` (paper Eqs. 15–16)."""
    E, nu, ks = params[0], params[1], params[2]
    if law is Law.PLANE_STRESS:
        c = E / (1 - nu**2)
        return ca.blockcat([[c, c * nu, 0], [c * nu, c, 0], [0, 0, ks * c * (1 - nu) / 2]])
    if law is Law.PLANE_STRAIN:
        c = E / ((1 + nu) * (1 - 2 * nu))
        return ca.blockcat([[c * (1 - nu), c * nu, 0], [c * nu, c * (1 - nu), 0], [0, 0, ks * c * (1 - 2 * nu) / 2]])
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    d = ca.SX.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            d[i, j] = lam + (2 * mu if i == j else 0)
        d[3 + i, 3 + i] = ks * mu
    return d


def voigt_strain(H) -> ca.SX:
    """Green–Lagrange strain ``(H + H^T + H^T H) / 2`` of the displacement gradient ``H = F - I``
    (dim x dim) in Voigt form with engineering shears (paper Eq. 17)."""
    G = H + H.T + H.T @ H  # = 2 E = F^T F - I
    if H.shape[0] == 2:
        return ca.vertcat(0.5 * G[0, 0], 0.5 * G[1, 1], G[0, 1])
    return ca.vertcat(0.5 * G[0, 0], 0.5 * G[1, 1], 0.5 * G[2, 2], G[1, 2], G[0, 2], G[0, 1])
