"""Optimal control on the integrator's step, the hub inertia and run-level parameters of simulate.

Reference values: the rigid rotation's kinetic energy (J + rho A L^3 / 3) w^2 / 2 is exact for the cubic
cable (a straight rotating line is in its interpolation); run-level parameters against the same load given
as a value (identical arithmetic, so equal to round-off); the optimum re-simulated by ``simulate`` at the
optimiser's step (rootfinder and Newton both stop at 1e-10 scaled steps, IPOPT at 1e-8: 1e-6 m leaves
room, as the issue asks).
"""

import math

import casadi as ca
import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.control import Control, OptimalControl, Parameter
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, RadauIIA, System, simulate
from studies import slew


def test_hub_inertia_adds_J_to_the_rigid_rotation_energy():
    model = slew.build_model(3)
    bare = ac.Model(model.beam, model.material, model.constraints, model.loads)
    w = 2.0
    # rigid rotation about the pin at rate w: r = X (cos, sin), velocity w X (-sin, cos) at theta = 0
    q = model.q_ref
    v = np.zeros(model.dofs.n_dofs)
    for node in range(model.beam.n_nodes):
        X = q[model.dofs.index(node, "r", 0)]
        v[model.dofs.index(node, "r", 1)] = w * X
        v[model.dofs.index(node, "r_X", 1)] = w
    ke = {m: 0.5 * float(ca.bilin(m.mass, ca.DM(v), ca.DM(v))) for m in (model, bare)}
    beam_J = slew.RHO * slew.HEIGHT * slew.WIDTH * slew.LENGTH**3 / 3
    assert ke[bare] == pytest.approx(0.5 * beam_J * w**2, rel=1e-12)
    assert ke[model] - ke[bare] == pytest.approx(0.5 * slew.J_HUB * w**2, rel=1e-12)


def test_hub_inertia_rejects_bad_input():
    with pytest.raises(ValueError, match="^J: "):
        ac.HubInertia(-1.0)
    with pytest.raises(ValueError, match="^at: "):
        ac.Model(ac.Beam("cable", 1.0, 0.01, 0.1, 2), slew.build_model(2).material, inertias=[ac.HubInertia(1.0, 0.3)])


def test_simulate_run_parameters_match_the_load_given_as_a_value():
    model = slew.build_model(2)
    loads = [ac.PointMoment(0.0, 20.0)]
    fixed = ac.Model(model.beam, model.material, model.constraints, loads, inertias=model.inertias)
    integ = GeneralizedAlpha()
    # the run parameters go through the per-step loop: compare with the same loop (on a compiled model the
    # fixed load alone would run by chunks, whose Newton stops at the tolerance rather than at round-off)
    ref = simulate(fixed, integ, t_end=0.1, dt=0.01, time_loop="per_step")
    system = System(model, integ)
    const = simulate(model, integ, t_end=0.1, dt=0.01, params=[20.0], system=system)
    fn = simulate(model, integ, t_end=0.1, dt=0.01, params=lambda t: np.array([20.0]), system=system)
    assert np.abs(const.x - ref.x).max() < 1e-12 and np.abs(fn.x - ref.x).max() < 1e-12
    assert np.array_equal(system.p_default, model.p_default)  # the shared system keeps no run parameters
    default = simulate(model, integ, t_end=0.1, dt=0.01, system=system)  # u = 1
    assert np.abs(default.x - ref.x).max() > 1e-6
    with pytest.raises(ValueError, match="^params: "):
        simulate(model, integ, t_end=0.1, dt=0.01, params=[1.0, 2.0])


def test_ocp_rejects_bad_input():
    model = slew.build_model(2)
    with pytest.raises(ValueError, match="^controls: "):
        OptimalControl(model, (Control("F", -1, 1),), 5, 1.0)
    with pytest.raises(ValueError, match="^transcription: "):
        OptimalControl(model, (Control("u", -1, 1),), 5, 1.0, transcription="collocation")
    with pytest.raises(ValueError, match="^lower: "):
        Control("u", 1.0, -1.0)


# a tiny slew: 2 elements, a stiffer beam (E = 2e10), 50 intervals (fewer intervals end in restoration)
TINY = (2, 2e10, 50)


