"""The paper's new planar element NE (16 coordinates; Eqs. 7–10).

Per node: r, r_X at the centreline and the transverse gradients r_Y at the corners Y = -h/2 and +h/2,
interpolated linearly through the height (Eq. 27).  Same polynomial space as Patel–Shabana:
r_Y(X, +-h/2) = r_Y(X, 0) +- (h/2) r_YY(X, 0).  Gauss 5 x 5 is exact.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)
    lower = y / 2 - y**2 / (2 * height)  # d/dY = 1/2 - Y/h: 1 at Y = -h/2, 0 at Y = +h/2
    upper = y / 2 + y**2 / (2 * height)  # d/dY = 1/2 + Y/h: 0 at Y = -h/2, 1 at Y = +h/2
    return (h1, h2, n1 * lower, n1 * upper, h3, h4, n2 * lower, n2 * upper)


NE = Element(
    name="ne",
    dim=2,
    coordinates=("r", "r_X", "r_Y-", "r_Y+"),
    shape=_shape,
    quadrature=(5, 5),
    paper_clamp_free=("r_Y-.y", "r_Y+.y"),
    label="NE",
    description="the paper's new planar beam: corner gradients r_Y(0,-h/2), r_Y(0,+h/2); locking-free in Poisson",
)
