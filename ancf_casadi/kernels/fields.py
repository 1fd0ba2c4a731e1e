"""What an energy density may ask for at a quadrature point: derivatives of the displacement field.

The element's coordinates ``u`` are displacements from the reference.  For the straight reference along X
(``ref`` None) r0 = (X, Y, Z), so the position gradient is ``F = I + H`` and higher derivatives of r equal
those of u.  On a curved reference ``ref`` holds the element's reference nodal coordinates (data): with
``J0 = dr0/d(X, Y, Z)`` of the parametric element, the deformation gradient from the reference is
``F = I + H J0^-1``, and :meth:`PointField.displacement_gradient` returns it in the local orthonormal frame
``Q0`` of the reference (Gram–Schmidt from the tangent: d1 along r0_X, d2 in the plane of r0_X, r0_Y),
``Q0^T H J0^-1 Q0``, so that the beam laws (plane stress, shear factors) act on the axial and section
components as on the straight beam.  The volume element is ``det J0`` (:meth:`PointField.volume_factor`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ancf_casadi.kernels.element import Element
from ancf_casadi.kernels.shapes import shape_derivative, shape_values


def local_frame(J):
    """Q = [d1, d2(, d3)]: Gram–Schmidt on the columns of ``J`` from the first (casadi SX)."""
    d1 = J[:, 0] / ca.norm_2(J[:, 0])
    if J.shape[0] == 2:
        return ca.horzcat(d1, ca.vertcat(-d1[1], d1[0]))
    a = J[:, 1] - ca.dot(J[:, 1], d1) * d1
    d2 = a / ca.norm_2(a)
    return ca.horzcat(d1, d2, ca.cross(d1, d2))


@dataclass(frozen=True)
class PointField:
    """The displacement field of one element, evaluated at (xi, Y, Z); ``geom = [L, h, w]``; ``ref`` the
    element's reference coordinates on a curved reference (None: straight along X)."""

    element: Element
    u: ca.SX
    xi: float
    y: ca.SX | float
    z: ca.SX | float
    geom: ca.SX
    ref: ca.SX | None = None

    def _field(self, coords, dx: int, dy: int, dz: int, xi=None):
        el = self.element
        s = shape_derivative(el, (dx, dy, dz))(self.xi if xi is None else xi, self.y, self.z, self.geom)
        return ca.reshape(coords, el.dim, el.n_shape) @ s.T

    def derivative(self, dx: int = 0, dy: int = 0, dz: int = 0, xi=None):
        """d^(dx+dy+dz) u / dX^dx dY^dy dZ^dz at this point (or at another ``xi`` of the same section)."""
        return self._field(self.u, dx, dy, dz, xi)

    def reference_derivative(self, dx: int = 0, dy: int = 0, dz: int = 0, xi=None):
        """The same derivative of the reference position r0 (a curved reference only)."""
        if self.ref is None:
            raise ValueError("ref: the straight reference has no reference coordinates")
        return self._field(self.ref, dx, dy, dz, xi)

    def _columns(self, coords, xi):
        cols = [(1, 0, 0), (0, 1, 0), (0, 0, 1)][: self.element.dim]
        return ca.horzcat(*[self._field(coords, *c, xi=xi) for c in cols])

    def reference_jacobian(self, xi=None):
        """J0 = [r0_X, r0_Y(, r0_Z)] (dim x dim) of the curved reference."""
        return self._columns(self.ref, xi)

    def displacement_gradient(self, xi=None):
        """H = [u_X, u_Y(, u_Z)] (dim x dim), so that F = I + H; on a curved reference the gradient
        ``Q0^T H J0^-1 Q0`` in the reference's local frame (see the module documentation)."""
        H = self._columns(self.u, xi)
        if self.ref is None:
            return H
        J0 = self.reference_jacobian(xi)
        Q0 = local_frame(J0)
        return Q0.T @ H @ ca.inv(J0) @ Q0

    def volume_factor(self, xi=None):
        """Reference volume per parametric volume: 1 on the straight reference, det J0 on a curved one
        (for an element without section gradients, a cable, |r0_X|)."""
        if self.ref is None:
            return 1.0
        if not self.element.has_section:
            return ca.norm_2(self.reference_derivative(1, 0, 0, xi=xi))
        return ca.det(self.reference_jacobian(xi))

    def at(self, xi) -> PointField:
        """The same section point at another axial position."""
        return PointField(self.element, self.u, xi, self.y, self.z, self.geom, self.ref)


def volume_factors(dofs, points) -> np.ndarray:
    """(n_elements, n_points) reference volume per parametric volume at the quadrature ``points``
    (xi, eta, zeta in the unit rule; numeric): all ones on the straight reference along X."""
    beam = dofs.beam
    el = beam.element
    out = np.ones((beam.n_elements, len(points)))
    if beam.plain:
        return out
    qe = dofs.reference()[dofs.element_dofs()].reshape(beam.n_elements, el.n_shape, el.dim)
    for k, (xi, eta, zeta) in enumerate(points):
        vals = shape_values(el, beam.geom, xi, eta * beam.height, zeta * beam.width)
        if not el.has_section:
            out[:, k] = np.linalg.norm(np.einsum("a,ead->ed", vals[1], qe), axis=1)
            continue
        J = np.stack([np.einsum("a,ead->ed", vals[1 + j], qe) for j in range(el.dim)], axis=2)
        out[:, k] = np.linalg.det(J)
    return out
