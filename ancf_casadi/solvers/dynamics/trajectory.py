"""The result of a dynamic run: stored times, states and energies."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ancf_casadi.status import Status


@dataclass(frozen=True)
class Trajectory:
    """States ``x`` (displacements of the free coordinates) and velocities ``v`` at the stored times ``t``."""

    model: Any  # the Model
    t: np.ndarray
    x: np.ndarray  # (n_t, n_free) displacements of the free coordinates
    v: np.ndarray
    energies: dict  # kinetic, strain, potential, total: arrays over t
    status: Status
    detail: str
    integrator: str
    steps: int
    newton_iterations: int
    wall_s: float
    build_s: float
    rejected: int = 0
    jacobians: int = 0  # Jacobians formed apart from the step Function (modified Newton)
    time_loop: str = "per_step"  # "chunked" (many steps per compiled call) or "per_step" (a call per step)
    step_path: str = "interpreted"  # "compiled" or "interpreted": how the steps' Functions ran

    @property
    def ok(self) -> bool:
        return self.status.ok

    def q(self, k: int) -> np.ndarray:
        m = self.model
        q = m.q_ref.copy()
        up, _, _ = m.prescribed_motion(self.t[k])
        q[m.fixed] += up
        q[m.free] += self.x[k]
        return q

    def point_history(self, x: float | None = None) -> np.ndarray:
        """Positions (n_t, dim) of the centreline point X (default: the tip)."""
        m = self.model
        x = m.beam.length if x is None else x
        return np.array([m.point(self.q(k), x)[0] for k in range(len(self.t))])

    def rows(self, x: float | None = None) -> list[dict]:
        """``t, tip_x, tip_y, tip_z, kinetic, strain, potential, total`` rows."""
        pos = self.point_history(x)
        e = self.energies
        out = []
        for k, t in enumerate(self.t):
            p = [*pos[k], 0.0, 0.0][:3]
            out.append(
                {
                    "t": float(t),
                    "tip_x": p[0],
                    "tip_y": p[1],
                    "tip_z": p[2] if pos.shape[1] == 3 else 0.0,
                    "kinetic": e["kinetic"][k],
                    "strain": e["strain"][k],
                    "potential": e["potential"][k],
                    "total": e["total"][k],
                }
            )
        return out
