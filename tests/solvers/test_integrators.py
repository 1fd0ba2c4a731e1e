"""The integrator package: variable-step BDF2, step control, statuses, damping, threads, fresh run state,
the registry and the system checks."""

import math

import numpy as np
import pytest
from models import cable_pendulum, thick_ne_beam

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import (
    BDF2,
    HHT,
    INTEGRATORS,
    RK4,
    Adaptive,
    GeneralizedAlpha,
    Newmark,
    RadauIIA,
    Rayleigh,
    System,
    integrator_from_options,
    simulate,
)
from ancf_casadi.status import Status


@pytest.fixture(scope="module")
def tip_at_0_2(small_pendulum):
    """Radau IIA (order 5) at dt = 1e-3: within 3e-10 m of RK4 at dt = 5e-5 at t = 0.2001 (measured)."""
    return simulate(small_pendulum, RadauIIA(), t_end=0.2, dt=1e-3).point_history()[-1]


def tip_error(model, integ, t_end, dt, ref, **kw):
    tr = simulate(model, integ, t_end=t_end, dt=dt, **kw)
    assert tr.ok, tr.detail
    return float(np.linalg.norm(tr.point_history()[-1] - ref)), tr


def test_bdf2_keeps_its_accuracy_when_the_last_step_is_shortened(small_pendulum, tip_at_0_2):
    """dt = 1e-3: error 4.35e-5 at t_end = 0.2 (200 equal steps).  t_end = 0.2001 ends with a step of 1e-4;
    with the constant-step coefficients the error was 6.9e-4, with the variable-step ones it is 4.5e-5."""
    ref = simulate(small_pendulum, RadauIIA(), t_end=0.2001, dt=1e-3).point_history()[-1]
    e_uniform, _ = tip_error(small_pendulum, BDF2(), 0.2, 1e-3, tip_at_0_2)
    e_short, tr = tip_error(small_pendulum, BDF2(), 0.2001, 1e-3, ref)
    assert tr.steps == 201 and tr.t[-1] == pytest.approx(0.2001, abs=1e-15)
    assert e_uniform == pytest.approx(4.35e-5, rel=0.02)
    assert e_short < 1.2 * e_uniform


def test_bdf2_coefficients_are_exact_for_quadratics_on_uneven_steps():
    from ancf_casadi.solvers.dynamics.bdf2 import coefficients, update

    h_old, h = 0.3, 0.07
    ts = np.array([0.0, h_old, h_old + h])
    x = 1.0 + 2.0 * ts - 3.0 * ts**2  # v = 2 - 6 t, a = -6
    v = 2.0 - 6.0 * ts
    v1, a1 = update(x[2], x[1], x[0], v[1], v[0], h, coefficients(h / h_old))
    assert v1 == pytest.approx(v[2], rel=1e-13)
    assert a1 == pytest.approx(-6.0, rel=1e-12)
    assert coefficients(1.0) == (1.5, -2.0, 0.5)


@pytest.mark.parametrize("integ", [GeneralizedAlpha(0.8), BDF2()], ids=lambda i: i.name)
def test_adaptive_steps_follow_the_tolerance(integ, small_pendulum, tip_at_0_2):
    """A tighter tolerance takes more (and uneven) steps and ends closer to the reference."""
    loose, tr_loose = tip_error(small_pendulum, integ, 0.2, 1e-3, tip_at_0_2, adaptive=Adaptive(tol=1e-5))
    tight, tr_tight = tip_error(small_pendulum, integ, 0.2, 1e-3, tip_at_0_2, adaptive=Adaptive(tol=1e-7))
    assert tr_tight.steps > 2 * tr_loose.steps
    assert tight < 0.2 * loose
    assert np.ptp(np.diff(tr_tight.t)) > 1e-5  # the step changed along the run
    assert tr_tight.t[-1] == pytest.approx(0.2, abs=1e-15)


@pytest.mark.parametrize("integ", [RK4(), RadauIIA()], ids=lambda i: i.name)
def test_fixed_step_integrators_refuse_adaptive(integ, small_pendulum):
    with pytest.raises(ValueError, match=r"^adaptive: integrator"):
        simulate(small_pendulum, integ, t_end=0.01, dt=1e-3, adaptive=Adaptive(tol=1e-12))


def test_a_failed_newton_solve_is_newton_failed_not_diverged(small_pendulum):
    tr = simulate(small_pendulum, GeneralizedAlpha(0.8), t_end=0.01, dt=1e-3, max_iter=1)
    assert tr.status is Status.NEWTON_FAILED and tr.steps == 0
    assert tr.status.message.startswith("the Newton iteration")


