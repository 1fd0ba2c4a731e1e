"""The compiled evaluation path: equal to the interpreted one, cached, and falling back without a compiler.

Compiles only the planar cable kernel (8 coordinates, about a second for all three Functions) into a
per-test cache folder.
"""

from __future__ import annotations

import logging
import os
import shutil
import stat
import time

import casadi as ca
import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import (
    COMPILED,
    ENV_DISABLE,
    INTERPRETED,
    CompileOptions,
    compile_function,
    compile_kernel,
    path_of,
)
from ancf_casadi.kernels.kernel import element_kernel

HAVE_CC = shutil.which(os.environ.get("CC") or "cc") is not None
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler on this machine")

GEOM = [0.1, 0.01, 0.01]
MAT = [2e11, 0.3, 1.0]


@pytest.fixture(scope="module")
def cable_kernel():
    return element_kernel(ac.get_element("cable"), ac.Law.PLANE_STRESS)


@pytest.fixture(scope="module")
def compiled_cable(cable_kernel, tmp_path_factory):
    return compile_kernel(cable_kernel, CompileOptions(cache_dir=str(tmp_path_factory.mktemp("cache"))))


def _rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float).ravel(order="F"), np.asarray(b, dtype=float).ravel(order="F")
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@needs_cc
def test_compiled_kernel_equals_interpreted_on_random_inputs(cable_kernel, compiled_cable):
    assert compiled_cable.path == COMPILED
    ck = compiled_cable.kernel
    assert path_of(ck.hessian) == COMPILED and path_of(cable_kernel.hessian) == INTERPRETED
    rng = np.random.default_rng(0)
    for _ in range(5):
        u = 0.05 * rng.standard_normal(8)  # displacements of the order of 5 % of the element length
        for f, g in ((cable_kernel.energy, ck.energy), (cable_kernel.hessian, ck.hessian)):
            assert _rel(g(u, GEOM, MAT), f(u, GEOM, MAT)) < 1e-12
        (U0, g0), (U1, g1) = cable_kernel.gradient(u, GEOM, MAT), ck.gradient(u, GEOM, MAT)
        assert _rel(U1, U0) < 1e-12 and _rel(g1, g0) < 1e-12


@needs_cc
def test_mapped_compiled_kernel_reports_compiled_and_matches(cable_kernel, compiled_cable):
    u = 0.01 * np.random.default_rng(1).standard_normal((8, 7))
    mapped = compiled_cable.kernel.hessian.map(7)
    assert path_of(mapped) == COMPILED
    assert _rel(mapped(u, GEOM, MAT), cable_kernel.hessian.map(7)(u, GEOM, MAT)) < 1e-12


@needs_cc
def test_cache_hit_does_not_invoke_the_compiler(cable_kernel, tmp_path):
    # a compiler wrapper that counts its invocations
    counter = tmp_path / "calls"
    wrapper = tmp_path / "counting-cc"
    wrapper.write_text(f'#!/bin/sh\necho x >> "{counter}"\nexec {shutil.which("cc")} "$@"\n')
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    opt = CompileOptions(cache_dir=str(tmp_path / "cache"), compiler=str(wrapper), flags=("-O0",))
    first = compile_function(cable_kernel.energy, opt)
    assert first.path == COMPILED and not first.cache_hit and first.compile_s > 0
    assert counter.read_text().count("x") == 1
    t0 = time.perf_counter()
    second = compile_function(cable_kernel.energy, opt)
    elapsed = time.perf_counter() - t0
    assert second.path == COMPILED and second.cache_hit and second.compile_s == 0.0
    assert second.library == first.library
    assert counter.read_text().count("x") == 1  # no second compile
    assert elapsed < first.compile_s  # loading is cheaper than compiling
    # other flags are another library
    third = compile_function(cable_kernel.energy, CompileOptions(opt.enabled, ("-O1",), opt.cache_dir, opt.compiler))
    assert third.library != first.library and counter.read_text().count("x") == 2
    # no temporary build folder is left behind
    assert sorted(p.suffix for p in (tmp_path / "cache").iterdir()) == [".so", ".so"]


