"""The scaled units of a static problem, shared by the solvers and the diagnostics.

The statics work in scaled variables ``z = x / d`` (``d`` = beam length for positions, 1 for gradients) on
the scaled potential ``s * Pi`` with ``s = L / (E I)``: a scaled gradient of 1 is then a generalised force of
``E I / L^2``, the force that bends the beam by about its length; the scaled tangent is ``s D K D`` with
``D = diag(d)``.  Tolerances, round-off floors and eigenvalues of the tangent are all in these units.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


def energy_scale(model: Model) -> float:
    """``s = L / (E I)`` of ``model.beam`` (a structure: its longest member's length, its first member's section)."""
    beam = model.beam
    return beam.length / (model.material.E * beam.second_moment)


def scaling(model: Model) -> tuple[np.ndarray, float]:
    """``(d, s)``: the scales of the free coordinates (``model.x_scale``) and :func:`energy_scale`."""
    return model.x_scale, energy_scale(model)


def scaled_norm(r, d: np.ndarray, s: float) -> float:
    """``max |s d r|``: the largest scaled component of the residual ``r`` (0 for an empty one)."""
    return float(np.max(np.abs(s * d * np.asarray(r).ravel()), initial=0.0))