@pytest.fixture(scope="module")
def tiny():
    n_el, E, N = TINY
    model = slew.build_model(n_el, E)
    ocp, energy = slew.slew_problem(model, N)
    u0 = 2 * math.pi * slew.THETA * slew.J_RIGID * np.sin(2 * np.pi * ocp.times())
    ocp.warm_start(u0[None, :])
    return model, ocp, ocp.solve()


def test_tiny_slew_converges_and_resimulates(tiny):
    model, ocp, res = tiny
    assert res.success, res.status
    assert np.abs(res.u).max() <= slew.U_MAX * (1 + 1e-6)
    same = simulate(model, slew.INTEGRATOR, t_end=res.T, dt=res.dt, params=res.control)
    tips = [np.array([model.point(model.full(x), 1.0)[0] for x in xs]) for xs in (res.x, same.x)]
    assert np.linalg.norm(tips[0] - tips[1], axis=1).max() < 1e-6
    assert model.rotation(model.full(same.x[-1]), 0.0) == pytest.approx(slew.THETA, abs=1e-6)


def test_tiny_slew_beats_bang_bang(tiny):
    """In its own discretisation (the optimiser's step): on this coarse 2-element problem the step error
    re-simulated 10x finer is as large as bang-bang's vibration; the 10x-finer bar is the full study's."""
    model, ocp, res = tiny
    bang, t_bb = slew.rigid_torques()["bang_bang"]
    vib = {}
    for name, fn, T in (("optimal", res.control, res.T), ("bang_bang", bang, t_bb)):
        tr = simulate(model, slew.INTEGRATOR, t_end=T + 1.0, dt=res.dt, params=fn)
        vib[name] = slew.residual_vibration(slew.history(model, tr, fn), T)
    assert vib["optimal"] < 0.1 * vib["bang_bang"], vib


@pytest.mark.slow
def test_slew_study_full(tmp_path):
    """The issue's bar: re-simulation to 1e-6 m, residual vibration 10x below both rigid torques."""
    s = slew.run(fast=False)["summary"]
    assert s["optimal"]["success"] and s["optimal"]["resimulation_error_m"] < 1e-6
    assert s["ratio_to_optimal"]["bang_bang"] >= 10 and s["ratio_to_optimal"]["smooth"] >= 10


# ---- a small cantilever on a tip-force control: Radau IIA, free parameters, paths, export ----------
# 2 cable elements of the slew's section (E = 2e9: first mode 0.82 Hz), clamped, a tip force F(t) in y;
# nearly linear (tip 5 cm), so that IPOPT converges in a few iterations on few intervals.
TARGET, N_SMALL = 0.05, 6


def cantilever(E: float = 2e9, extra: bool = False) -> ac.Model:
    beam = ac.Beam("cable", 1.0, 0.01, 0.1, 2)
    loads = [ac.PointForce(1.0, (0.0, 1.0), param="F")]
    if extra:  # a second load whose scale s is a free parameter
        loads.append(ac.PointForce(0.5, (0.0, 1.0), param="s"))
    return ac.Model(beam, ac.Material(ac.Law.PLANE_STRESS, E, 0.3, 7750.0), [ac.Clamp(0.0)], loads)


def tip_y(model, xs) -> np.ndarray:
    return np.array([model.point(model.full(x), 1.0)[0][1] for x in xs])


def reach(model, integrator=None, transcription="single", free=(), N=N_SMALL) -> OptimalControl:
    """Least effort plus terminal kinetic energy, the tip at TARGET at T = 1 s."""
    ocp = OptimalControl(model, (Control("F", -10, 10),), N, 1.0, integrator, transcription=transcription, free=free)
    out = ocp.outputs
    ocp.subject_to(out.point(ocp.x(-1), 1.0)[1] == TARGET)
    ocp.minimize(ocp.effort() + 100 * out.kinetic(ocp.v(-1)))
    ocp.warm_start(np.full((1, N + 1), 2.5))
    return ocp


@pytest.mark.parametrize("integ", [GeneralizedAlpha(0.8), RadauIIA()], ids=["alpha", "radau"])
def test_rollout_is_simulate_on_coarse_steps(integ):
    """Defect: casadi's Newton rootfinder line-searches by default and stalled at h = 0.1 (residual 99
    after 25 iterations, a tip 2 m off) where simulate's full Newton steps converge; now the same steps."""
    model = cantilever()
    ocp = OptimalControl(model, (Control("F", -10, 10),), 10, 1.0, integ)
    u = np.full((1, 11), 2.5)
    Z = ocp.rollout(u)
    tr = simulate(model, integ, t_end=1.0, dt=0.1, params=[2.5])
    assert tr.status.name == "CONVERGED"
    assert np.abs(tr.x - Z[: ocp.n].T).max() < 1e-8  # both Newton iterations stop at 1e-10 scaled steps


