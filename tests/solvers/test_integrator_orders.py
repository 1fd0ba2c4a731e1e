"""The observed order of convergence of every registered integrator against the order it declares.

Problem: ``models.cable_pendulum()`` (two cubic cables, pinned, under gravity: smooth large motion,
omega_max ~ 3e3 rad/s), the tip at t = 0.2 s.  Reference: Radau IIA (order 5) at dt = 1.25e-4, within
4e-14 m of RK4 at dt = 2.5e-5, which is itself within 5e-13 m of RK4 at dt = 5e-5 (measured): the
reference is good to about 1e-13 m.

Steps: down ``LADDER`` from its largest step, skipping the runs that fail (an explicit scheme beyond its
stability limit) and stopping at the first error below ``FLOOR`` (20 times the reference's own error, so
that it moves a fitted order by less than 0.05): the last ``POINTS`` errors, at the smallest steps, where
the error is asymptotic.  The order is the least-squares slope of log(error) against log(dt).  Measured
fits: the alpha family 1.99-2.00, bdf2 1.93 (dt = 1.25e-4 to 5e-4), rk4 3.95 (same steps), radau_iia 4.88
(dt = 5e-4 to 2e-3): within ``TOLERANCE`` of their orders, while an order off by one is not.
"""

import numpy as np
import pytest

from ancf_casadi.solvers.dynamics import INTEGRATORS, RadauIIA, simulate

T_END = 0.2
LADDER = tuple(4e-3 / 2**k for k in range(6))  # 4e-3 ... 1.25e-4
FLOOR = 2e-12
POINTS = 3
TOLERANCE = 0.3


@pytest.fixture(scope="module")
def reference_tip(small_pendulum):
    return simulate(small_pendulum, RadauIIA(), t_end=T_END, dt=1.25e-4).point_history()[-1]


def observed_order(model, integrator, reference) -> tuple[float, dict[float, float]]:
    """The fitted order and the errors it is fitted to (dt -> tip error in m)."""
    errors: dict[float, float] = {}
    for dt in LADDER:
        run = simulate(model, integrator, t_end=T_END, dt=dt)
        if not run.ok:
            continue
        error = float(np.linalg.norm(run.point_history()[-1] - reference))
        if error <= FLOOR:
            break
        errors[dt] = error
    errors = dict(list(errors.items())[-POINTS:])
    assert len(errors) == POINTS, f"{integrator.name}: too few steps to fit ({errors})"
    slope = np.polyfit(np.log(list(errors)), np.log(list(errors.values())), 1)[0]
    return float(slope), errors


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_every_registered_integrator_converges_at_its_declared_order(name, small_pendulum, reference_tip):
    cls = INTEGRATORS[name]
    assert hasattr(cls, "order"), f"{cls.__name__} declares no order"
    integrator = cls()
    order, errors = observed_order(small_pendulum, integrator, reference_tip)
    assert order == pytest.approx(integrator.order, abs=TOLERANCE), errors
