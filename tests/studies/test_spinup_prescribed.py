"""The prescribed spin-up at constant rate: the centrifugal stretch against the analytic bar, and the
integrators' steady stretch (does generalized-alpha in absolute coordinates stretch a spinning beam?)."""

import numpy as np
import pytest

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, Newmark, RadauIIA, simulate
from ancf_casadi_studies import spinup_prescribed as sp

RATE = 6.0


def test_prestretched_state_is_the_stretched_bar_in_rigid_rotation():
    model = sp.build("cable5", 2, sp.ConstantRate(RATE))
    x0, v0 = sp.prestretched_state(model, RATE)
    q = model.full(x0)
    tip, r_x = model.point(q, sp.L)
    # u(L) = rho A w^2 L^3 / (3 EA), u'(L) = 0 (free end); the velocity is w e_z x r
    assert tip == pytest.approx([sp.L + sp.analytic_stretch(RATE), 0.0], abs=1e-12)
    assert r_x == pytest.approx([1.0, 0.0], abs=1e-12)
    qd = np.zeros_like(q)
    qd[model.free] = v0
    assert qd[model.free][1::2] == pytest.approx(RATE * q[model.free][0::2], rel=1e-12)


def test_constant_rate_elongation_converges_to_the_centrifugal_bar():
    """The full clamp fixes r_X = e_r at the hub, so the root's axial strain is held at zero (the bar's is
    rho A w^2 L^2 / (2 EA)): the elongation converges like 1/n, the error halving per mesh doubling.
    Removing that term (Richardson on n = 4, 8) leaves the O(1/n^2) mesh error (the extrapolates from
    n = 2, 4 and 4, 8 differ by 2e-4), the strain's nonlinear terms (rho A w^2 L^2 / EA = 1.5e-4 relative)
    and the step error at w h = 0.06 (1.5e-4 relative against Radau IIA): 3e-3 bounds their sum."""
    rows = sp.stretch_by_mesh("cable", (4, 8), 1e-2, 1.0, RATE)
    exact = sp.analytic_stretch(RATE)
    err4, err8 = (r["mean_elongation_m"] / exact - 1 for r in rows)
    assert -0.06 < err4 < -0.03 and 1.8 < err4 / err8 < 2.2
    assert rows[1]["richardson_1_m"] == pytest.approx(exact, rel=3e-3)


def test_generalized_alpha_does_not_stretch_a_spinning_beam():
    """Generalized-alpha blends the forces (1 - alpha_f) R(x_{n+1}) + alpha_f R(x_n), not the configurations.
    At w h = 0.12 its mean elongation at constant rate matches Radau IIA's (order 5) within 0.5 % (measured
    0.2 %, the same as Newmark's, which blends nothing).  Forces evaluated at the blended configuration
    (1 - alpha_f) x_{n+1} + alpha_f x_n, which lies inside the circle, would shorten the beam by
    alpha_f (1 - alpha_f) (w h)^2 / 2 = 1.8e-3 of its length, so the solver stretches it to compensate
    (such a variant gives 0.018 m here, 36 times the centrifugal stretch: far outside the tolerance)."""
    model = sp.build("cable", 4, sp.ConstantRate(RATE))
    start = sp.equilibrium_state(model, RATE)

    def mean_elongation(integrator) -> float:
        r = sp.constant_rate_stretch("cable", 4, integrator, 2e-2, 1.0, RATE, start)
        assert r["status"] == "converged"
        return r["mean_elongation_m"]

    radau = mean_elongation(RadauIIA())
    newmark = mean_elongation(Newmark())
    assert newmark == pytest.approx(radau, rel=5e-3)
    for rho in (0.8, 1.0):
        ga = mean_elongation(GeneralizedAlpha(rho))
        assert ga == pytest.approx(radau, rel=5e-3)
        assert abs(ga - radau) < 3 * abs(newmark - radau)  # not larger than the scheme that blends nothing


def test_elongation_of_a_straight_beam_is_its_tip_stretch():
    """On a straight beam along the hub axis, int |r_X| dX - L = x_tip - L exactly (r_X has no y-part)."""
    model = sp.build("cable", 3, sp.ConstantRate(RATE))
    x0, v0 = sp.prestretched_state(model, RATE)
    tr = simulate(model, GeneralizedAlpha(0.8), t_end=1e-3, dt=1e-3, x0=x0, v0=v0)
    stretch, _ = sp.hub_frame(tr, sp.ConstantRate(RATE))
    assert sp.elongation(tr)[0] == pytest.approx(stretch[0], abs=1e-13)
    assert stretch[0] == pytest.approx(sp.analytic_stretch(RATE), rel=1e-12)


@pytest.mark.slow
def test_spinup_cable_converges_to_the_cable5_reference():
    """The study's cable (10 elements, h = 5e-3 s) against its reference (cable5, 20 elements,
    h = 2.5e-3 s): the minimum near t = 7 s and the deflection over the run."""
    ref = sp._spin(*sp.REFERENCE, 30.0)
    m = sp.metrics(sp._spin("cable", 10, 5e-3, 30.0), (ref.t, sp.hub_frame(ref)[1]))
    assert m["status"] == "converged" and 6.0 < m["t_min_s"] < 8.0
    assert abs(m["min_error_vs_reference_m"]) < 5e-3 * abs(m["min_tip_deflection_m"])
