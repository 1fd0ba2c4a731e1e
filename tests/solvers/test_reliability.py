"""Reliability of the static solver and the diagnostics: every solve ends in bounded time with a clear word.

Reference values: the roll-up against the analytic circle of radius EI / M (pure bending of an inextensible
beam); the cantilever's largest bending strain against beam theory, M h / (2 EI); IPOPT against Newton on
the same model.
"""

import math
import time

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi import diagnostics
from ancf_casadi.diagnostics import sanity, size
from ancf_casadi.solvers.ipopt import IPOPT_LINEAR_SOLVE_DEFAULTS
from ancf_casadi.status import StepResult

E, NU, H = 2e11, 0.3, 0.01


def cantilever(element="cable", n=10, force=(0.0, -10.0), constraints=None, loads=None) -> ac.Model:
    beam = ac.Beam(element, 1.0, H, H, n)
    mat = ac.plane_stress(E, NU) if beam.element.dim == 2 else ac.isotropic(E, NU)
    cons = [ac.Clamp(0.0)] if constraints is None else constraints
    return ac.Model(beam, mat, cons, [ac.PointForce(1.0, force)] if loads is None else loads)


def rollup(element: str, n: int = 20) -> ac.Model:
    """The roll-up beam of studies/rollup.py: slender cantilever, paper clamp, tip moment 2 pi EI / L."""
    beam = ac.Beam(element, 1.0, H, H, n)
    mat = ac.plane_stress(E, NU, shear_factor=ac.paper_shear_factor(NU))
    EI = E * beam.second_moment
    return ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointMoment(1.0, 2 * math.pi * EI)])


# ---- small API defects -----------------------------------------------------------------------------------
@pytest.mark.parametrize("nu", [-12 / 11, -1.0, 0.5, float("nan"), "x"])
def test_paper_shear_factor_validates_nu(nu):
    with pytest.raises(ValueError, match=r"^nu: "):
        ac.paper_shear_factor(nu)


def test_paper_shear_factor_value():
    assert ac.paper_shear_factor(0.3) == pytest.approx(10 * 1.3 / (12 + 3.3), rel=1e-15)


@pytest.mark.parametrize("solver", ["ipopt", "newton", 1.0])
def test_solver_must_be_an_options_object(solver):
    with pytest.raises(ValueError, match=r"^solver: "):
        ac.solve_static(cantilever(), solver)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"steps": 0}, "steps"),
        ({"lam": math.inf}, "lam"),
        ({"x0": [0.0]}, "x0"),
        ({"max_halvings": -1}, "max_halvings"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        ac.solve_static(cantilever(), ac.Newton(), **kwargs)


# ---- supports --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("solver", [ac.Newton(), ac.Ipopt()])
def test_no_support_is_refused_before_any_graph(solver):
    model = cantilever(constraints=[])
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"^constraints: nothing holds the beam.*translation x, translation y"):
        ac.solve_static(model, solver)
    assert "functions" not in model.__dict__  # refused before the graphs were built
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(
    ("element", "constraints", "free"),
    [
        ("cable", [], ("translation x", "translation y", "rotation about z")),
        ("cable", [ac.Clamp(0.0)], ()),
        ("ne", [ac.Clamp(0.0, "paper")], ()),
        ("ne", [ac.Pin(0.5)], ("rotation about z",)),
        ("ne", [ac.Pin(0.0), ac.Pin(1.0)], ()),
        ("ne3d", [ac.Pin(0.0)], ("rotation about x", "rotation about y", "rotation about z")),
        ("ne3d", [ac.Pin(0.0), ac.Pin(1.0)], ("rotation about x",)),  # the twist about the axis
        ("ne3d", [ac.Symmetry()], ("translation x", "translation y", "rotation about z")),
        ("ne3d", [ac.Clamp(0.0)], ()),
    ],
)
def test_free_rigid_motions(element, constraints, free):
    assert diagnostics.free_rigid_motions(cantilever(element, 4, constraints=constraints, loads=[])) == free


def _pinned_up():
    """A pinned beam under a downward tip force, pointing straight up (the inverted equilibrium)."""
    model = cantilever(constraints=[ac.Pin(0.0)])
    q = model.q_ref.copy().reshape(-1, 2, 2)
    X = q[:, 0, 0].copy()
    q[:, 0, 0], q[:, 0, 1], q[:, 1, :] = 0.0, X, (0.0, 1.0)
    return model, (q.ravel() - model.q_ref)[model.free]


