"""Loads with a time history inside the integrators' steps: the step Functions take the step time, so a
history acts when it says it acts, and a slowly applied, damped load settles on the static equilibrium."""

from __future__ import annotations

import numpy as np
import pytest
from models import cable_cantilever

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import BDF2, GeneralizedAlpha, Rayleigh, simulate


@pytest.mark.parametrize("integrator", [GeneralizedAlpha(0.8), BDF2()], ids=["generalized_alpha", "bdf2"])
def test_history_starts_when_it_says(integrator):
    """Zero force until t = 0.02: the beam stays at rest until then, and moves after."""
    model = cable_cantilever(ac.PointForce(1.0, history=[[0.0, [0.0, 0.0]], [0.02, [0.0, 0.0]], [0.03, [0.0, -5.0]]]))
    tr = simulate(model, integrator, t_end=0.04, dt=1e-3, progress=False)
    assert tr.ok
    before = tr.t <= 0.02 + 1e-12
    assert np.max(np.abs(tr.x[before])) < 1e-15  # at rest up to the round-off of t_k = k dt
    assert np.max(np.abs(tr.x[-1])) > 1e-6


def test_slow_damped_ramp_settles_on_the_static_solution():
    """A tip force ramped over 0.5 s, held, with strong mass-proportional damping: after 2.5 s the tip is at
    the static deflection under the held force (reference: Newton, same mesh, to 1e-10)."""
    force = (0.0, -20.0)
    dyn = cable_cantilever(ac.PointForce(1.0, history=[[0.0, [0.0, 0.0]], [0.5, list(force)]]))
    tr = simulate(dyn, GeneralizedAlpha(0.8), t_end=2.5, dt=5e-3, damping=Rayleigh(mass=20.0), progress=False)
    assert tr.ok
    static = ac.solve_static(cable_cantilever(ac.PointForce(1.0, force)), ac.Newton())
    tip_dyn = tr.point_history()[-1]
    tip_static = np.asarray(static.tip()["position"])
    # near-critical damping of the first mode (omega_1 = 10.3 rad/s): each mode decays as exp(-10 t)
    assert np.allclose(tip_dyn, tip_static, atol=1e-6 * np.abs(static.tip()["displacement"][1]) + 1e-12)
