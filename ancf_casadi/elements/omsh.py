"""Omar–Shabana planar shear-deformable element (12 coordinates; paper Eqs. 1–4).

r_Y is linear along the axis and constant through the height: eps_y cannot vary over the section, which
is the origin of its Poisson locking (paper Eq. 5).  Energy integrand: degree 8 in X, 4 in Y -> Gauss 5 x 3
is exact.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)
    return (h1, h2, n1 * y, h3, h4, n2 * y)


OMSH = Element(
    name="omsh",
    dim=2,
    coordinates=("r", "r_X", "r_Y"),
    shape=_shape,
    quadrature=(5, 3),
    paper_clamp_free=(),
    label="Om–Sh",
    description="Omar–Shabana planar shear-deformable beam; locks in Poisson (eps_y constant over the section)",
)