def test_a_free_rotation_warns_and_the_unstable_equilibrium_is_flagged():
    """Started pointing up, Newton converges to the inverted equilibrium: it must be reported unstable."""
    model, x0 = _pinned_up()
    with pytest.warns(diagnostics.SupportWarning, match="rotation about z"):
        sol = ac.solve_static(model, ac.Newton(), x0=x0)
    assert sol.tip()["position"][1] > 0.99  # straight up
    assert not sol.stable
    assert sol.sanity.min_eig < 0
    assert any(w.startswith("stability: ") for w in sol.warnings)


# ---- sizes -----------------------------------------------------------------------------------------------
def test_size_limits(monkeypatch):
    monkeypatch.setattr(size, "machine_memory", lambda: 16e9)
    small = cantilever(n=100)
    est = diagnostics.check_size(small)
    assert est.memory_bytes < 1e9 and est.seconds < 10
    with pytest.raises(ValueError, match=r"^n_elements: .*10000000 elements"):
        diagnostics.check_size(cantilever(n=10_000_000))
    with pytest.warns(diagnostics.SizeWarning, match=r"^n_elements: a large run"):
        diagnostics.check_size(cantilever(n=100_000))
    with pytest.raises(ValueError, match=r"^steps: "):
        diagnostics.check_size(small, load_steps=10**9)
    with pytest.raises(ValueError, match=r"^dt: "):
        diagnostics.check_size(small, time_steps=10**9)


def test_solve_static_refuses_a_mesh_that_cannot_fit(monkeypatch):
    monkeypatch.setattr(size, "machine_memory", lambda: 16e9)
    model = cantilever(n=10_000_000)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"^n_elements: "):
        ac.solve_static(model, ac.Newton())
    assert time.perf_counter() - t0 < 5.0


# ---- load stepping ---------------------------------------------------------------------------------------
class _Fake:
    """A prepared solver that accepts a step by a rule; counts its calls."""

    def __init__(self, model, accept, delay=0.0):
        self.model, self.accept, self.delay, self.calls, self.lam = model, accept, delay, [], 0.0

    def solve(self, x0, lam):
        self.calls.append(lam)
        if self.delay:
            time.sleep(self.delay)
        if self.accept(self.lam, lam):
            self.lam = lam
            return StepResult(np.asarray(x0), ac.Status.CONVERGED, 0)
        return StepResult(np.asarray(x0), ac.Status.SOLVER_ERROR, 5, "refused")


def test_stepping_cannot_loop_on_zero_length_steps():
    """The former hang: a solver that fails beyond lam = 0.5 but 'converges' in zero iterations on a step of
    zero length; halvings reset after each success, so the increment underflowed and the loop never ended."""
    model = cantilever()
    fake = _Fake(model, lambda cur, lam: lam <= 0.5 or lam == cur)
    sol = ac.solve_static(model, prepared=fake, max_halvings=10**6, raise_on_failure=False)
    assert sol.status is ac.Status.STEP_TOO_SMALL
    assert sol.lam == 0.5
    assert "minimum increment" in sol.detail
    assert len(fake.calls) < 200


def test_increments_grow_again_after_easy_steps():
    model = cantilever()
    fake = _Fake(model, lambda cur, lam: not (0.24 < lam < 0.26 and cur == 0.0))
    sol = ac.solve_static(model, prepared=fake, steps=4)
    assert sol.status is ac.Status.CONVERGED
    # 0.25 refused from 0 -> 0.125, 0.25, then the increment is back at 0.25
    np.testing.assert_allclose(sol.load_steps, [0.125, 0.25, 0.5, 0.75, 1.0])


def test_stepping_bounds_steps_and_time():
    model = cantilever()
    fake = _Fake(model, lambda cur, lam: True)
    sol = ac.solve_static(model, prepared=fake, steps=100, stepping=ac.Stepping(max_steps=5), raise_on_failure=False)
    assert sol.status is ac.Status.MAX_ITERATIONS and sol.detail.startswith("max_steps: ")
    assert len(fake.calls) == 5
    slow = _Fake(model, lambda cur, lam: True, delay=0.02)
    t0 = time.perf_counter()
    sol = ac.solve_static(model, prepared=slow, steps=1000, stepping=ac.Stepping(max_time=0.2), raise_on_failure=False)
    assert sol.detail.startswith("max_time: ")
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(
    ("name", "value"), [("min_increment", 0.0), ("max_steps", 0), ("max_time", -1.0), ("grow", 0.5)]
)
def test_stepping_options_are_validated(name, value):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        ac.Stepping(**{name: value})


