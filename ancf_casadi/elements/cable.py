"""Planar Euler–Bernoulli ANCF cable element (8 coordinates: r and r_X per node).

The centreline only, cubic Hermite; energy of axial strain and exact curvature
(``EA eps^2 / 2 + EI kappa^2 / 2``, :func:`ancf_casadi.kernels.energies.euler_bernoulli`).  Shear-rigid and without
a section, so it neither locks nor models Poisson or shear: the baseline for slender scenes that need
nothing more.  The curvature is rational in the coordinates: Gauss 5 x 1.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.energies import euler_bernoulli
from ancf_casadi.kernels.shapes import hermite


def _shape(xi, y, z, length, height, width):
    return hermite(xi, length)


CABLE = Element(
    name="cable",
    dim=2,
    coordinates=("r", "r_X"),
    shape=_shape,
    quadrature=(5, 1),
    label="cable",
    description="planar Euler–Bernoulli ANCF cable (axial strain + curvature); for slender scenes",
    energy_density=euler_bernoulli,
)