@pytest.mark.slow
def test_radau_single_shooting_resimulates():
    """Radau IIA steps in the OCP: the optimum re-simulated by simulate(RadauIIA) at the optimiser's step
    (rootfinder and Newton stop at 1e-10 scaled steps: 1e-6 m leaves room).  Slow: the exact Hessian
    through the three-stage rootfinder costs about 10x the alpha step's (the default run checks the Radau
    interval against simulate in test_rollout_is_simulate_on_coarse_steps)."""
    model = cantilever()
    ocp = reach(model, RadauIIA())
    res = ocp.solve()
    assert res.success, res.status
    same = simulate(model, RadauIIA(), t_end=res.T, dt=res.dt, params=res.control)
    assert np.abs(tip_y(model, same.x) - tip_y(model, res.x)).max() < 1e-6
    assert tip_y(model, same.x)[-1] == pytest.approx(TARGET, abs=1e-6)


@pytest.fixture(scope="module")
def small():
    model = cantilever()
    ocp = reach(model)
    return model, ocp, ocp.solve()


def test_integral_and_path_quantities_match_the_trajectory(small):
    """ocp.integral against the trapezoidal rule computed from the optimum's states by the model's own
    numeric point and mass (an independent evaluation); ocp.at_nodes against the same numbers."""
    model, ocp, res = small
    assert res.success, res.status
    out = ocp.outputs
    y2 = ocp.integral(lambda x, v, mat: out.point(x, 1.0)[1] ** 2)
    ke = ocp.integral(lambda x, v, mat: out.kinetic(v))
    free = model.free.tolist()
    M = np.array(ca.densify(model.mass[free, free]))
    h = res.dt
    y = tip_y(model, res.x)
    k = np.array([0.5 * v @ M @ v for v in res.v])
    trap = lambda f: h * (f.sum() - 0.5 * (f[0] + f[-1]))  # noqa: E731
    assert float(ocp.opti.debug.value(y2)) == pytest.approx(trap(y**2), rel=1e-10)
    assert float(ocp.opti.debug.value(ke)) == pytest.approx(trap(k), rel=1e-10)
    nodes = np.asarray(ocp.opti.debug.value(ocp.at_nodes(lambda x, v, mat: out.point(x, 1.0)[1]))).ravel()
    assert np.abs(nodes - y).max() < 1e-12


def test_path_constraint_bounds_the_tip_velocity(small):
    """A bound on the tip velocity at every node, 0.7x the unconstrained optimum's peak: active, met."""
    model, ocp0, free_res = small
    out0 = ocp0.outputs
    speed = lambda res: np.array([float(out0.velocity(ca.DM(v), 1.0)[1]) for v in res.v])  # noqa: E731
    bound = 0.7 * np.abs(speed(free_res)).max()
    ocp = reach(model)
    out = ocp.outputs
    ocp.path(lambda x, v, mat: out.velocity(v, 1.0)[1], -bound, bound)
    ocp.path(lambda x, v, mat: out.axial_strain(x, 0.5), upper=1e-3)  # inactive: a strain bound builds
    res = ocp.solve()
    assert res.success, res.status
    assert np.abs(speed(res)).max() <= bound * (1 + 1e-6)
    assert np.abs(speed(res)).max() >= bound * (1 - 1e-3)  # active
    assert tip_y(model, res.x)[-1] == pytest.approx(TARGET, abs=1e-6)
    assert res.objective > free_res.objective


def test_to_function_and_resume_match_a_fresh_solve(small):
    """A parametric re-solve at E x 1.3: the exported Function and solve(resume=True) against a fresh
    problem on a model with that E (IPOPT tol 1e-8 on controls of order 1: 1e-6 of the bound)."""
    model, _, res = small
    ocp = reach(model)  # its own problem: the re-solves change its material (the fixture's stays as solved)
    assert ocp.solve().success
    mat = np.array(model.mat) * np.array([1.3, 1.0, 1.0])
    fresh = reach(cantilever(1.3 * 2e9)).solve()
    assert fresh.success, fresh.status
    assert np.abs(fresh.u - res.u).max() > 1e-2  # the change of E changes the optimum
    f = ocp.to_function("reach", [ocp.mat_parameter], [ocp.U])
    assert np.abs(np.asarray(f(mat)) - fresh.u).max() < 1e-5
    again = ocp.solve(mat=mat, resume=True)
    assert again.success and np.abs(again.u - fresh.u).max() < 1e-5
    assert again.iterations <= fresh.iterations


