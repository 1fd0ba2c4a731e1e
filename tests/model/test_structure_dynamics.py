"""Dynamics of jointed structures: the joints' linear map carries the mass, ``M_ff = P^T M P``.

References: (1) two collinear members joined rigidly are one beam (the joint's map is the identity on the
joined node), so their trajectories agree to round-off of the assembly order (1e-11 m over 50 steps);
(2) a hinged double pendulum of two cables under gravity: the average-acceleration Newmark scheme
(generalized-alpha, rho_inf = 1) conserves the energy of this conservative system to its time-step error
(the drift at dt = 1e-3 falls by about 4x when the step halves); a mass that missed the joined
coordinates' share, or a kinetic energy that did, shows as an O(1) imbalance.
"""

import numpy as np
import pytest
from models import double_pendulum

import ancf_casadi as ac
from ancf_casadi.model.geometry import Straight
from ancf_casadi.model.structure import Joint, Structure
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

E, H, W, RHO = 2e7, 0.02, 0.02, 1000.0
G = (0.0, -9.81)


def _material():
    return ac.plane_stress(E, 0.3, density=RHO)


def test_two_collinear_members_joined_rigidly_swing_as_one_beam():
    mat = _material()
    one = ac.Model(ac.Beam("cable", 1.0, H, W, 4), mat, [ac.Pin(0.0)], [ac.Gravity(G)])
    a = ac.Member("a", ac.Beam("cable", 0.5, H, W, 2))
    b = ac.Member("b", ac.Beam("cable", 0.5, H, W, 2, geometry=Straight(origin=(0.5, 0.0))))
    two = ac.Model(Structure((a, b), (Joint("rigid", "a", "b"),)), mat, [ac.Pin(0.0, member="a")], [ac.Gravity(G)])
    assert two.n_free == one.n_free
    integ = GeneralizedAlpha(rho_inf=0.9)
    ta = simulate(one, integ, t_end=0.05, dt=1e-3)
    tb = simulate(two, integ, t_end=0.05, dt=1e-3)
    tip_a = np.array([one.point(one.full(x), 1.0)[0] for x in ta.x])
    tip_b = np.array([two.point(two.full(x), 0.5, member="b")[0] for x in tb.x])
    assert np.abs(tip_a[-1] - tip_a[0]).max() > 1e-3  # it swings
    np.testing.assert_allclose(tip_b, tip_a, rtol=0, atol=1e-11)
    np.testing.assert_allclose(tb.energies["kinetic"], ta.energies["kinetic"], rtol=1e-9, atol=1e-14)


def test_a_hinged_double_pendulum_keeps_its_energy():
    model = double_pendulum()
    integ = GeneralizedAlpha(rho_inf=1.0)
    drift = {}
    for dt in (2e-3, 1e-3):
        tr = simulate(model, integ, t_end=0.3, dt=dt)
        assert tr.status is ac.Status.CONVERGED
        e = tr.energies["total"]
        scale = np.abs(tr.energies["kinetic"]).max()
        assert scale > 0.1 * abs(tr.energies["potential"][0] - tr.energies["potential"].min())  # it falls
        drift[dt] = np.abs(e - e[0]).max() / scale
    assert drift[1e-3] < 1e-3
    assert drift[1e-3] < 0.5 * drift[2e-3]  # the drift is the step's error, not a mass defect
    # the hinge lets the lower member turn against the upper one
    x_end = model.full(tr.x[-1])
    turn = model.rotation(x_end, 0.0, member="lower") - model.rotation(x_end, 0.5, member="upper")
    assert abs(turn) > 1e-2


def test_the_free_mass_of_a_jointed_model_is_p_transpose_m_p():
    model = double_pendulum()
    M_ff, _ = model.mass_blocks
    rng = np.random.default_rng(3)
    v = rng.standard_normal(model.n_free)
    full = model.velocity_full(v, np.zeros(model.fixed.size))
    M = np.array(model.mass.full())
    assert float(v @ np.array(M_ff.full()) @ v) == pytest.approx(float(full @ M @ full), rel=1e-13)
    # the joined node's coordinates move: the hinge shares the position, not the gradient
    assert np.abs(full).max() > 0 and full.size == model.dofs.n_dofs
