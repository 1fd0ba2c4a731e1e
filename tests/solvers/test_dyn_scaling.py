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

import casadi as ca
import numpy as np
import pytest
from models import pendulum

from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate
from ancf_casadi.solvers.dynamics.band import Blocks, band_functions, find_blocks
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


# ---- the block-tridiagonal LDL^T of the chunks on long meshes (band.py) ----------------------------------


def _step_sparsity(model) -> ca.Sparsity:
    from ancf_casadi.solvers.dynamics.alpha import step_graph

    _, _, _, jac = step_graph(System(model, GeneralizedAlpha(0.8)))
    return jac.sparsity() + jac.sparsity().T


@pytest.mark.parametrize("n", [1, 3, 20])
def test_the_block_ldl_solves_like_a_dense_solve(n):
    """Against numpy's dense LU on a random symmetric definite matrix of the step Jacobian's sparsity: the
    relative error is round-off (condition number below 10 by the diagonal shift)."""
    sp = _step_sparsity(dataclasses.replace(pendulum("cable", n), compiled=None))
    blocks = find_blocks(sp)
    assert blocks is not None
    if n > 1:  # the cable's nodes, the pin's two free slopes first (one element: two blocks of three)
        assert (blocks.size, blocks.offset) == (4, 2)
    factor, solve, n_factor = band_functions(sp, blocks)
    rng = np.random.default_rng(n)
    A = ca.DM(sp, rng.uniform(-1, 1, sp.nnz()))
    A = ca.project(A + A.T + 30 * ca.DM.eye(sp.size1()), sp)
    b = rng.standard_normal(sp.size1())
    x = np.array(solve(factor(A), b)).ravel()
    ref = np.linalg.solve(np.array(A), b)
    assert n_factor == 2 * blocks.size**2 * blocks.count
    assert np.abs(x - ref).max() < 1e-13 * np.abs(ref).max()


def test_a_sparsity_that_is_not_a_chain_has_no_blocks():
    n = 40
    dense_corner = ca.Sparsity.diag(n) + ca.Sparsity.triplet(n, n, [0, n - 1], [n - 1, 0])
    assert find_blocks(dense_corner) is None  # the corner coupling: a ring, not a chain
    assert find_blocks(ca.Sparsity.diag(n)) == Blocks(n, 1, 0)


def test_chunks_with_block_factors_match_the_per_step_loop(monkeypatch):
    """The chunk on the block LDL^T (forced onto a 3-element pendulum) against the interpreted per-step
    loop, 30 steps: within the Newton tolerance (1e-10 m per step)."""
    from ancf_casadi.solvers.dynamics import chunk_graph, chunked

    model = dataclasses.replace(pendulum("cable", 3), compiled=None)
    monkeypatch.setattr(chunk_graph, "SX_FACTOR_MAX", 0)
    system = System(model, GeneralizedAlpha(0.8))
    kw = dict(t_end=0.03, dt=1e-3, system=system)
    got = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", **kw)
    ref = simulate(model, GeneralizedAlpha(0.8), time_loop="per_step", **kw)
    assert system.chunk(chunked.CHUNK_STEPS, 25).n_factor == 2 * 16 * 4  # block factors, not the Jacobian
    assert got.ok and float(np.abs(got.x - ref.x).max()) < 1e-9
    mod = simulate(model, GeneralizedAlpha(0.8), time_loop="chunked", modified_newton=True, **kw)
    assert mod.ok and float(np.abs(mod.x - ref.x).max()) < 30 * 1e-10
