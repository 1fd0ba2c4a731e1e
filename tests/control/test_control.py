"""Inverse statics and shape control (ancf_casadi.control) on small meshes.

Reference values: the identification's truth is the forward equilibrium at known parameters (the data are
computed, so the exact estimate must return them to the solver's tolerance: IPOPT at 1e-10 on the scaled
problem recovers E to about 1e-12 relative here, so 1e-8 leaves room); noisy estimates are checked against
their own Gauss–Newton standard deviation; shape-control optima against the forward static solve.
"""

import numpy as np
import pytest
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.control import Identification, ShapeControl, forward_check, observe, point_forces

E_TRUE = 2e11


@pytest.fixture(scope="module")
def thick():
    """The thick Table 5 beam (1e8 N at the tip), NE, 4 elements."""
    return build_model(CASES["thick_force"], "ne", 4)


@pytest.fixture(scope="module")
def ident_E(thick):
    idf = Identification(thick, points=(1.0,), unknowns=("E",))
    x, ok = idf.forward({})
    assert ok
    return idf, idf.measure(x)


@pytest.mark.parametrize("factor", [0.1, 10.0])
def test_identification_recovers_E_from_a_guess_10x_off(ident_E, factor):
    idf, data = ident_E
    est = idf.solve(data, {"E": factor * E_TRUE})
    assert est.success, est.return_status
    assert abs(est.values["E"] / E_TRUE - 1) < 1e-8
    assert est.iterations < 30
    assert est.n_variables == idf.model.n_free + 1 and est.n_constraints == idf.model.n_free


def test_full_space_problem_alone_from_a_far_guess_does_not_find_E(ident_E):
    """Why the approach phase exists: IPOPT on the full-space problem from the equilibrium at a guess 10x
    off ends elsewhere (max_iter, another solution of R = 0) on this beam for at least one of the guesses,
    where :meth:`Identification.solve` succeeds for both."""
    idf, data = ident_E
    failed = []
    for factor in (0.1, 10.0):
        x0, _ = idf.forward({"E": factor * E_TRUE})
        w0 = np.concatenate([x0 / idf.calls.d, idf._psi({"E": factor * E_TRUE})])
        out = idf.solver(x0=w0, p=data, lbg=0, ubg=0, lbx=idf.lbw, ubx=idf.ubw)
        E = E_TRUE * np.exp(float(out["x"][-1]))
        failed.append(abs(E / E_TRUE - 1) > 1e-3 or not idf.solver.stats()["success"])
    assert any(failed)


def test_identification_of_E_and_nu_from_the_tip(thick):
    idf = Identification(thick, points=(1.0,), unknowns=("E", "nu"))
    data = idf.measure(idf.forward({})[0])
    for guess in ({"E": 2e10, "nu": 0.2}, {"E": 2e12, "nu": 0.4}):
        est = idf.solve(data, guess)
        assert est.success, est.return_status
        assert abs(est.values["E"] / E_TRUE - 1) < 1e-8
        assert abs(est.values["nu"] - 0.3) < 1e-7


def test_identification_of_the_load_factor(thick):
    """``lam`` scales the model's own loads (here the 1e8 N tip force): recovered from a third of it."""
    idf = Identification(thick, points=(0.5, 1.0), unknowns=("lam",))
    data = idf.measure(idf.forward({"lam": 0.8})[0])
    est = idf.solve(data, {"lam": 0.3})
    assert est.success, est.return_status
    assert est.values["lam"] == pytest.approx(0.8, rel=1e-8)


@pytest.fixture(scope="module")
def ident_noisy(thick):
    forces = point_forces(thick, (0.5,), axes=(1,))
    sigma = 1e-4
    idf = Identification(thick, points=(0.2, 0.4, 0.6, 0.8, 1.0), unknowns=("E",), forces=forces, noise_std=sigma)
    truth = {"E": E_TRUE, forces.labels[0]: -5e7}
    return idf, idf.measure(idf.forward(truth)[0]), sigma, forces.labels[0]


def test_noisy_estimates_lie_within_their_gauss_newton_confidence(ident_noisy):
    idf, clean, sigma, label = ident_noisy
    z_E, z_F = [], []
    for seed in range(5):
        data = clean + np.random.default_rng(seed).normal(0.0, sigma, clean.size)
        est = idf.solve(data, {"E": 0.1 * E_TRUE})
        assert est.success, est.return_status
        z_E.append((est.values["E"] - E_TRUE) / est.std["E"])
        z_F.append((est.values[label] + 5e7) / est.std[label])
    assert np.all(np.abs(z_E) < 3) and np.all(np.abs(z_F) < 3)
    # the reported std is the spread, not a bound far above it
    assert 0.2 < np.sqrt(np.mean(np.square(z_E))) < 2.5


def test_covariance_scales_with_the_noise_level(thick, ident_noisy):
    idf, clean, sigma, _ = ident_noisy
    est = idf.solve(clean, {"E": 0.5 * E_TRUE})
    assert abs(est.values["E"] / E_TRUE - 1) < 1e-8
    # std proportional to sigma: the Gauss–Newton covariance sigma^2 (J^T J)^-1; check against a finite
    # difference of the measurements w.r.t. E (independent of the NLP's sensitivity Function)
    h = 1e-6
    y_p = idf.measure(idf.forward({"E": E_TRUE * (1 + h), idf.names[1]: -5e7})[0])
    y_m = idf.measure(idf.forward({"E": E_TRUE * (1 - h), idf.names[1]: -5e7})[0])
    f = point_forces(thick, (0.5,), axes=(1,))
    g_p = idf.measure(idf.forward({"E": E_TRUE, f.labels[0]: -5e7 * (1 + h)})[0])
    g_m = idf.measure(idf.forward({"E": E_TRUE, f.labels[0]: -5e7 * (1 - h)})[0])
    J = np.column_stack([(y_p - y_m) / (2 * h * E_TRUE), (g_p - g_m) / (2 * h * 5e7) * -1])
    cov = sigma**2 * np.linalg.inv(J.T @ J)
    assert est.std["E"] == pytest.approx(np.sqrt(cov[0, 0]), rel=1e-4)


