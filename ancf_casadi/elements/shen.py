"""Shen's spatial higher-order element (42 coordinates; Shen, Li, Liu, Hu 2014, Nonlinear Dyn 77:1019).

Per node: r, r_X, r_Y, r_Z, r_YY, r_YZ, r_ZZ; complete quadratic over the section, so both the lateral
Poisson contraction and the anticlastic curvature of bending are representable.  Gauss 5 x 5 x 5 is exact.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)

    def section(n):
        return (n * y, n * z, n * y**2 / 2, n * y * z, n * z**2 / 2)

    return (h1, h2, *section(n1), h3, h4, *section(n2))


SHEN = Element(
    name="shen",
    dim=3,
    coordinates=("r", "r_X", "r_Y", "r_Z", "r_YY", "r_YZ", "r_ZZ"),
    shape=_shape,
    quadrature=(5, 5, 5),
    paper_clamp_free=("r_YY.x", "r_YY.y", "r_YY.z", "r_YZ.x", "r_YZ.y", "r_YZ.z", "r_ZZ.x", "r_ZZ.y", "r_ZZ.z"),
    label="Shen",
    description="Shen's spatial higher-order beam (complete quadratic section); the paper's 3D comparison",
)