def test_missing_compiler_falls_back_to_interpreted(cable_kernel, tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="ancf_casadi.kernels.compiled"):
        res = compile_function(cable_kernel.energy, CompileOptions(cache_dir=str(tmp_path), compiler="no-such-cc"))
    assert res.path == INTERPRETED and res.function is cable_kernel.energy
    assert "no-such-cc" in res.reason and "no-such-cc" in caplog.text
    assert not any(tmp_path.iterdir())


def test_failing_compile_falls_back_to_interpreted(cable_kernel, tmp_path):
    res = compile_function(
        cable_kernel.energy, CompileOptions(cache_dir=str(tmp_path), flags=("--no-such-flag-for-any-cc",))
    )
    assert res.path == INTERPRETED and "failed" in res.reason
    assert not list(tmp_path.glob("*.so"))


def test_switched_off_by_option_and_environment(cable_kernel, tmp_path, monkeypatch):
    assert compile_function(cable_kernel.energy, CompileOptions(enabled=False)).path == INTERPRETED
    monkeypatch.setenv(ENV_DISABLE, "1")
    res = compile_kernel(cable_kernel, CompileOptions(cache_dir=str(tmp_path)))
    assert res.path == INTERPRETED and res.kernel == cable_kernel
    assert ENV_DISABLE in res.parts[0].reason
    assert not any(tmp_path.iterdir())


def test_bad_input_raises_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match=r"^f: "):
        compile_function("not a function")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^flags: "):
        CompileOptions(flags="-O2")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^timeout_s: "):
        CompileOptions(timeout_s=0)


@needs_cc
def test_model_on_compiled_kernel_gives_the_same_residual_and_tangent(tmp_path):
    """``Model(..., compiled=CompileOptions())`` maps the compiled element kernel over the mesh."""
    from ancf_casadi.kernels.compiled import CompileOptions

    def build(compiled=None):
        beam = ac.Beam("cable", length=1.0, height=0.01, width=0.01, n_elements=4)
        mat = ac.plane_stress(E=2e11, nu=0.3)
        loads = [ac.PointForce(at=1.0, value=(0.0, -10.0))]
        return ac.Model(beam, mat, [ac.Clamp(at=0.0)], loads, compiled=compiled)

    ref = build()
    fast = build(CompileOptions(flags=("-O1",), cache_dir=str(tmp_path)))
    assert path_of(fast.functions.residual) == COMPILED
    assert path_of(ref.functions.residual) != COMPILED
    x = 1e-3 * np.random.default_rng(2).standard_normal(ref.n_free)
    for name in ("residual", "tangent"):
        a = getattr(fast.functions, name)(x, 1.0, ref.mat, 0.0, ref.p_default)
        b = getattr(ref.functions, name)(x, 1.0, ref.mat, 0.0, ref.p_default)
        assert _rel(ca.densify(a), ca.densify(b)) < 1e-12
    sol_fast, sol_ref = ac.solve_static(fast, ac.Newton()), ac.solve_static(ref, ac.Newton())
    assert np.allclose(sol_fast.x, sol_ref.x, rtol=0, atol=1e-12)
    # IPOPT differentiates the objective's graph once: the compiled energy carries its reverse derivative
    ip_fast, ip_ref = ac.solve_static(fast, ac.Ipopt()), ac.solve_static(ref, ac.Ipopt())
    assert ip_fast.status.ok and np.allclose(ip_fast.x, ip_ref.x, rtol=0, atol=1e-12)


def test_fast_call_matches_the_plain_call_and_reuses_its_buffers(cable_kernel):
    from ancf_casadi.kernels.compiled import FastCall

    fast = FastCall(cable_kernel.gradient)
    u = 1e-2 * np.random.default_rng(4).standard_normal(8)
    U, g = fast(u, GEOM, MAT)
    U0, g0 = cable_kernel.gradient(u, GEOM, MAT)
    assert _rel(U, U0) < 1e-15 and _rel(g, g0) < 1e-15
    g_first = g
    _, g = fast(2 * u, GEOM, MAT)
    assert g is g_first  # the same array, overwritten
    assert _rel(g, cable_kernel.gradient(2 * u, GEOM, MAT)[1]) < 1e-15
    with pytest.raises(ValueError, match=r"^f: "):
        FastCall(None)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        fast(u, GEOM)  # too few arguments


