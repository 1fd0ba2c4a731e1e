"""The chunked time loop (many alpha steps per call) against the per-step loop it replaces.

Reference: the per-step loop on the interpreted model (full Newton to ``newton_tol`` = 1e-10 on the scaled
increment).  A chunk keeps the Jacobian of each step's predictor through the step and stops on the error
bound of the contracting iteration, so each step's solution is within the Newton tolerance of full Newton's
(the bound is below 1e-10 of the coordinates' scale, 1 m here); over the short runs below the trajectories
agree to 1e-9 m.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from models import pendulum

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompileOptions
from ancf_casadi.solvers.dynamics import HHT, Adaptive, GeneralizedAlpha, System, chunked, simulate
from ancf_casadi.status import Status

TOL_M = 1e-9


@pytest.fixture(scope="module")
def small():
    """A three-element cable pendulum and its system (generalized-alpha), shared by the tests."""
    model = dataclasses.replace(pendulum("cable", 3), compiled=None)  # interpreted, also in a compiled run
    return model, System(model, GeneralizedAlpha(0.8))


def _max_diff(a, b) -> float:
    assert a.t.shape == b.t.shape
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-15)
    return float(np.abs(a.x - b.x).max())


@pytest.mark.parametrize("t_end, store_every", [(0.06, 1), (0.063, 7)])
def test_chunks_match_the_per_step_loop(small, t_end, store_every):
    model, system = small
    kw = dict(t_end=t_end, dt=1e-3, store_every=store_every, system=system)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    assert (ref.time_loop, got.time_loop) == ("per_step", "chunked")
    assert got.ok and got.steps == ref.steps
    assert _max_diff(got, ref) < TOL_M
    np.testing.assert_allclose(got.energies["total"], ref.energies["total"], rtol=0, atol=1e-8)


def test_modified_newton_in_chunks_matches_within_the_tolerance(small):
    """Modified Newton stops on |dx| < tol with a contraction of at most 1/4 per iteration: each step within
    tol / 3 of the root, so after N steps within N tol of full Newton (N = 40 here)."""
    model, system = small
    kw = dict(t_end=0.04, dt=1e-3, system=system, modified_newton=True)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    assert got.time_loop == "chunked" and got.jacobians >= 1
    assert _max_diff(got, ref) < 40 * 1e-10


def test_a_step_that_did_not_converge_in_a_chunk_runs_step_by_step(small, monkeypatch):
    """The chunk's convergence flag of one step is cleared: that step and the rest of its chunk run through
    the per-step stepper, and the trajectory is still the per-step loop's."""
    model, system = small
    calls = []
    original = chunked.ChunkRunner.__init__

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        call = self.call

        class Flagged:
            args = call.args

            def __call__(self_inner):
                out = call()
                calls.append(1)
                if len(calls) == 1:
                    info = out[4].reshape(3, -1, order="F")
                    info[2, 10] = 0.0  # step 11 of the first chunk "did not converge"
                return out

        self.call = Flagged()

    monkeypatch.setattr(chunked.ChunkRunner, "__init__", init)
    kw = dict(t_end=0.06, dt=1e-3, system=system)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    monkeypatch.undo()
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    assert len(calls) == 2  # the first chunk (steps 11 to 50 then step by step), a second for the last 10
    assert got.ok and _max_diff(got, ref) < TOL_M


def test_newton_failure_in_a_chunk_is_reported_like_the_per_step_loop(small):
    model, system = small
    kw = dict(t_end=0.01, dt=1e-3, system=system, max_iter=1)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    assert ref.status is Status.NEWTON_FAILED and got.status is Status.NEWTON_FAILED
    assert got.t[-1] == ref.t[-1] and got.detail == ref.detail


