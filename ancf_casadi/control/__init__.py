"""Optimal control and inverse problems on a model's own Functions.

* :class:`Identification` — material and load parameters from measured displacements (inverse statics);
* :class:`ShapeControl` — point forces that put points of the beam on targets with least effort;
* :class:`OptimalControl` — controls (named load parameters) of a dynamic model, transcribed on the
  integrator's own step (:mod:`.ocp`), with :class:`StateOutputs` for objectives and constraints.
"""

from ancf_casadi.control.controls import Control, OcpOptions, Parameter
from ancf_casadi.control.inverse import Estimate, Identification, IpoptOptions
from ancf_casadi.control.model_calls import ForceBasis, ModelCalls, Observation, observe, point_forces
from ancf_casadi.control.ocp import OptimalControl
from ancf_casadi.control.outputs import StateOutputs
from ancf_casadi.control.shape import ShapeControl, ShapeResult, forward_check
from ancf_casadi.control.solution import ControlHistory, OcpResult

__all__ = [
    "Control",
    "ControlHistory",
    "Estimate",
    "ForceBasis",
    "Identification",
    "IpoptOptions",
    "ModelCalls",
    "Observation",
    "observe",
    "OcpOptions",
    "OcpResult",
    "OptimalControl",
    "Parameter",
    "StateOutputs",
    "ShapeControl",
    "ShapeResult",
    "forward_check",
    "point_forces",
]
