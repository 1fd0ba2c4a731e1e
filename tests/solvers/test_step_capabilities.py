"""What an integrator declares decides where it runs: chunked runs and the whole-trajectory Function take any
integrator that declares ``chunkable`` (its stepper an ``AlphaScheme``), whatever its class, and refuse one
that does not; the optimal control's block scheme is a declared name.

Reference: Newmark's trapezoidal rule run step by step; an integrator of another class with the same
stepper runs the same arithmetic, so through chunks it agrees to the chunks' tolerance against the per-step
loop (1e-9 m, as in test_chunked.py) and its whole-trajectory Function to the Newton tolerance (1e-9 m).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest
from models import pendulum

from ancf_casadi.solvers.dynamics import (
    BDF2,
    HHT,
    INTEGRATORS,
    RK4,
    GeneralizedAlpha,
    Newmark,
    RadauIIA,
    System,
    simulate,
    trajectory_function,
)
from ancf_casadi.solvers.dynamics.alpha import AlphaStepper

TOL_M = 1e-9


@dataclass(frozen=True)
class Trapezoid:
    """Not of the alpha family's classes: the trapezoidal rule by the alpha stepper, declared chunkable."""

    name = "trapezoid"
    order = 2
    dissipative = False
    estimates_error = True
    compiles_step = False
    chunkable = True
    ocp_blocks = None

    def stepper(self, system):
        return AlphaStepper(system, Newmark().coefficients())


@dataclass(frozen=True)
class Undeclared(Trapezoid):
    name = "undeclared"
    chunkable = False


@pytest.fixture(scope="module")
def model():
    return dataclasses.replace(pendulum("cable", 3), compiled=None)


def test_a_chunkable_integrator_of_another_class_runs_by_chunks(model):
    kw = dict(t_end=0.03, dt=1e-3)
    ref = simulate(model, Newmark(), time_loop="per_step", **kw)
    got = simulate(model, Trapezoid(), time_loop="chunked", **kw)
    assert got.time_loop == "chunked" and got.ok and got.steps == ref.steps
    assert np.abs(got.x - ref.x).max() < TOL_M
    X, _ = trajectory_function(System(model, Trapezoid()), 30, 1e-3)(np.zeros(model.n_free), np.zeros(model.n_free), 1)
    assert np.abs(np.array(X)[:, -1] - ref.x[-1]).max() < TOL_M


def test_an_integrator_that_does_not_declare_it_is_refused(model):
    with pytest.raises(ValueError, match="^time_loop: 'chunked' does not apply: integrator 'undeclared' is not chunk"):
        simulate(model, Undeclared(), t_end=0.01, dt=1e-3, time_loop="chunked")
    with pytest.raises(ValueError, match="^integrator: the whole-trajectory Function needs a chunkable"):
        trajectory_function(System(model, Undeclared()), 3, 1e-3)
    assert simulate(model, Undeclared(), t_end=0.003, dt=1e-3).time_loop == "per_step"  # it still runs


def test_each_integrator_declares_its_capabilities():
    expected = {
        GeneralizedAlpha: (True, "alpha"),
        HHT: (True, "alpha"),
        Newmark: (True, "alpha"),
        BDF2: (False, None),
        RadauIIA: (False, "radau"),
        RK4: (False, None),
    }
    assert set(expected) == set(INTEGRATORS.values())
    for cls, (chunkable, blocks) in expected.items():
        assert (cls.chunkable, cls.ocp_blocks) == (chunkable, blocks), cls
        assert isinstance(cls.compiles_step, bool)