def test_fast_call_writes_a_result_into_a_given_array(cable_kernel):
    """The refined static step writes the tangent straight into its solve's input buffer."""
    from ancf_casadi.kernels.compiled import FastCall

    fast = FastCall(cable_kernel.gradient)
    target = np.zeros(8)
    fast.write_output_into(1, target)
    u = 1e-2 * np.random.default_rng(5).standard_normal(8)
    _, g = fast(u, GEOM, MAT)
    assert g is target and _rel(target, cable_kernel.gradient(u, GEOM, MAT)[1]) < 1e-15
    for bad in (np.zeros(7), np.zeros(8, dtype=np.float32), np.zeros(16)[::2]):
        with pytest.raises(ValueError, match=r"^array: "):
            fast.write_output_into(1, bad)


@needs_cc
def test_a_function_calling_a_loaded_library_is_not_compiled_again(compiled_cable, tmp_path):
    # its generated code would reference the library's symbols unlinked: the process died at the first call
    u = ca.MX.sym("u", 8, 3)
    outer = ca.Function("outer", [u], [ca.sum2(compiled_cable.kernel.energy.map(3)(u, GEOM, MAT))])
    res = compile_function(outer, CompileOptions(cache_dir=str(tmp_path)))
    assert res.path == INTERPRETED and res.function is outer and "libraries" in res.reason
    assert not list(tmp_path.glob("*.so"))


@needs_cc
def test_a_compile_past_its_timeout_falls_back_and_leaves_no_compiler_running(cable_kernel, tmp_path):
    # a compiler that never finishes, with a child of its own (as cc runs cc1): both must be ended
    pidfile = tmp_path / "child.pid"
    slow = tmp_path / "slow-cc"
    slow.write_text(f'#!/bin/sh\nsleep 60 &\necho $! > "{pidfile}"\nwait\n')
    slow.chmod(slow.stat().st_mode | stat.S_IXUSR)
    opt = CompileOptions(cache_dir=str(tmp_path / "cache"), compiler=str(slow), timeout_s=1.0)
    res = compile_function(cable_kernel.energy, opt)
    assert res.path == INTERPRETED and "failed" in res.reason
    child = int(pidfile.read_text())
    time.sleep(0.2)
    stat_file = f"/proc/{child}/stat"
    if os.path.exists(stat_file):  # killed but not yet reaped by its new parent: a zombie
        state = open(stat_file).read().rsplit(")", 1)[1].split()[0]
        assert state in ("Z", "X"), f"the compiler's child is still running (state {state})"


def _pendulum(n: int, compiled: CompileOptions | None = None) -> ac.Model:
    beam = ac.Beam("cable", length=1.0, height=0.01, width=0.1, n_elements=n)
    mat = ac.plane_stress(E=2e6, nu=0.3, density=7750.0)
    return ac.Model(beam, mat, [ac.Pin(0.0)], [ac.Gravity((0.0, -9.81))], compiled=compiled)


@needs_cc
@pytest.mark.parametrize("integrator", ["generalized_alpha", "bdf2", "radau_iia"])
def test_compiled_step_gives_the_interpreted_trajectory(tmp_path, integrator):
    """With ``model.compiled`` the whole step (residual, tangent, QR solve) runs from one library; the
    trajectory equals the interpreted one (sparse LU) to round-off: both Newton iterations stop at 1e-10
    on the same iterates, so 1e-10 of the motion's size bounds the difference with margin."""
    from ancf_casadi.solvers.dynamics import BDF2, GeneralizedAlpha, RadauIIA, System, simulate

    integ = {"generalized_alpha": GeneralizedAlpha(0.8), "bdf2": BDF2(), "radau_iia": RadauIIA()}[integrator]
    ref_model = _pendulum(2)
    fast_model = _pendulum(2, CompileOptions(flags=("-O1",), cache_dir=str(tmp_path)))
    fast = System(fast_model, integ)
    assert fast.step_path == COMPILED and fast.compile_s > 0
    assert path_of(fast.stepper.function) == COMPILED
    assert System(ref_model, integ).step_path == INTERPRETED
    for modified in (False, True):
        a = simulate(ref_model, integ, t_end=0.05, dt=1e-3, modified_newton=modified)
        b = simulate(
            fast_model, integ, t_end=0.05, dt=1e-3, system=fast, modified_newton=modified, time_loop="per_step"
        )
        assert b.step_path == COMPILED and b.time_loop == "per_step"
        assert a.ok and b.ok and a.steps == b.steps == 50
        size = np.max(np.abs(a.x))
        assert size > 1e-3  # the pendulum has moved
        assert np.max(np.abs(b.x - a.x)) < 1e-10 * size
        assert np.max(np.abs(b.v - a.v)) < 1e-10 * np.max(np.abs(a.v))
    # a second system finds the step in the cache
    assert System(fast_model, integ).compile_s == 0.0


