"""What the parts of the dynamics expect of each other, as protocols: an integrator and its stepper, the
system a stepper is built for, and the capability of a stepper whose step is the alpha family's.

The integrators (:mod:`.alpha`, :mod:`.bdf2`, :mod:`.radau`, :mod:`.rk4`) and the graphs built on a step
(:mod:`.chunk_graph`, :mod:`.whole`) depend on these protocols, not on :class:`~.system.System`, which
implements :class:`StepSystem` on top of them.  An integrator says what it can do by class attributes:

* ``estimates_error``: it supports ``Adaptive`` step control;
* ``compiles_step``: with ``model.compiled`` its whole step is generated as C;
* ``chunkable``: its stepper is an :class:`AlphaScheme`, so chunked runs (:mod:`.chunked`) and the
  whole-trajectory Function (:mod:`.whole`) can run it;
* ``ocp_blocks``: the name of the optimal-control block scheme that supports it (``"alpha"``,
  ``"radau"``), None where there is none.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Protocol, runtime_checkable

import casadi as ca
import numpy as np

from ancf_casadi.kernels.compiled import CompileOptions
from ancf_casadi.solvers.dynamics.base import Newton, NewtonFunctions, State, Step

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


class Stepper(Protocol):
    """Advances the state of one system by one step; holds the built Functions, no state of a run.  ``p`` is
    the model's parameter vector for the step (None: the model's defaults), an argument of every call."""

    def initial(self, t: float, x: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> State: ...

    def step(self, state: State, h: float, newton: Newton, p: np.ndarray | None = None) -> Step: ...


class Integrator(Protocol):
    """An integrator: frozen options with a name, an order, its capabilities and a stepper built for one
    system."""

    chunkable: ClassVar[bool]
    compiles_step: ClassVar[bool]
    ocp_blocks: ClassVar[str | None]

    @property
    def name(self) -> str: ...

    @property
    def order(self) -> int: ...

    @property
    def dissipative(self) -> bool: ...

    @property
    def estimates_error(self) -> bool: ...

    def stepper(self, system: StepSystem) -> Stepper: ...


class StepSystem(Protocol):
    """What a stepper needs of the system it is built for: the sizes, the mass and damping blocks, the
    model's residual and tangent on symbols, and the numeric forces, accelerations and supports.  The
    parameter vector ``p`` of the numeric calls is an argument (None: the model's defaults)."""

    model: Model
    n: int
    n_fixed: int
    n_params: int
    p_default: np.ndarray
    mat: np.ndarray
    scale: np.ndarray
    M_ff: ca.DM
    M_fp: ca.DM
    C: ca.DM | None

    @property
    def step_compile(self) -> CompileOptions | None: ...

    def residual(self, x, up, mat, t, p): ...

    def tangent(self, x, up, mat, t, p): ...

    def support(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def force(self, x, up, t: float, p=None) -> np.ndarray: ...

    def acceleration(self, x, v, t: float, p=None) -> np.ndarray: ...


class RunSystem(StepSystem, Protocol):
    """A system with its integrator and that integrator's stepper (what the graphs on a step need)."""

    integrator: Integrator
    stepper: Stepper


@runtime_checkable
class AlphaScheme(Protocol):
    """A stepper whose step is the alpha family's: the coefficients (alpha_m, alpha_f, beta, gamma), the step
    graph in the alpha layout (:func:`.alpha.step_graph`), its Newton Functions and Newmark's update.  An
    integrator with ``chunkable = True`` builds one."""

    coefficients: tuple[float, float, float, float]
    functions: NewtonFunctions

    def graph(self) -> tuple[list, list[str], ca.MX, ca.MX]: ...

    def update(self, x1, x0, v0, a0, h, coefficients=None): ...


def alpha_scheme(system: RunSystem, what: str) -> AlphaScheme:
    """The stepper of ``system`` as an :class:`AlphaScheme`; ValueError (starting ``integrator:``) where its
    integrator does not declare ``chunkable`` (``what`` names what needs it)."""
    stepper = system.stepper
    if not system.integrator.chunkable or not isinstance(stepper, AlphaScheme):
        raise ValueError(
            f"integrator: {what} needs a chunkable integrator (the alpha family), got {system.integrator!r}"
        )
    return stepper
