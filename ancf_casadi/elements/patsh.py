"""Patel–Shabana planar higher-order element (16 coordinates, with the curvature vector r_YY; paper Eqs. 23–24).

r(X, Y) spans the polynomial space of Eq. 8, quadratic in Y, so eps_y varies linearly over the section.
Energy integrand: degree 8 in X and in Y -> Gauss 5 x 5 is exact.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)
    return (h1, h2, n1 * y, n1 * y**2 / 2, h3, h4, n2 * y, n2 * y**2 / 2)


PATSH = Element(
    name="patsh",
    dim=2,
    coordinates=("r", "r_X", "r_Y", "r_YY"),
    shape=_shape,
    quadrature=(5, 5),
    paper_clamp_free=("r_YY.y",),
    label="Pat–Sh",
    description="Patel–Shabana planar higher-order beam with r_YY; quadratic through the height",
)
