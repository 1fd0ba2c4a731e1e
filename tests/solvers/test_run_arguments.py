"""A run's parameters and knobs are arguments: a step is a function of its inputs and the parameter vector,
a System is never written by a run, and the solver knobs are one frozen ``SimulateOptions``.

References: a step of a freshly built System with the model's default parameters; the same System after a
step with other parameters must give it bit for bit (same arithmetic on the same inputs).  The keyword call
of ``simulate`` is the reference of the ``options=`` call (the same run: equal arrays).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ancf_casadi.solvers.dynamics import (
    BDF2,
    RK4,
    GeneralizedAlpha,
    Newton,
    RadauIIA,
    SimulateOptions,
    System,
    Trajectory,
    simulate,
)
from studies import slew

TORQUE = np.array([50.0])  # the hub torque's parameter: 50 times the default (1)


@pytest.fixture(scope="module")
def model():
    return slew.build_model(2)


@pytest.mark.parametrize("integ", [GeneralizedAlpha(), BDF2(), RadauIIA(), RK4()], ids=lambda i: i.name)
def test_a_step_takes_its_parameters_as_an_argument(model, integ):
    h = 1e-2 if not isinstance(integ, RK4) else 1e-5
    shared = System(model, integ)
    z = np.zeros(model.n_free)

    def step(system, p=None):
        state = system.stepper.initial(0.0, z, z, p)
        return system.stepper.step(state, h, Newton(1e-10, 25), p).state

    pushed = step(shared, TORQUE)
    after = step(shared)
    fresh = step(System(model, integ))
    assert np.abs(pushed.x - fresh.x).max() > 10 * np.abs(fresh.x).max()  # 50x the default torque acts
    assert np.array_equal(after.x, fresh.x) and np.array_equal(after.v, fresh.v)
    with pytest.raises(ValueError):
        shared.p_default[0] = 2.0  # the model's defaults are read-only: a run cannot write them


def test_runs_with_and_without_parameters_on_one_system_are_those_of_fresh_systems(model):
    integ = GeneralizedAlpha()
    shared = System(model, integ)
    kw = dict(t_end=0.05, dt=0.01)
    pushed = simulate(model, integ, params=TORQUE, system=shared, **kw)
    after = simulate(model, integ, system=shared, **kw)
    assert np.array_equal(pushed.x, simulate(model, integ, params=TORQUE, **kw).x)
    assert np.array_equal(after.x, simulate(model, integ, **kw).x)
    assert np.abs(pushed.x - after.x).max() > 1e-6


def test_options_and_keywords_are_the_same_run(model):
    integ = GeneralizedAlpha()
    opts = SimulateOptions(store_every=2, modified_newton=True, time_loop="per_step", newton_tol=1e-9)
    kw = dict(t_end=0.05, dt=0.005)
    a = simulate(model, integ, options=opts, **kw)
    b = simulate(model, integ, store_every=2, modified_newton=True, time_loop="per_step", newton_tol=1e-9, **kw)
    assert len(a.t) == 6 and np.array_equal(a.t, b.t) and np.array_equal(a.x, b.x)
    assert a.jacobians == b.jacobians >= 1
    c = simulate(model, integ, options=opts, store_every=5, **kw)  # a keyword overrides the options
    assert len(c.t) == 3 and np.array_equal(c.x[-1], a.x[-1])


def test_bad_knobs_are_refused():
    with pytest.raises(TypeError, match="unexpected keyword argument 'newton_tolerance'"):
        simulate(slew.build_model(2), GeneralizedAlpha(), t_end=0.01, dt=0.01, newton_tolerance=1e-9)
    for key, value in (("newton_tol", 0.0), ("max_iter", 0), ("store_every", 1.5), ("time_loop", "fast")):
        with pytest.raises(ValueError, match=rf"^{key}: "):
            SimulateOptions(**{key: value})
    with pytest.raises(ValueError, match="^halvings: "):
        SimulateOptions(halvings=-1)
    with pytest.raises(ValueError, match="^adaptive: expected Adaptive"):
        SimulateOptions(adaptive=1e-5)  # type: ignore[arg-type]
    with pytest.raises(dataclasses.FrozenInstanceError):
        SimulateOptions().max_iter = 3  # type: ignore[misc]


def test_a_trajectory_is_built_by_keyword(model):
    tr = simulate(model, GeneralizedAlpha(), t_end=0.01, dt=0.01)
    with pytest.raises(TypeError):
        Trajectory(tr.model, tr.t, tr.x, tr.v)  # type: ignore[misc]
    assert dataclasses.replace(tr, detail="x").detail == "x"