def test_compiled_step_falls_back_to_the_interpreted_step_without_a_compiler(tmp_path, caplog):
    from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, simulate

    opt = CompileOptions(compiler="no-such-compiler-xyz", cache_dir=str(tmp_path))
    model = _pendulum(2, opt)
    with caplog.at_level(logging.WARNING, logger="ancf_casadi.kernels.compiled"):
        system = System(model, GeneralizedAlpha())
    assert system.step_path == INTERPRETED and "no C compiler" in system.stepper.functions.reason
    a = simulate(_pendulum(2), GeneralizedAlpha(), t_end=0.01, dt=1e-3)
    b = simulate(model, GeneralizedAlpha(), t_end=0.01, dt=1e-3, system=system)
    assert b.ok and np.max(np.abs(b.x - a.x)) <= 1e-14 * np.max(np.abs(a.x))


@needs_cc
def test_compile_functions_builds_one_library_for_several_functions(cable_kernel, tmp_path):
    from ancf_casadi.kernels.compiled import compile_functions

    parts = compile_functions([cable_kernel.energy, cable_kernel.hessian], CompileOptions(cache_dir=str(tmp_path)))
    assert [p.path for p in parts] == [COMPILED, COMPILED]
    assert parts[0].library == parts[1].library and len(list(tmp_path.glob("*.so"))) == 1
    u = 0.05 * np.random.default_rng(5).standard_normal(8)
    assert _rel(parts[1].function(u, GEOM, MAT), cable_kernel.hessian(u, GEOM, MAT)) < 1e-12
    with pytest.raises(ValueError, match=r"^fs: "):
        compile_functions([cable_kernel.energy, cable_kernel.energy])
    with pytest.raises(ValueError, match=r"^fs: "):
        compile_functions([])


@needs_cc
def test_compiled_gradient_kernel_differentiates_like_the_interpreted_one(cable_kernel, compiled_cable):
    """The library of the gradient kernel ships no derivatives; its Function takes the interpreted kernel's
    (Jacobian, directional derivatives both ways, second order), wrapped per element or around the map,
    serial or in threads, equal to round-off (the same SX derivative graphs on the same values; 1e-12
    relative, measured 1e-14)."""
    u = ca.MX.sym("u", 8, 3)
    mat = ca.MX.sym("mat", 3)
    un = 0.05 * np.random.default_rng(5).standard_normal((8, 3))
    outs = []
    maps = [
        cable_kernel.gradient.map(3),
        compiled_cable.kernel.gradient.map(3),  # the element kernel wrapped, then mapped
        compiled_cable.mapped_gradient(3),  # the map wrapped (what the model uses): no per-element overhead
        compiled_cable.mapped_gradient(3, threads=2),
    ]
    for m in maps[1:]:
        assert path_of(m) == COMPILED
    for gm in maps:
        U, grad = gm(u, GEOM, mat)
        r, w = ca.vec(grad), ca.vertcat(ca.vec(u), mat)
        seed = ca.DM.ones(r.numel())
        second = ca.hessian(ca.sumsqr(r) + mat[0] * ca.sum2(U), w)[0]
        exprs = [ca.jacobian(r, w), ca.jtimes(r, ca.vec(u), seed[:24]), ca.jtimes(r, ca.vec(u), seed, True), second]
        outs.append(ca.Function("d", [u, mat], exprs)(un, MAT))
    for other in outs[1:]:
        for a, b in zip(other, outs[0], strict=True):
            assert _rel(ca.densify(a), ca.densify(b)) < 1e-12


