"""Planar Euler–Bernoulli ANCF cable of higher order (12 coordinates: r, r_X, r_XX per node).

Quintic Hermite centreline, so the curvature varies quadratically inside an element (the cubic cable's
varies linearly, and the shear-deformable elements' bending, carried by a linearly interpolated r_Y, is
constant per element).  Same energy as ``cable``; Gauss 7 x 1.  The most accurate element per coordinate
for slender beams that bend far (elastica, roll-up).
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.energies import euler_bernoulli
from ancf_casadi.kernels.shapes import quintic_hermite


def _shape(xi, y, z, length, height, width):
    return quintic_hermite(xi, length)


CABLE5 = Element(
    name="cable5",
    dim=2,
    coordinates=("r", "r_X", "r_XX"),
    shape=_shape,
    quadrature=(7, 1),
    clamp_fixes=("r", "r_X"),  # a clamp fixes position and slope, never the curvature r_XX
    label="cable-5",
    description="planar Euler–Bernoulli ANCF cable with r_XX (quintic); most accurate for slender large rotation",
    energy_density=euler_bernoulli,
)
