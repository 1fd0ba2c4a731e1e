"""Fully parameterised spatial element (24 coordinates: r, r_X, r_Y, r_Z per node).

The spatial Omar–Shabana kinematics: r_Y and r_Z constant over the section, linear along the axis.
Energy degree 8 in X, 4 in Y and Z: Gauss 5 x 3 x 3.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)
    return (h1, h2, n1 * y, n1 * z, h3, h4, n2 * y, n2 * z)


OMSH3D = Element(
    name="omsh3d",
    dim=3,
    coordinates=("r", "r_X", "r_Y", "r_Z"),
    shape=_shape,
    quadrature=(5, 3, 3),
    paper_clamp_free=("r_Y.y", "r_Z.z"),
    label="Om–Sh-3D",
    description="fully parameterised spatial beam (r, r_X, r_Y, r_Z); constant section strains: locks in Poisson",
)
