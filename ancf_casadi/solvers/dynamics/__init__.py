"""Implicit dynamics on the model's residual: M a + C v + R(x, t) = 0 over the free coordinates.

``R`` is the static residual (internal minus external forces, the loads at lam = 1) and ``M`` the constant
consistent mass matrix.  Supports that move (a rotating clamp) enter through their prescribed displacement
as an input of the residual and their acceleration through the mass coupling ``M_fp a_p``.

Each integrator is one frozen option class in its own module that builds its stepper (its step Function,
its Newton loop, its state update) for a :class:`System`; :data:`INTEGRATORS` maps names to classes and
:func:`integrator_from_options` builds one from plain options:

* the alpha family (``alpha``) — ``GeneralizedAlpha(rho_inf)``, ``HHT(alpha)``, ``Newmark(beta, gamma)``;
* ``BDF2`` (``bdf2``) — variable-step second-order backward differences;
* ``RadauIIA`` (``radau``) — three-stage Radau IIA, order 5;
* ``RK4`` (``rk4``) — explicit, for contrast in stability studies.

:func:`simulate` runs the time loop with optional ``Adaptive`` step control (the alpha family and BDF2;
the others refuse it), ``Rayleigh`` damping and its solver knobs in a :class:`SimulateOptions`;
:func:`highest_frequency` is the modal limit of explicit steps.  The protocols the parts meet by
(:class:`Integrator`, :class:`Stepper`, :class:`StepSystem`, :class:`AlphaScheme`) are in :mod:`.protocols`.
"""

from ancf_casadi.solvers.dynamics.alpha import HHT, GeneralizedAlpha, Newmark
from ancf_casadi.solvers.dynamics.base import Newton, NewtonFunctions, NumericFunction, State, Step
from ancf_casadi.solvers.dynamics.bdf2 import BDF2
from ancf_casadi.solvers.dynamics.modal import highest_frequency
from ancf_casadi.solvers.dynamics.moments import MomentTracker
from ancf_casadi.solvers.dynamics.options import Adaptive, Rayleigh, SimulateOptions
from ancf_casadi.solvers.dynamics.protocols import AlphaScheme, Integrator, Stepper, StepSystem
from ancf_casadi.solvers.dynamics.radau import RadauIIA
from ancf_casadi.solvers.dynamics.registry import INTEGRATORS, integrator_from_options, integrator_options
from ancf_casadi.solvers.dynamics.rk4 import RK4
from ancf_casadi.solvers.dynamics.simulate import simulate
from ancf_casadi.solvers.dynamics.system import System
from ancf_casadi.solvers.dynamics.trajectory import Trajectory
from ancf_casadi.solvers.dynamics.whole import trajectory_function

__all__ = [
    "Adaptive",
    "AlphaScheme",
    "BDF2",
    "GeneralizedAlpha",
    "HHT",
    "INTEGRATORS",
    "Integrator",
    "MomentTracker",
    "Newmark",
    "Newton",
    "NewtonFunctions",
    "NumericFunction",
    "RK4",
    "RadauIIA",
    "Rayleigh",
    "SimulateOptions",
    "State",
    "Step",
    "StepSystem",
    "Stepper",
    "System",
    "Trajectory",
    "highest_frequency",
    "integrator_from_options",
    "integrator_options",
    "simulate",
    "trajectory_function",
]
