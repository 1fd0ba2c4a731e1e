"""A trajectory's coordinates and point histories on a structure of several members.

Model: the hinged double pendulum of two cables under gravity (``models.double_pendulum``).  References:
(1) the hinge: the end of the upper member and the start of the lower one are one node in every
configuration (the joint eliminates the lower node's position and sets it from the upper one's, so they
agree to round-off: 1e-12 m on positions of order 1 m); (2) the point records of ``ac.results.point`` on
``Model.full_at`` of the stored state, an independent path through the coordinates and the interpolation.
After 0.1 s the hinge has fallen by centimetres, so a trajectory that lost the joint's map fails (1) by far.
"""

import numpy as np
import pytest
from models import double_pendulum

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

ROUND_OFF = 1e-12  # m: the same node reached twice (positions of order 1 m)


@pytest.fixture(scope="module")
def run():
    model = double_pendulum()
    tr = simulate(model, GeneralizedAlpha(0.9), t_end=0.1, dt=1e-3, store_every=10, time_loop="per_step")
    assert tr.ok and len(tr.t) == 11
    return model, tr


def test_the_stored_coordinates_keep_the_hinge_closed(run):
    model, tr = run
    for k in range(len(tr.t)):
        q = tr.q(k)
        upper_end, _ = model.point(q, 0.5, member="upper")
        lower_start, _ = model.point(q, 0.0, member="lower")
        np.testing.assert_allclose(lower_start, upper_end, rtol=0, atol=ROUND_OFF)
    fallen = np.abs(model.point(tr.q(len(tr.t) - 1), 0.5, member="upper")[0] - [0.5, 0.0]).max()
    assert fallen > 1e-2  # the hinge moved: a lost joint map would open it by as much


def test_point_histories_of_each_member_agree_at_the_hinge(run):
    model, tr = run
    upper = tr.point_history(0.5, member="upper")
    lower = tr.point_history(0.0, member="lower")
    assert upper.shape == (len(tr.t), 2)
    np.testing.assert_allclose(lower, upper, rtol=0, atol=ROUND_OFF)
    upper_dofs = model.dofs.member("upper")
    qs = [model.full_at(x, t) for x, t in zip(tr.x, tr.t, strict=True)]
    ref = np.array([ac.results.point(upper_dofs, q, [0.5])[0][0] for q in qs])
    np.testing.assert_allclose(upper, ref, rtol=0, atol=ROUND_OFF)


def test_rows_default_to_the_end_of_the_tip_member(run):
    model, tr = run
    assert model.tip_member == "lower"
    tip = tr.point_history()
    np.testing.assert_allclose(tip, tr.point_history(0.5, member="lower"), rtol=0, atol=0)
    rows = tr.rows()
    np.testing.assert_allclose([[r["tip_x"], r["tip_y"]] for r in rows], tip, rtol=0, atol=0)
    assert all(r["tip_z"] == 0.0 for r in rows)
    end = [ac.results.point_record(model, tr.q(k), 0.5, "lower")["position"] for k in range(len(tr.t))]
    np.testing.assert_allclose(tip, end, rtol=0, atol=ROUND_OFF)
    hinge_rows = tr.rows(0.5, member="upper")
    hinge = [[r["tip_x"], r["tip_y"]] for r in hinge_rows]
    np.testing.assert_allclose(hinge, tr.point_history(0.0, "lower"), rtol=0, atol=ROUND_OFF)
    assert np.abs(tip[-1] - tip[0]).max() > 1e-2  # the tip swings


def test_an_unknown_member_is_refused(run):
    _, tr = run
    with pytest.raises(ValueError, match="^member: "):
        tr.point_history(member="middle")
