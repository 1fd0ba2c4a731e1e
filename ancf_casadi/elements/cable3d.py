"""Spatial Euler–Bernoulli ANCF cable element (12 coordinates: r and r_X per node).

The centreline only, cubic Hermite in each of x, y, z; energy of axial strain and exact curvature
(``EA eps^2 / 2 + EI |kappa|^2 / 2``, :func:`ancf_casadi.kernels.energies.euler_bernoulli_3d`), under the Green or
the Reissner measure of the material.  A third of the coordinates of a spatial element with a section.

Where it applies: slender spatial beams whose section never twists — no torsional load, and scenes where
torsion is not excited (a cantilever under end forces, a planar or out-of-plane bend of an isotropic
section).  The coordinates carry no section orientation, so the element has no torsional stiffness and a
single bending stiffness E w h^3 / 12 in every direction (frame-indifference allows no other): exact for a
section with I_y = I_z, and in the X–Y plane for any section.  Point moments: M_z only (the rotation of
r_X in the X–Y plane); M_x and M_y act on section gradients it does not have, and the model rejects them.
The rod-consistent clamp fixes r and the direction of r_X, not its length: ``Clamp(0, free=("r_X.x",))``
(the full clamp also forbids axial strain at the root, an error of order h in the axial stretch).  For
torsion, warping or anisotropic bending use a spatial element with a section (``ne3d_eas``, ``shen``).
On a curved reference the bending strain is the change of the curvature's magnitude, ``|k| - |k0|``: the
isotropic rod without torsional stiffness (the twist free), exact for in-plane bending of a planar curve;
such a rod has no stiffness at first order against bending out of the plane of a planar curved reference
(an out-of-plane load on an arc needs torsion), so its tangent is singular there.
The curvature is rational in the coordinates: Gauss 5 x 1 x 1.
"""

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.energies import euler_bernoulli_3d
from ancf_casadi.kernels.shapes import hermite


def _shape(xi, y, z, length, height, width):
    return hermite(xi, length)


CABLE3D = Element(
    name="cable3d",
    dim=3,
    coordinates=("r", "r_X"),
    shape=_shape,
    quadrature=(5, 1, 1),
    label="cable-3D",
    description="spatial Euler–Bernoulli ANCF cable (axial strain + curvature, no torsion); slender 3D scenes",
    energy_density=euler_bernoulli_3d,
)