# ---- IPOPT -----------------------------------------------------------------------------------------------
def test_ipopt_polishes_a_conservative_model_by_ldl_and_falls_back_to_the_lu():
    """The polish's Newton steps factorise the symmetric tangent by LDL^T, as Newton does (the sparse LU was a
    quarter of IPOPT's solve at 10^4 cable elements); where LDL^T gives no finite step, the LU takes over."""
    model = cantilever(n=50)
    newton = ac.solve_static(model, ac.Newton())
    prepared = ac.Ipopt().prepare(model)
    assert prepared.step.name() == "newton_step_ldl"
    res = prepared.solve(np.zeros(model.n_free), 1.0)
    assert res.status is ac.Status.CONVERGED
    np.testing.assert_allclose(res.x, newton.x, atol=1e-12)

    def no_pivot(*args):
        r, dx = model.functions.newton_step(*args)
        return r, np.full(model.n_free, np.nan)

    prepared.step = no_pivot
    x, norm, _ = prepared.polish(newton.x + 1e-6, 1.0)
    assert prepared.step is model.functions.newton_step and norm > 0  # accepted (residual or step)
    np.testing.assert_allclose(x, newton.x, atol=1e-12)


def test_ipopt_stop_next_to_the_solution_is_accepted_on_the_residual():
    """A tolerance below the round-off floor (roundoff lowered on purpose) makes IPOPT run to max_iter
    next to the solution (or stop there on a search direction too small: which one depends on the round-off of
    the kernel); the result is accepted on the model's residual, with Newton's accuracy."""
    model = cantilever(n=200)
    newton = ac.solve_static(model, ac.Newton())
    res = ac.Ipopt(tol=1e-16, roundoff=1e-12, max_iter=25).prepare(model).solve(np.zeros(model.n_free), 1.0)
    assert "Maximum_Iterations_Exceeded" in res.detail or "Search_Direction_Becomes_Too_Small" in res.detail
    assert res.status is ac.Status.CONVERGED
    np.testing.assert_allclose(res.x, newton.x, atol=1e-12)


def test_ipopt_converges_with_default_settings_at_1000_elements():
    """Before: max_iter (200 iterations) at every call, the tip right since iteration 7."""
    model = cantilever(n=1000)
    sol = ac.solve_static(model, ac.Ipopt())
    assert sol.status is ac.Status.CONVERGED
    assert sol.iterations < 20
    newton = ac.solve_static(model, ac.Newton())
    np.testing.assert_allclose(sol.tip()["position"], newton.tip()["position"], atol=1e-10)


def test_ipopt_linear_solves_are_judged_against_the_round_off_floor():
    """IPOPT's residual ratio |K dx - b| / (|dx| + |b|) is not relative to |K|: on 2000 cable elements the round-off
    of the scaled tangent puts it near 1e-5, IPOPT's default bound for a singular system. With the defaults the
    tangent was taken for singular and regularised (delta_w = 1e-4 at every iteration), MUMPS' pivot tolerance
    raised after each "failed" refinement, and four second-order corrections (of an NLP without constraints) per
    rejected step: 12 objective evaluations for 6 iterations. Now: no regularisation, one objective evaluation per
    line-search trial, and the result is Newton's."""
    model = cantilever(n=2000)
    prepared = ac.Ipopt().prepare(model)
    assert prepared.floor > 1e-5  # the regime: the floor is above IPOPT's default residual_ratio_singular
    res = prepared.solve(np.zeros(model.n_free), 1.0)
    stats = prepared.solver.stats()
    assert res.status is ac.Status.CONVERGED and stats["success"]
    assert max(stats["iterations"]["regularization_size"]) == 0.0
    # the start, one trial per iteration and one backtrack (the first full step fails Armijo): no corrections
    assert stats["n_call_nlp_f"] <= stats["iter_count"] + 2
    newton = ac.solve_static(model, ac.Newton())
    np.testing.assert_allclose(res.x, newton.x, atol=1e-10)
    # IPOPT's own defaults, restored through ipopt_options: the regularisation and the corrections come back
    before = ac.Ipopt(ipopt_options=IPOPT_LINEAR_SOLVE_DEFAULTS).prepare(model)
    again = before.solve(np.zeros(model.n_free), 1.0)
    stats = before.solver.stats()
    assert again.status is ac.Status.CONVERGED
    assert max(stats["iterations"]["regularization_size"]) > 0.0
    assert stats["n_call_nlp_f"] > stats["iter_count"] + 2


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ([("tol", 1e-8)], "expected a mapping"),
        ({"ipopt.tol": 1e-8}, "without the 'ipopt.' prefix"),
        ({"tol": True}, "tol: expected a number or a string"),
        ({"no_such_option": 1}, "IPOPT refuses"),
        ({"max_soc": "four"}, "IPOPT refuses"),
    ],
)
def test_ipopt_options_are_checked_before_any_solve(options, match):
    with pytest.raises(ValueError, match=f"ipopt_options: .*{match}"):
        ac.Ipopt(ipopt_options=options).prepare(cantilever())