def test_exported_function_re_solves_for_new_data(ident_noisy):
    idf, clean, _, label = ident_noisy
    est = idf.solve(clean, {"E": E_TRUE})
    fn = idf.to_function(est)
    other = idf.measure(idf.forward({"E": 1.5e11, label: -4e7})[0])
    theta = np.asarray(fn(other)).ravel()
    assert theta[0] == pytest.approx(1.5e11, rel=1e-8)
    assert theta[1] == pytest.approx(-4e7, rel=1e-7)


def test_bad_input_raises_before_any_solve(thick, ident_E):
    with pytest.raises(ValueError, match="^unknowns:"):
        Identification(thick, points=(1.0,), unknowns=("G",))
    with pytest.raises(ValueError, match="^noise_std:"):
        Identification(thick, points=(1.0,), noise_std=-1.0)
    with pytest.raises(ValueError, match="^points:"):
        Identification(thick, points=(2.0,))
    idf, data = ident_E
    with pytest.raises(ValueError, match="^data:"):
        idf.solve(data[:1])
    with pytest.raises(ValueError, match="^guess:"):
        idf.solve(data, {"E": -1.0})


def test_observation_and_force_basis_match_the_model(thick, rng):
    obs = observe(thick, (0.3, 1.0))
    x = 1e-2 * rng.standard_normal(thick.n_free)
    q = thick.full(x)
    expect = np.concatenate([thick.point(q, X)[0] - thick.point(thick.q_ref, X)[0] for X in (0.3, 1.0)])
    np.testing.assert_allclose(obs(x), expect, atol=1e-14)
    fb = point_forces(thick, (0.5, 1.0))
    u = np.array([1.0, -2.0, 3.0, 4.0])
    direct = sum(ld.generalized_force(thick.dofs)[thick.free] for ld in fb.loads(u))
    np.testing.assert_allclose(fb.matrix @ u, direct, atol=1e-12)


@pytest.fixture(scope="module")
def planar_shape():
    beam = ac.Beam("cable", 1.0, 0.01, 0.01, 6)
    model = ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)])
    forces = point_forces(model, (1 / 3, 2 / 3, 1.0))
    return model, forces, ShapeControl(model, forces, (1.0,))


def test_shape_control_optimum_is_stable_and_reached_by_the_forward_solve(planar_shape):
    model, forces, sc = planar_shape
    res = sc.solve((0.75, -0.6))
    assert res.success, res.return_status
    assert res.target_error < 1e-9
    assert res.stable and res.min_eig > 0
    diff, converged = forward_check(model, forces, res)
    assert converged and diff < 1e-8


@pytest.mark.parametrize("tip_force", [100.0, 300.0, 800.0])
def test_shape_control_beats_a_single_tip_force(planar_shape, tip_force):
    """A tip force alone that reaches the target is feasible, so the least-effort optimum costs less; it is
    stable and the forward solve reaches it.  (From the straight reference the 300 N target stops at
    max_iter with ten times the force on this mesh.)"""
    model, forces, sc = planar_shape
    loaded = ac.Model(model.beam, model.material, model.constraints, [ac.PointForce(1.0, (0.0, -tip_force))])
    target = np.round(ac.solve_static(loaded, steps=5).tip()["position"], 3)
    res = sc.solve(target)
    assert res.success and res.stable and res.target_error < 1e-9
    assert res.effort < tip_force**2
    diff, converged = forward_check(model, forces, res)
    assert converged and diff < 1e-8
    naive = sc.solve(target, start="reference")
    assert naive.stable == (naive.min_eig > 0)
    assert naive.effort >= res.effort * (1 - 1e-6) or not naive.success


def test_shape_control_export_and_input_checks(planar_shape):
    model, forces, sc = planar_shape
    res = sc.solve((0.8, -0.5))
    fn = sc.to_function(res)
    near = np.array([0.79, -0.52])
    direct = sc.solve(near)
    np.testing.assert_allclose(np.asarray(fn(near)).ravel(), direct.u, rtol=1e-6, atol=1e-6 * np.abs(direct.u).max())
    with pytest.raises(ValueError, match="^targets:"):
        sc.solve((0.8, -0.5, 0.1))
    with pytest.raises(ValueError, match="^start:"):
        sc.solve((0.8, -0.5), start="random")
    with pytest.raises(ValueError, match="^forces:"):
        ShapeControl(model, None, (1.0,))


def test_spatial_shape_control():
    beam = ac.Beam("omsh3d", 1.0, 0.01, 0.01, 4)
    model = ac.Model(beam, ac.isotropic(2e11, 0.0), [ac.Clamp(0.0)])
    forces = point_forces(model, (1 / 3, 2 / 3, 1.0))
    assert forces.n == 9
    sc = ShapeControl(model, forces, (1.0,))
    res = sc.solve((0.9, -0.3, 0.25))
    assert res.success and res.target_error < 1e-9
    diff, converged = forward_check(model, forces, res)
    assert converged and res.stable and diff < 1e-8
    assert abs(res.positions[2] - 0.25) < 1e-9  # out of the plane
