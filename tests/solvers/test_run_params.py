"""Run-level parameters of ``simulate`` leave a shared System as they found it, also when a run raises.

Reference: a run on a fresh System with the model's default parameters; the shared System must give the
identical trajectory (same arithmetic, so equal to round-off) after a run with other parameters failed.
"""

import numpy as np
import pytest

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from studies import slew


class _Stop(Exception):
    pass


def _fresh(model, integ):
    return simulate(model, integ, t_end=0.05, dt=0.01, system=System(model, integ))


def test_a_run_that_raises_restores_the_default_parameters():
    model = slew.build_model(2)
    integ = GeneralizedAlpha()
    system = System(model, integ)
    calls = {"n": 0}

    def on_store(row):
        calls["n"] += 1
        if calls["n"] == 3:
            raise _Stop

    with pytest.raises(_Stop):
        simulate(model, integ, t_end=0.05, dt=0.01, params=[50.0], system=system, on_store=on_store)
    assert np.array_equal(system.p_default, model.p_default)
    after = simulate(model, integ, t_end=0.05, dt=0.01, system=system)
    assert np.abs(after.x - _fresh(model, integ).x).max() < 1e-14


def test_a_rejected_time_loop_does_not_set_the_parameters():
    model = slew.build_model(2)
    integ = GeneralizedAlpha()
    system = System(model, integ)
    with pytest.raises(ValueError, match="^time_loop: "):
        simulate(model, integ, t_end=0.05, dt=0.01, params=[50.0], system=system, time_loop="chunked")
    after = simulate(model, integ, t_end=0.05, dt=0.01, system=system)
    assert np.abs(after.x - _fresh(model, integ).x).max() < 1e-14