def test_what_chunks_do_not_cover_runs_step_by_step(small):
    model, system = small
    # not compiled: the default stays per step
    assert simulate(model, GeneralizedAlpha(0.8), t_end=0.003, system=system).time_loop == "per_step"
    adaptive = Adaptive(tol=1e-3, dt_min=1e-6, dt_max=1e-2)
    tr = simulate(model, GeneralizedAlpha(0.8), t_end=0.003, system=system, adaptive=adaptive)
    assert tr.time_loop == "per_step"
    with pytest.raises(ValueError, match="^time_loop: 'chunked' does not apply: adaptive"):
        simulate(model, GeneralizedAlpha(0.8), t_end=0.003, system=system, adaptive=adaptive, time_loop="chunked")
    follower = dataclasses.replace(model, loads=[ac.FollowerForce(1.0, (0.0, -1.0))])
    with pytest.raises(ValueError, match="^time_loop: 'chunked' does not apply: a load is not conservative"):
        simulate(follower, GeneralizedAlpha(0.8), t_end=0.003, time_loop="chunked")
    with pytest.raises(ValueError, match="^time_loop: must be one of"):
        simulate(model, GeneralizedAlpha(0.8), t_end=0.003, system=system, time_loop="fast")


def test_hht_in_chunks(small):
    model, _ = small
    system = System(model, HHT(0.1))
    kw = dict(t_end=0.02, dt=1e-3, system=system)
    ref = simulate(model, HHT(0.1), time_loop="per_step", **kw)
    got = simulate(model, HHT(0.1), time_loop="chunked", **kw)
    assert got.time_loop == "chunked" and _max_diff(got, ref) < TOL_M


@pytest.mark.slow
def test_compiled_chunks_are_the_default_and_match_the_interpreted_loop(tmp_path):
    """The pendulum of the paper (Table 7), 10 cable elements, 0.2 s: compiled chunks (the default path of a
    compiled model) against the interpreted per-step loop."""
    base = pendulum("cable", 10)
    model = dataclasses.replace(base, compiled=CompileOptions(flags=("-O1",), cache_dir=str(tmp_path)))
    ref = simulate(base, GeneralizedAlpha(0.8), t_end=0.2, dt=1e-3)
    got = simulate(model, GeneralizedAlpha(0.8), t_end=0.2, dt=1e-3)
    assert (got.time_loop, got.step_path) == ("chunked", "compiled")
    assert _max_diff(got, ref) < TOL_M


def test_large_systems_factorise_with_the_sparse_ldl_of_casadi(small, monkeypatch):
    """Beyond ``SX_FACTOR_MAX`` unknowns, where the Jacobian is not block tridiagonal, the chunk keeps the
    Jacobian and factorises it in each solve (the block factors: tests/solvers/test_dyn_scaling.py)."""
    from ancf_casadi.solvers.dynamics import chunk_graph

    model, system = small
    monkeypatch.setattr(chunk_graph, "SX_FACTOR_MAX", 0)
    monkeypatch.setattr(chunk_graph, "find_blocks", lambda sp: None)
    fresh = System(model, GeneralizedAlpha(0.8))
    kw = dict(t_end=0.03, dt=1e-3)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", system=fresh, **kw)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", system=system, **kw)
    assert fresh.chunk(chunked.CHUNK_STEPS, 25).n_factor < model.n_free**2  # the Jacobian's nonzeros
    assert got.time_loop == "chunked" and _max_diff(got, ref) < TOL_M


def test_rayleigh_damping_and_a_time_history_in_chunks():
    """Damping enters the step residual and R(x1) from the step's equation; a load history acts through the
    step time: both as in the per-step loop."""
    from ancf_casadi.solvers.dynamics import Rayleigh

    base = dataclasses.replace(pendulum("cable", 3), compiled=None)
    history = ac.PointForce(1.0, history=[[0.0, (0.0, 0.0)], [0.02, (0.0, -5.0)]])
    model = dataclasses.replace(base, loads=(*base.loads, history))
    damping = Rayleigh(mass=2.0, stiffness=1e-4)
    system = System(model, GeneralizedAlpha(0.8), damping)
    kw = dict(t_end=0.04, dt=1e-3, system=system, damping=damping)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    assert got.time_loop == "chunked" and _max_diff(got, ref) < TOL_M
