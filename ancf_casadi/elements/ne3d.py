"""The paper's spatial NE (36 coordinates; Eqs. 28–30).

Per node: r, r_X at the centreline and the corner gradients r_Y(0, -+h/2, 0), r_Z(0, 0, -+w/2), each
interpolated linearly through its own direction.  Eq. 28 has no Y Z term: r_Z cannot vary with Y nor r_Y
with Z, so the anticlastic Poisson strain of bending (eps_z = nu kappa Y) is impossible — the element
locks in 3D bending (``ne3d_locking`` measures it; ``ne3d_eas`` removes it).  Energy degree 8 in X, Y, Z:
Gauss 5 x 5 x 5.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import hermite, linear


def corner_pair(s, size):
    """The two corner-gradient shape functions through one section direction (coordinate s, extent size)."""
    return s / 2 - s**2 / (2 * size), s / 2 + s**2 / (2 * size)


def _shape(xi, y, z, length, height, width):
    h1, h2, h3, h4 = hermite(xi, length)
    n1, n2 = linear(xi)
    ym, yp = corner_pair(y, height)
    zm, zp = corner_pair(z, width)
    return (h1, h2, n1 * ym, n1 * yp, n1 * zm, n1 * zp, h3, h4, n2 * ym, n2 * yp, n2 * zm, n2 * zp)


NE3D = Element(
    name="ne3d",
    dim=3,
    coordinates=("r", "r_X", "r_Y-", "r_Y+", "r_Z-", "r_Z+"),
    shape=_shape,
    quadrature=(5, 5, 5),
    paper_clamp_free=("r_Y-.y", "r_Y+.y", "r_Z-.z", "r_Z+.z"),
    label="NE-3D",
    description="the paper's spatial NE (Eq. 28, corner gradients); no YZ term: locks in 3D Poisson bending",
)