def test_ipopt_options_reach_ipopt():
    model = cantilever(n=20)
    prepared = ac.Ipopt(ipopt_options={"max_iter": 1}, polish=0).prepare(model)
    res = prepared.solve(np.zeros(model.n_free), 1.0)
    assert prepared.solver.stats()["iter_count"] == 1 and res.status is ac.Status.MAX_ITERATIONS


@pytest.mark.slow
def test_ipopt_converges_with_default_settings_at_10000_elements():
    model = cantilever(n=10_000)
    sol = ac.solve_static(model, ac.Ipopt())
    assert sol.status is ac.Status.CONVERGED and sol.iterations < 20
    newton = ac.solve_static(model, ac.Newton())
    np.testing.assert_allclose(sol.tip()["position"], newton.tip()["position"], atol=1e-8)


def _circle_tip(k: float) -> np.ndarray:
    """Tip of the unit-length beam rolled on the circle of radius R = EI / M = 1 / (2 pi k)."""
    R = 1.0 / (2 * math.pi * k)
    return np.array([R * math.sin(1 / R), R * (1 - math.cos(1 / R))])


# tip distance / L from the exact circle with 20 elements: the cables converge (< 3e-3, studies/rollup.py);
# the continuum elements lock at this mesh (omsh 0.13 at k = 0.5, ne 2.4e-2): for them the circle
# only checks the branch, and IPOPT is checked against Newton on the same mesh.
ROLLUP_TOL = {"cable": 5e-3, "cable5": 5e-3, "omsh": 0.3}


def _check_rollup(element: str, ks, bound_s: float) -> None:
    model = rollup(element)
    prepared = ac.Ipopt().prepare(model)
    newton = ac.Newton().prepare(model)
    x, xn, lam = np.zeros(model.n_free), np.zeros(model.n_free), 0.0
    for k in ks:
        t0 = time.perf_counter()
        sol = ac.solve_static(model, lam=k, x0=x, lam0=lam, prepared=prepared)
        assert time.perf_counter() - t0 < bound_s
        ref = ac.solve_static(model, lam=k, x0=xn, lam0=lam, prepared=newton)
        x, xn, lam = sol.x, ref.x, sol.lam
        tip = np.asarray(sol.tip()["position"])
        np.testing.assert_allclose(tip, ref.tip()["position"], atol=1e-7)
        assert np.hypot(*(tip - _circle_tip(k))) < ROLLUP_TOL.get(element, 0.1), (element, k)


def test_rollup_full_circle_with_the_default_solver_cable():
    """The former hang: M = 1047.2 (k = 1) on the 20-element cable never returned (IPOPT stopped with
    Search_Direction_Becomes_Too_Small at the solution; the increment underflowed)."""
    _check_rollup("cable", (0.25, 0.5, 1.0), 30.0)


@pytest.mark.slow
@pytest.mark.parametrize("element", ["omsh", "patsh", "ne", "ne_ans", "cable5"])
def test_rollup_full_circle_with_the_default_solver(element):
    _check_rollup(element, (0.25, 0.5, 1.0), 60.0)