def test_adaptive_halves_a_step_whose_newton_solve_fails(small_pendulum):
    """Four Newton iterations are not enough at dt = 0.02 but are once the step is small enough."""
    integ = GeneralizedAlpha(0.8)
    fixed = simulate(small_pendulum, integ, t_end=0.2, dt=0.02, max_iter=4)
    assert fixed.status is Status.NEWTON_FAILED
    loose = Adaptive(tol=1.0, dt_max=0.02)  # so loose that only the Newton failures shorten the step
    tr = simulate(small_pendulum, integ, t_end=0.2, dt=0.02, max_iter=4, adaptive=loose)
    assert tr.ok and tr.rejected > 0 and tr.t[-1] == pytest.approx(0.2, abs=1e-15)


def test_rk4_beyond_its_limit_is_diverged():
    from ancf_casadi.solvers.dynamics import highest_frequency

    m = cable_pendulum()
    dt = 4.0 / highest_frequency(m)
    tr = simulate(m, RK4(), t_end=200 * dt, dt=dt)
    assert tr.status is Status.DIVERGED


def test_rayleigh_damping_dissipates_the_work_of_its_force():
    """Small vibration of a clamped beam, trapezoidal rule: E_n - E_0 = -sum h v_m^T C v_m with v_m the
    mean velocity of each step (exact for the trapezoidal rule on a linear system; the vibration is small,
    so up to its nonlinearity), and the lowest mode decays about as exp(-mass t) in energy."""
    m = thick_ne_beam(2)
    v0 = np.zeros(m.n_free)
    v0[m.free_index[m.dofs.index(m.beam.n_nodes - 1, "r", 1)]] = 1e-3
    damping = Rayleigh(mass=2.0, stiffness=1e-5)
    integ = Newmark()
    system = System(m, integ, damping)
    h = 1e-4
    tr = simulate(m, integ, t_end=0.2, dt=h, v0=v0, damping=damping, system=system)
    C = np.array(system.C.full())
    vm = 0.5 * (tr.v[1:] + tr.v[:-1])
    dissipated = np.cumsum(h * np.einsum("ki,ij,kj->k", vm, C, vm))
    e = tr.energies["total"]
    assert dissipated[-1] > 0.3 * e[0]
    np.testing.assert_allclose(e[0] - e[1:], dissipated, rtol=1e-6, atol=1e-9 * e[0])
    undamped = simulate(m, integ, t_end=0.2, dt=h, v0=v0).energies["total"]
    assert abs(undamped[-1] - undamped[0]) < 1e-8 * undamped[0]


def test_threads_do_not_change_the_trajectory():
    a = simulate(cable_pendulum(threads=1), GeneralizedAlpha(0.8), t_end=0.02, dt=1e-3)
    b = simulate(cable_pendulum(threads=2), GeneralizedAlpha(0.8), t_end=0.02, dt=1e-3)
    assert a.ok and b.ok
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-13 * np.abs(a.x).max())


def test_moment_bookkeeping_is_fresh_in_every_run():
    """A pinned cable under a 50 N m root moment turns through the branch cut within 0.6 s.  A second run
    on the same system once started at -2 pi M = -314.16 J (the first run's turn count); it starts at 0."""
    beam = ac.Beam("cable", 1.0, 0.01, 0.1, 2)
    m = ac.Model(beam, ac.plane_stress(2e8, 0.3, density=7800.0), [ac.Pin(0.0)], [ac.PointMoment(0.0, 50.0)])
    integ = GeneralizedAlpha(0.8)
    system = System(m, integ)
    first = simulate(m, integ, t_end=0.6, dt=2e-3, system=system)
    assert first.ok
    pot = first.energies["potential"]
    assert pot[-1] < -50.0 * math.pi  # the root turned by more than pi: through the cut
    assert np.max(np.abs(np.diff(pot))) < 20.0  # and its work stayed continuous (a jump: 2 pi M = 314 J)
    second = simulate(m, integ, t_end=0.6, dt=2e-3, system=system)
    assert second.energies["potential"][0] == 0.0
    np.testing.assert_array_equal(second.energies["potential"], pot)


def test_a_system_serves_only_its_integrator_and_damping(small_pendulum):
    system = System(small_pendulum, GeneralizedAlpha(0.8))
    with pytest.raises(ValueError, match=r"^system: built for"):
        simulate(small_pendulum, HHT(0.1), t_end=0.01, system=system)
    with pytest.raises(ValueError, match=r"^system: built with damping"):
        simulate(small_pendulum, GeneralizedAlpha(0.8), t_end=0.01, system=system, damping=Rayleigh(1.0))
    # a System builds the step Function of its own scheme only
    assert system.stepper.function.name() == "alpha_step"


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_registry_builds_every_integrator_from_options(name):
    cls = INTEGRATORS[name]
    integ = integrator_from_options(name, {})
    assert isinstance(integ, cls) and integ.name == name


