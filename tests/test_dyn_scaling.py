"""Newton's start in the alpha family on fine meshes, where the step does not resolve the stiff modes.

On a fine cable mesh the consistent accelerations carry the axial and element-scale modes (omega h >> 1),
and the predictor x + h v + h^2 a / 2 can start Newton outside its basin: the paper's pendulum (Table 7)
with 200 cable elements at dt = 5e-3 diverged in its first step (scaled increments 3.1, 1.3, 1.8, 0.82, ...,
25 iterations without reaching 1e-10), as did 1000 elements at dt = 1e-3 from the second step on
(benchmarks/README.md, "Dynamics scaling against Exudyn").  Newton now restarts from x + h v where its first
increment is not below the extrapolated part of the predictor (``base.safe_start``).

Reference for the values: the tip falls g t^2 / 2 = 4.9e-4 m in the first 0.01 s; the same interval at
dt / 4 (where the old predictor converges too) must agree with it to the time discretisation error, a few
per cent of that fall.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from models import pendulum

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from ancf_casadi.solvers.dynamics.base import safe_start

DT, T_END = 5e-3, 0.01  # two steps


@pytest.fixture(scope="module")
def fine():
    model = dataclasses.replace(pendulum("cable", 200), compiled=None)
    return model, System(model, GeneralizedAlpha(0.8))


def test_the_predictor_restart_converges_where_newton_diverged(fine):
    model, system = fine
    got = simulate(model, GeneralizedAlpha(0.8), t_end=T_END, dt=DT, system=system, time_loop="per_step")
    assert got.ok, got.detail  # before: newton_failed at t = 0.005
    assert got.steps == 2 and got.rejected == 0
    assert got.newton_iterations <= 12  # a restart and 3-4 iterations per step
    # against the same interval at dt / 4: they differ by the time discretisation
    fine_ref = simulate(model, GeneralizedAlpha(0.8), t_end=T_END, dt=DT / 4, system=system, time_loop="per_step")
    assert fine_ref.ok
    tip = model.point(got.q(len(got.t) - 1), 1.0)[0]
    tip_ref = model.point(fine_ref.q(len(fine_ref.t) - 1), 1.0)[0]
    assert abs(tip[1] - tip_ref[1]) < 0.05 * 4.9e-4


def test_the_chunks_restart_like_the_per_step_loop(fine):
    model, system = fine
    ref = simulate(model, GeneralizedAlpha(0.8), t_end=T_END, dt=DT, system=system, time_loop="per_step")
    got = simulate(model, GeneralizedAlpha(0.8), t_end=T_END, dt=DT, system=system, time_loop="chunked")
    assert got.ok and got.time_loop == "chunked" and got.rejected == 0
    # same start, same Newton; the chunk stops on the error bound below 1e-10 (m) each step
    assert float(np.abs(got.x - ref.x).max()) < 1e-9


def test_safe_start_needs_a_fallback_and_a_distance():
    z = np.array([1.0, 2.0])
    assert safe_start(z, None, 1.0) == 0.0
    assert safe_start(z, z.copy(), 1.0) == 0.0  # nothing extrapolated: no restart
    assert safe_start(z, np.array([1.0, 1.5]), np.array([1.0, 0.5])) == pytest.approx(1.0)
