"""Symbolic outputs of a state: points, the root's angle and rate, energies and the hub-frame deflection.

Expressions of the free coordinates' displacements ``x`` and velocities ``v`` (casadi MX or numbers) for
a model whose supports do not move: ``q = q_ref + u_fixed + P x``.  For objectives and constraints of an
optimal-control problem and for post-processing the same quantities numerically.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ancf_casadi.assembly.functions import coordinate_maps, point_matrix


class StateOutputs:
    """Outputs of the states of ``model`` (supports at rest)."""

    def __init__(self, model):
        if model.moving_supports:
            raise ValueError("constraints: state outputs need supports that do not move")
        self.model = model
        self._q0 = ca.DM(model.joined(model.q_ref + model.u_fixed))
        self._P = coordinate_maps(model)[0]  # with joints, the joined coordinates follow the free ones
        self._M = model.mass_blocks[0]

    def q(self, x):
        """All nodal coordinates."""
        return self._q0 + self._P @ x

    def qdot(self, v):
        return self._P @ v

    def _interp(self, q, X: float, which: int):
        idx, S, S_X = point_matrix(self.model.dofs, X)
        return ca.DM(S if which == 0 else S_X) @ q[idx.tolist()]

    def point(self, x, X: float):
        """Position of the centreline point X."""
        return self._interp(self.q(x), X, 0)

    def velocity(self, v, X: float):
        """Velocity of the centreline point X."""
        return self._interp(self.qdot(v), X, 0)

    def axial_strain(self, x, X: float):
        """Green's axial strain (|r_X|^2 - 1) / 2 of the centreline at X (for strain bounds on the path)."""
        g = self.gradient(x, X)
        return 0.5 * (ca.sumsqr(g) - 1.0)

    def gradient(self, x, X: float):
        """r_X at the centreline point X."""
        return self._interp(self.q(x), X, 1)

    def angle(self, x, X: float = 0.0):
        """Angle of r_X in the X–Y plane (rad, in (-pi, pi])."""
        g = self.gradient(x, X)
        return ca.atan2(g[1], g[0])

    def angular_rate(self, x, v, X: float = 0.0):
        """d/dt of :meth:`angle`: (r_X x dr_X/dt)_z / |r_X|^2."""
        g, gd = self.gradient(x, X), self._interp(self.qdot(v), X, 1)
        return (g[0] * gd[1] - g[1] * gd[0]) / (g[0] ** 2 + g[1] ** 2)

    def kinetic(self, v):
        """Kinetic energy 1/2 v^T M v (with the model's hub inertias)."""
        return 0.5 * ca.bilin(ca.MX(self._M) if isinstance(v, ca.MX) else self._M, v, v)

    def strain(self, x, mat=None):
        """Strain energy U(x) for the material parameters ``mat`` (default the model's)."""
        m = self.model
        mat = m.mat if mat is None else mat
        return m.functions.strain_energy(x, 0.0, mat, 0.0, ca.DM(np.asarray(m.p_default, dtype=float)))

    def deflection(self, x, X: float | None = None, hub: float = 0.0):
        """Deflection of the point X (default the tip) normal to the hub's r_X, relative to the hub point:
        the elastic deflection in the frame that turns with the hub."""
        X = self.model.beam.length if X is None else X
        g = self.gradient(x, hub)
        d = self.point(x, X) - self.point(x, hub)
        return (g[0] * d[1] - g[1] * d[0]) / ca.sqrt(g[0] ** 2 + g[1] ** 2)