def _elastica(n: int, compiled: CompileOptions | None) -> ac.Model:
    beam = ac.Beam("cable", 1.0, 0.01, 0.01, n)
    mat = ac.plane_stress(2e11, 0.3)
    ei = 2e11 * beam.second_moment
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointForce(1.0, (0.0, -2.0 * ei))], compiled=compiled)


@needs_cc
def test_continuation_on_a_compiled_model_follows_the_interpreted_path(tmp_path):
    """Arc-length continuation differentiates the residual with respect to the load factor through the
    compiled gradient kernel (it raised 'Derivatives cannot be calculated for gU_...' before).  Same
    predictor, same corrector iterates: the points agree with the interpreted ones to round-off amplified by
    the corrector (tolerance 1e-10 of the tip displacement, measured about 1e-15)."""
    ref = _elastica(4, None)
    fast = _elastica(4, CompileOptions(flags=("-O1",), cache_dir=str(tmp_path)))
    assert path_of(fast.functions.residual) == COMPILED
    a = ac.continue_path(ref, ac.ArcLength(ds=0.2), lam_end=1.0)
    b = ac.continue_path(fast, ac.ArcLength(ds=0.2), lam_end=1.0)
    assert a.status.ok and b.status.ok and len(a.points) == len(b.points) > 2
    size = np.max(np.abs(a.points[-1].x))
    assert size > 0.1  # a large deflection: P L^2 / EI = 2
    for p, q in zip(a.points, b.points, strict=True):
        assert abs(p.lam - q.lam) < 1e-10 and np.max(np.abs(p.x - q.x)) < 1e-10 * size


@needs_cc
def test_whole_trajectory_on_a_compiled_step_has_the_interpreted_sensitivities(tmp_path):
    """``trajectory_function`` on a compiled system puts the step residual into rootfinders (it raised
    'Derivatives cannot be calculated for alpha_step_residual' before: the compiled step ships none); d x_end
    / d v0 (implicit function theorem through every step) equals the interpreted one to the Newton tolerance
    (1e-10 on the step, relative 1e-8 after 10 steps, with margin)."""
    from ancf_casadi.solvers.dynamics import GeneralizedAlpha, System, trajectory_function

    integ = GeneralizedAlpha(0.8)
    jacobians = []
    for compiled in (None, CompileOptions(flags=("-O1",), cache_dir=str(tmp_path))):
        system = System(_pendulum(2, compiled), integ)
        n, steps = system.n, 10
        F = trajectory_function(system, steps, 1e-3)
        x0, v0 = ca.MX.sym("x0", n), ca.MX.sym("v0", n)
        P = ca.DM(system.n_params, steps)
        J = ca.Function("J", [x0, v0], [ca.jacobian(F(x0, v0, P)[0][:, -1], v0)])
        jacobians.append(np.array(J(np.zeros(n), np.zeros(n))))
        assert system.step_path == (INTERPRETED if compiled is None else COMPILED)
    a, b = jacobians
    assert np.max(np.abs(a)) > 1e-4  # the velocity moves the end state
    assert _rel(b, a) < 1e-8


@needs_cc
def test_compiled_energy_keeps_its_compiled_gradient_and_differentiates_twice(cable_kernel, compiled_cable):
    """The energy's library ships its reverse derivative (IPOPT's objective gradient in C); an exact Hessian
    of an objective with the strain energy (optimal control) differentiates that again, through the
    interpreted reverse derivative's Jacobian (it raised for adj1_U_... before); equal to round-off."""
    u, mat = ca.MX.sym("u", 8 * 3), ca.MX.sym("mat", 3)
    w = ca.vertcat(u, mat)
    un = 0.05 * np.random.default_rng(6).standard_normal(24)
    outs = []
    for f in (cable_kernel.energy, compiled_cable.kernel.energy):
        e = ca.sum2(f.map(3)(ca.reshape(u, 8, 3), GEOM, mat))
        exprs = [ca.gradient(e, w), ca.jtimes(e, w, ca.DM.ones(27)), ca.hessian(e * mat[1], w)[0]]
        outs.append(ca.Function("d", [u, mat], exprs)(un, MAT))
    assert path_of(compiled_cable.kernel.energy) == COMPILED
    for a, b in zip(outs[1], outs[0], strict=True):
        assert _rel(ca.densify(a), ca.densify(b)) < 1e-12
