"""A rigid hub's rotary inertia, lumped on the r_X coordinates of one node.

A hub of polar moment of inertia ``J`` turning with the beam's root section adds the kinetic energy
``J theta'^2 / 2``.  With the root's centreline gradient ``r_X = |r_X| (cos theta, sin theta)``,
``J |d r_X / dt|^2 / 2 = J (|r_X|^2 theta'^2 + |r_X|'^2) / 2``: exactly the hub's energy while the root's
axial stretch ``|r_X| - 1`` stays zero, a relative error of about twice that stretch otherwise (1e-6 and
less for a slewing beam).  The term is quadratic in the velocities with a constant matrix, so it adds
``J`` to the two (three) diagonal entries of the r_X coordinates in the constant mass matrix; the hub's
inertia then enters every integrator and the kinetic energy without any other change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ancf_casadi.model.dofs import DofMap


@dataclass(frozen=True)
class HubInertia:
    """Rotary inertia ``J`` (kg m^2) of a rigid hub attached to the node at X = ``at``."""

    J: float
    at: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.J, bool) or not isinstance(self.J, (int, float)) or not math.isfinite(self.J) or self.J < 0:
            raise ValueError(f"J: the hub's inertia must be a finite number >= 0, got {self.J!r}")

    def validate(self, dofs: DofMap) -> None:
        dofs.beam.node_at(self.at)

    def entries(self, dofs: DofMap) -> tuple[np.ndarray, float]:
        """(coordinates, value): the diagonal entries of the mass matrix that the hub adds to."""
        node = dofs.beam.node_at(self.at)
        return np.array(dofs.node_dofs(node, ("r_X",)), dtype=int), float(self.J)
