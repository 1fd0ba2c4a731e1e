"""A fixed-step run that splits the steps whose Newton iteration fails (``simulate(..., halvings=k)``).

Scene: a pinned cable pendulum falling under gravity, dt = 0.02 s, Newton capped at 4 iterations so that the
first steps fail (the predictor is too far off).  Reference: the same run at dt / 16 with the default cap.
The split run lands on the run's own time grid, and since some of its steps are shorter its error against
the reference is at most that of the unsplit dt = 0.02 run (which converges with the default cap).
"""

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate

DT = 0.02


def _model():
    mat = ac.plane_stress(2e7, 0.3, density=1000.0)
    return ac.Model(ac.Beam("cable", 1.0, 0.02, 0.02, 4), mat, [ac.Pin(0.0)], [ac.Gravity((0.0, -9.81))])


def test_failed_steps_are_split_and_the_run_keeps_its_grid():
    model, integ = _model(), GeneralizedAlpha(rho_inf=0.9)

    def tip(tr):
        return model.point(model.full(tr.x[-1]), 1.0)[0]

    failed = simulate(model, integ, t_end=0.5, dt=DT, max_iter=4)
    assert failed.status is ac.Status.NEWTON_FAILED  # off by default: the failure is reported
    split = simulate(model, integ, t_end=0.5, dt=DT, max_iter=4, halvings=4)
    assert split.status is ac.Status.CONVERGED and split.rejected > 0
    np.testing.assert_allclose(split.t, DT * np.arange(len(split.t)), rtol=0, atol=1e-12)
    assert split.t[-1] == pytest.approx(0.5, abs=1e-12)
    ref = simulate(model, integ, t_end=0.5, dt=DT / 16)
    coarse = simulate(model, integ, t_end=0.5, dt=DT)
    assert np.linalg.norm(tip(split) - tip(ref)) <= np.linalg.norm(tip(coarse) - tip(ref))


def test_too_few_halvings_still_fail_and_say_so():
    model, integ = _model(), GeneralizedAlpha(rho_inf=0.9)
    tr = simulate(model, integ, t_end=0.1, dt=DT, max_iter=2, halvings=1)
    assert tr.status is ac.Status.NEWTON_FAILED and "halving" in tr.detail


@pytest.mark.parametrize("bad", [-1, 11, 1.5, True])
def test_halvings_is_checked(bad):
    with pytest.raises(ValueError, match="^halvings: "):
        simulate(_model(), GeneralizedAlpha(), t_end=0.1, dt=DT, halvings=bad)


def test_the_chunked_time_loop_splits_too():
    model, integ = _model(), GeneralizedAlpha(rho_inf=0.9)
    per_step = simulate(model, integ, t_end=0.2, dt=DT, max_iter=4, halvings=4, time_loop="per_step")
    chunks = simulate(model, integ, t_end=0.2, dt=DT, max_iter=4, halvings=4, time_loop="chunked")
    assert chunks.time_loop == "chunked" and chunks.status is ac.Status.CONVERGED and chunks.rejected > 0
    np.testing.assert_allclose(chunks.t, per_step.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(chunks.x, per_step.x, rtol=0, atol=1e-8)  # both Newton loops stop at 1e-10


def test_a_dynamic_scene_takes_halvings_and_names_a_bad_value():
    import tomllib

    from scenes import BASE_DYNAMIC

    from ancf_casadi.app.scene import SceneError, scene_from_dict

    def scene(value):
        data = tomllib.loads(BASE_DYNAMIC)
        data["analysis"]["halvings"] = value
        return data

    assert scene_from_dict(scene(3)).analysis.halvings == 3
    with pytest.raises(SceneError, match=r"^analysis\.halvings: "):
        scene_from_dict(scene(-2))