@pytest.mark.parametrize("which", ["E", "load"])
def test_free_parameter_is_found_and_resimulates(which):
    """A free parameter as a decision variable: the controls are fixed (a ramp), the parameter is found
    such that the tip reaches its value at T under the true parameter; the found value re-simulated by a
    forward simulate (on a model with that E, or with res.control carrying the load scale) to 1e-6 m."""
    ramp = np.linspace(0.0, 2.5, N_SMALL + 1)
    integ = GeneralizedAlpha(0.8)
    if which == "E":
        model, true = cantilever(2e9), 2e9
        ref = simulate(
            model,
            integ,
            t_end=1.0,
            dt=1.0 / N_SMALL,
            params=lambda t: np.interp(t, np.linspace(0, 1, N_SMALL + 1), ramp)[None],
        )
        free = (Parameter("E", 2e8, 2e10, 1.2e9),)
    else:
        model, true = cantilever(2e9, extra=True), 1.5
        p = lambda t: np.array([np.interp(t, np.linspace(0, 1, N_SMALL + 1), ramp), true])  # noqa: E731
        ref = simulate(model, integ, t_end=1.0, dt=1.0 / N_SMALL, params=p)
        free = (Parameter("s", -5.0, 5.0, 0.5),)
    target = tip_y(model, ref.x)[-1]
    ocp = OptimalControl(model, (Control("F", -10, 10),), N_SMALL, 1.0, integ, free=free)
    ocp.subject_to(ocp.U[0, :].T == ca.DM(ramp))
    ocp.subject_to(ocp.outputs.point(ocp.x(-1), 1.0)[1] == target)
    ocp.minimize(ocp.effort())
    ocp.warm_start(ramp[None, :])
    res = ocp.solve()
    assert res.success, res.status
    name = free[0].name
    assert res.free[name] == pytest.approx(true, rel=1e-6)
    if which == "E":
        found = ac.Model(
            model.beam, ac.Material(ac.Law.PLANE_STRESS, res.free["E"], 0.3, 7750.0), model.constraints, model.loads
        )
        assert res.mat[0] == res.free["E"]
    else:
        found = model
    check = simulate(found, integ, t_end=1.0, dt=res.dt, params=res.control)
    assert tip_y(found, check.x)[-1] == pytest.approx(target, abs=1e-6)


def test_free_parameters_and_helpers_reject_bad_input():
    model = cantilever(extra=True)
    c = (Control("F", -1, 1),)
    with pytest.raises(ValueError, match="^guess: "):
        Parameter("E", 1e9, 2e9, 5e9)
    with pytest.raises(ValueError, match="^lower: "):
        Parameter("nu", -0.2, 0.4, 0.3, log=True)
    with pytest.raises(ValueError, match="^free: "):
        OptimalControl(model, c, 5, 1.0, free=(Parameter("rho", 1.0, 2.0, 1.5),))
    with pytest.raises(ValueError, match="^free: "):
        OptimalControl(model, c, 5, 1.0, free=(Parameter("F", 1.0, 2.0, 1.5),))  # a control already
    with pytest.raises(ValueError, match="^transcription: "):
        OptimalControl(model, c, 5, 1.0, RadauIIA(), transcription="direct")
    with pytest.raises(ValueError, match="^integrator: "):
        OptimalControl(model, c, 5, 1.0, ac.solvers.dynamics.BDF2())
    ocp = OptimalControl(model, c, 5, 1.0, free=(Parameter("s", -1.0, 1.0, 0.0),))
    with pytest.raises(ValueError, match="^lower: "):
        ocp.path(lambda x, v, mat: x[0], 1.0, 0.0)
    with pytest.raises(ValueError, match="^fn: "):
        ocp.integral(lambda x, v, mat: x)
    with pytest.raises(ValueError, match="^name: "):
        ocp.parameter("E")