@pytest.mark.slow
def test_unreachable_moment_ends_in_bounded_time():
    """value = 1e7 on ne (about 9,500 turns): once silent for 590 s; now a failure within the time bound."""
    beam = ac.Beam("ne", 1.0, H, H, 20)
    model = ac.Model(beam, ac.plane_stress(E, NU), [ac.Clamp(0.0, "paper")], [ac.PointMoment(1.0, 1.0e7)])
    t0 = time.perf_counter()
    sol = ac.solve_static(model, stepping=ac.Stepping(max_time=20.0), raise_on_failure=False)
    assert not sol.status.ok
    assert time.perf_counter() - t0 < 60.0


# ---- result sanity ---------------------------------------------------------------------------------------
def test_small_deflection_is_sane():
    sol = ac.solve_static(cantilever(n=10), ac.Newton())
    EI = E * H**4 / 12
    root = 10.0 * 1.0 * H / 2 / EI  # beam theory at the clamp; the first Gauss point is 0.047 l_e from it
    assert 0.95 * root < sol.max_strain < root
    assert sol.stable and sol.sanity.min_eig > 0
    assert sol.warnings == ()


def test_axial_compression_through_the_clamp_is_flagged():
    sol = ac.solve_static(cantilever("ne", 10, (-1e8, 0.0)), ac.Newton())
    assert sol.tip()["position"][0] < 0  # folded back through its clamp
    kinds = {w.split(":")[0] for w in sol.warnings}
    assert {"strain", "support"} <= kinds


def test_huge_stretch_is_flagged():
    sol = ac.solve_static(cantilever("ne", 10, (0.0, -1e12)), ac.Newton())
    assert sol.sanity.stretch > 40
    assert any(w.startswith("stretch: ") for w in sol.warnings)
    assert sol.max_strain > 100


def test_sparse_inertia_agrees_with_the_dense_eigensolve(monkeypatch):
    stable = ac.solve_static(cantilever(n=20), ac.Newton())
    model, x0 = _pinned_up()
    with pytest.warns(diagnostics.SupportWarning):
        x_up = ac.solve_static(model, ac.Newton(), x0=x0).x
    dense = [sanity.stability(stable.model, stable.x, 1.0), sanity.stability(model, x_up, 1.0)]
    monkeypatch.setattr(sanity, "DENSE_LIMIT", 0)
    sparse = [sanity.stability(stable.model, stable.x, 1.0), sanity.stability(model, x_up, 1.0)]
    assert dense[0][1] == sparse[0][1] == 0
    assert sparse[0][0] == pytest.approx(dense[0][0], rel=1e-6)  # inverse iteration on the LDL^T factors
    assert dense[1][1] == sparse[1][1] == 1


def test_single_threaded_blas_restores_the_thread_count():
    from ancf_casadi.kernels import blas

    setter, getter = blas._openblas()
    if getter is None:
        pytest.skip("no OpenBLAS found in this process")
    before = getter()
    A = np.diag(np.arange(1.0, 81.0))
    with blas.single_threaded():
        assert getter() == 1
        assert np.linalg.eigvalsh(A)[0] == pytest.approx(1.0)
    assert getter() == before


def test_a_mesh_beyond_double_precision_is_refused_before_solving():
    """10^5 slender cubic cables: the round-off of the scaled residual (about 11 E I / L^2 by the bound,
    0.15 measured) swamps the load (0.06): both solvers once ended on noise (tip -1.2e-4 m for -0.02 m)
    after minutes.  Refused at once, naming n_elements, for the solvers that do not refine their step (IPOPT,
    Newton on the sparse LU; Newton on LDL^T refines it and solves them: tests/diagnostics/test_precision_cable.py);
    10^4 elements (bound 1.1e-2) are accepted."""
    from ancf_casadi.diagnostics import roundoff_estimate
    from ancf_casadi.solvers.ipopt import roundoff_floor

    def model(n):
        beam = ac.Beam("cable", 1.0, 0.01, 0.01, n)
        return ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -10.0))])

    small = model(200)
    assert roundoff_estimate(small) == pytest.approx(roundoff_floor(small), rel=1e-2)  # interior rows
    assert roundoff_estimate(model(10_000)) == pytest.approx(1.07e-2, rel=0.02)
    with pytest.raises(ValueError, match=r"^n_elements: .*beyond double precision"):
        ac.solve_static(model(100_000), ac.Newton(linear_solver="csparse"))
    with pytest.raises(ValueError, match=r"^n_elements: .*beyond double precision"):
        ac.solve_static(model(100_000), ac.Ipopt())
