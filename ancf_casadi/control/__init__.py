"""Optimal control and inverse problems on a model's own Functions.

* :class:`Identification` — material and load parameters from measured displacements (inverse statics);
* :class:`ShapeControl` — point forces that put points of the beam on targets with least effort.
"""

from ._model import ForceBasis, ModelCalls, Observation, observe, point_forces
from .inverse import Estimate, Identification, IpoptOptions
from .shape import ShapeControl, ShapeResult, forward_check

__all__ = [
    "Estimate",
    "ForceBasis",
    "Identification",
    "IpoptOptions",
    "ModelCalls",
    "Observation",
    "observe",
    "ShapeControl",
    "ShapeResult",
    "forward_check",
    "point_forces",
]
