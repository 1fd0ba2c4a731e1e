"""What an energy density may ask for at a quadrature point: derivatives of the displacement field.

The element's coordinates ``u`` are displacements from the straight reference r0 = (X, Y, Z), so the
position gradient is ``F = I + H`` and higher derivatives of r equal those of u.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .elements.base import Element
from .shapes import shape_derivative


@dataclass(frozen=True)
class PointField:
    """The displacement field of one element, evaluated at (xi, Y, Z); ``geom = [L, h, w]``."""

    element: Element
    u: ca.SX
    xi: float
    y: ca.SX | float
    z: ca.SX | float
    geom: ca.SX

    def derivative(self, dx: int = 0, dy: int = 0, dz: int = 0, xi=None):
        """d^(dx+dy+dz) u / dX^dx dY^dy dZ^dz at this point (or at another ``xi`` of the same section)."""
        el = self.element
        s = shape_derivative(el, (dx, dy, dz))(self.xi if xi is None else xi, self.y, self.z, self.geom)
        return ca.reshape(self.u, el.dim, el.n_shape) @ s.T

    def displacement_gradient(self, xi=None):
        """H = [u_X, u_Y(, u_Z)] (dim x dim), so that F = I + H."""
        cols = [(1, 0, 0), (0, 1, 0), (0, 0, 1)][: self.element.dim]
        return ca.horzcat(*[self.derivative(*c, xi=xi) for c in cols])

    def at(self, xi) -> PointField:
        """The same section point at another axial position."""
        return PointField(self.element, self.u, xi, self.y, self.z, self.geom)