@pytest.mark.parametrize(
    ("name", "options", "key"),
    [
        ("euler", {}, "integrator"),
        ("hht", {"rho_inf": 0.5}, "rho_inf"),
        ("generalized_alpha", {"rho_inf": 1.5}, "rho_inf"),
        ("generalized_alpha", {"rho_inf": "high"}, "rho_inf"),
        ("newmark", {"beta": 0.1}, "beta"),
        ("bdf2", {"gamma": 0.5}, "gamma"),
    ],
)
def test_registry_errors_name_the_key(name, options, key):
    with pytest.raises(ValueError) as err:
        integrator_from_options(name, options)
    assert str(err.value).startswith(key + ":"), str(err.value)


def test_registry_passes_the_options():
    assert integrator_from_options("newmark", {"beta": 0.3025, "gamma": 0.6}) == Newmark(0.3025, 0.6)
    assert integrator_from_options("generalized_alpha", {"rho_inf": 0.5}) == GeneralizedAlpha(0.5)


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [({"t_end": 0.0}, "t_end"), ({"dt": float("nan")}, "dt"), ({"max_iter": 0}, "max_iter"), ({"x0": [0.0]}, "x0")],
)
def test_simulate_checks_its_input(small_pendulum, kwargs, key):
    with pytest.raises(ValueError, match=rf"^{key}:"):
        simulate(small_pendulum, **{"t_end": 0.01, **kwargs})


@pytest.mark.parametrize(("kwargs", "key"), [({"tol": 0.0}, "tol"), ({"dt_min": 1.0, "dt_max": 0.1}, "dt_min")])
def test_adaptive_checks_its_options(kwargs, key):
    with pytest.raises(ValueError, match=rf"^{key}:"):
        Adaptive(**kwargs)


@pytest.mark.parametrize("integ", [GeneralizedAlpha(0.8), BDF2(), RadauIIA()], ids=lambda i: i.name)
def test_modified_newton_agrees_with_full_newton(integ, small_pendulum):
    """The kept Jacobian changes the iterates, not the solution: both stop at |dx / scale| < 1e-10, so
    the tips agree to 1e-9 m (measured: at most 6e-11 m over the 100 steps)."""
    full = simulate(small_pendulum, integ, t_end=0.1, dt=1e-3)
    mod = simulate(small_pendulum, integ, t_end=0.1, dt=1e-3, modified_newton=True)
    assert full.ok and mod.ok and full.jacobians == 0
    assert 0 < mod.jacobians < mod.steps  # Jacobians kept across steps
    np.testing.assert_allclose(mod.point_history(), full.point_history(), rtol=0, atol=1e-9)


def test_whole_trajectory_function_matches_simulate_and_is_differentiable(small_pendulum):
    """50 steps as one casadi Function (rootfinder + mapaccum): the states agree with the Python loop
    within the Newton tolerance (measured 3e-11), and d x_end / d v0 by AD agrees with central
    differences (step 1e-6: truncation and round-off about 1e-9 relative, measured 1.5e-9)."""
    import casadi as ca

    from ancf_casadi.solvers.dynamics import trajectory_function

    integ = GeneralizedAlpha(0.8)
    system = System(small_pendulum, integ)
    steps, n = 50, small_pendulum.n_free
    F = trajectory_function(system, steps, 1e-3)
    P = ca.DM(system.n_params, steps)
    X, _ = F(np.zeros(n), np.zeros(n), P)
    tr = simulate(small_pendulum, integ, t_end=0.05, dt=1e-3, system=system)
    np.testing.assert_allclose(np.array(X).T, tr.x[1:], rtol=0, atol=1e-9)
    x0, v0 = ca.MX.sym("x0", n), ca.MX.sym("v0", n)
    J = ca.Function("J", [x0, v0], [ca.jacobian(F(x0, v0, P)[0][:, -1], v0)])
    Jn = np.array(J(np.zeros(n), np.zeros(n)))
    eps, k = 1e-6, 3
    e = np.zeros(n)
    e[k] = eps
    fd = (np.array(F(np.zeros(n), e, P)[0])[:, -1] - np.array(F(np.zeros(n), -e, P)[0])[:, -1]) / (2 * eps)
    np.testing.assert_allclose(Jn[:, k], fd, rtol=0, atol=1e-7 * np.abs(fd).max())
    with pytest.raises(ValueError, match="^integrator:"):
        trajectory_function(System(small_pendulum, BDF2()), steps, 1e-3)
