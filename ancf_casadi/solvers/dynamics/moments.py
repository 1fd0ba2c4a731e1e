"""Energy bookkeeping of point moments across the branch cut, as a per-run tracker.

A moment's angle is unwrapped along the beam from the principal angle of its root gradient; when the root
itself turns through the branch cut (a pinned beam spinning round), that angle jumps by 2 pi.  The forces
are unaffected (the gradient of atan2 is continuous); the energy bookkeeping adds 2 pi M per turn counted
between stored states.  The count is state of one run: ``simulate`` makes a fresh tracker for each run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.model.loads import PointMoment
from ancf_casadi.model.rotation import gradient_operators

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


@dataclass
class _Branch:
    moment: float
    idx: np.ndarray
    B: np.ndarray
    first: int
    second: int
    last: float | None = None
    turns: int = 0


class MomentTracker:
    """Counts the turns of each conservative point moment through the branch cut over one run."""

    def __init__(self, model: Model):
        self._branches: list[_Branch] = []
        dim = model.beam.dim
        triples = ((2, 0, 1),) if dim == 2 else ((0, 1, 2), (1, 2, 0), (2, 0, 1))
        for load in model.loads:
            if isinstance(load, PointMoment) and load.conservative:
                comps = load.components(dim)
                section = load.formulation.value == "section"
                for k, g, t in triples:
                    if comps[k] != 0.0:
                        idx, B = gradient_operators(model.dofs, load.at, 1 if section else g)[0]
                        first, second = (0, 1) if section else (g, t)
                        self._branches.append(_Branch(comps[k], idx, B, first, second))

    def work_correction(self, q) -> float:
        """The work to add to the loads' work at the configuration ``q`` (call in time order)."""
        total = 0.0
        for b in self._branches:
            vec = b.B @ q[b.idx]
            angle = math.atan2(vec[b.second], vec[b.first])
            if b.last is not None:
                b.turns -= round((angle - b.last) / (2 * math.pi))
            b.last = angle
            total += b.moment * 2 * math.pi * b.turns
        return total
