"""Error estimates, model selection to a tolerance and the work-precision sweep.

True errors are against the converged references of ``studies/data/work_precision_references.csv``, of the
physics the selection assumes (``Choice.physics``): the continuum (NE on fine meshes, Richardson-
extrapolated: estimated error 5e-8 m on the slender beam, 2e-9 m on the thick one, 1.3e-7 m on the elastica,
all below a tenth of the tightest tolerance tested, rtol = 1e-5: 2e-7 m, 1.9e-6 m, 9.8e-6 m) or, with
``section="rigid"``, the Green rod (``analytic.solve_rod``, 1e-12 m).
"""

import math

import numpy as np
import pytest
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.selection.estimate import (
    asymptotic,
    mesh_estimate,
    observed_order,
    richardson,
    solution_estimate,
    static_tip,
    step_doubling,
)
from ancf_casadi.selection.model_error import static_strain_ratio
from ancf_casadi.selection.models import choose_model, median_cpu, shear_ratio
from ancf_casadi_studies import selection_table as st
from ancf_casadi_studies import work_precision as wp

REF = {k: np.array(v) for k, v in wp.TABLE_REFERENCES.items()}
CASE = {"table2": "slender_force", "table5": "thick_force"}


def true_error(scene: str, model: ac.Model) -> float:
    return float(np.linalg.norm(static_tip(model) - REF[scene]))


# ---- estimates on synthetic sequences: exact answers -------------------------------------------------------
def test_richardson_recovers_the_order_and_the_error_of_a_power_law():
    meshes = (10, 20, 40)
    values = [2.0 + 3.0 / n**2 for n in meshes]
    est = richardson(meshes, values, nominal_order=4)
    assert est.order_source == "observed" and est.order == pytest.approx(2.0, abs=1e-8)
    assert est.estimated_error == pytest.approx(3.0 / 40**2, rel=1e-8)
    assert est.extrapolated[0] == pytest.approx(2.0, abs=1e-12)


def test_richardson_with_an_uneven_ratio():
    meshes = (10, 25, 40)
    values = [1.0 - 0.5 / n**1.5 for n in meshes]
    assert observed_order(meshes, abs(values[0] - values[1]), abs(values[1] - values[2])) == pytest.approx(1.5)
    assert richardson(meshes, values, 2).estimated_error == pytest.approx(0.5 / 40**1.5, rel=1e-8)


def test_two_meshes_or_a_non_converging_sequence_fall_back_to_the_nominal_order():
    est = richardson((10, 20), [1.0 + 1 / 100, 1.0 + 1 / 400], 2)
    assert est.order_source == "nominal" and est.estimated_error == pytest.approx(1 / 400)
    est = richardson((10, 20, 40), [1.0, 1.1, 1.0], 2)  # differences do not shrink
    assert est.order_source == "nominal" and est.order == 2


def test_step_doubling_of_a_second_order_history():
    t = np.linspace(0, 1, 11)[:, None]
    exact = np.hstack([np.sin(t), np.cos(t)])
    coarse, fine = exact + 4e-4 * t, exact + 1e-4 * t  # error C dt^2 at dt and dt/2
    est = step_doubling(coarse, fine, order=2, dt=0.01)
    assert est.estimated_error == pytest.approx(1e-4 * math.sqrt(2), rel=1e-9)  # the fine run's true error
    assert est.steps == (0.01, 0.005)


def test_an_observed_order_above_the_asymptotic_one_is_capped():
    meshes = (10, 20, 40)
    values = [1.0 + 1.0 / n**3 for n in meshes]  # a pre-asymptotic third order for a second-order element
    est = richardson(meshes, values, 2, max_order=2)
    assert est.order_source == "capped" and est.order == 2
    assert est.estimated_error == pytest.approx(abs(values[2] - values[1]) / 3, rel=1e-12)


def test_step_doubling_rates_the_coarse_run():
    t = np.linspace(0, 1, 11)[:, None]
    coarse, fine = 4e-4 * t, 1e-4 * t  # errors C dt^2 of an exact zero history
    est = step_doubling(coarse, fine, order=2, dt=0.01, refers_to="coarse")
    assert est.estimated_error == pytest.approx(4e-4, rel=1e-9) and est.refers_to == 0.01


def test_richardson_rates_the_previous_mesh_by_its_distance_from_the_finest():
    meshes = (10, 20, 40)
    values = [2.0 + 3.0 / n**2 for n in meshes]
    est = richardson(meshes, values, nominal_order=2, refers_to="previous")
    assert est.refers_to == 20 and est.value[0] == pytest.approx(values[1], abs=1e-15)
    assert est.estimated_error == pytest.approx(3.0 / 20**2, rel=1e-8)  # the true error of 20 elements


def test_asymptotic_range_needs_the_nominal_order_or_a_stable_one():
    """A sequence whose order rises from 4 towards 6 (as cable5's on the elastica, 1, 2, 3, 4 elements) is
    not trusted on three meshes; a stable order (the thick beam's 1 for a nominal 2) is, on four."""
    meshes = (1, 2, 4, 8)
    pre = [1.0 + 1.0 / n**4 + 0.1 / n**6 for n in meshes[:3]]  # observed order 4.1
    assert not asymptotic(meshes[:3], pre, 6)
    assert asymptotic(meshes[:3], [1.0 + 1.0 / n**6 for n in meshes[:3]], 6)
    stable = [1.0 + 1.0 / n for n in meshes]
    assert not asymptotic(meshes[:3], stable[:3], 2) and asymptotic(meshes, stable, 2)
    assert not asymptotic(meshes[:2], stable[:2], 2)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: richardson((10, 20), [1.0], 2), "meshes:"),
        (lambda: richardson((20, 10), [1.0, 2.0], 2), "meshes:"),
        (lambda: richardson((10, 20), [1.0, 2.0], 0), "nominal_order:"),
        (lambda: richardson((10, 20), [1.0, 2.0], 2, refers_to="x"), "refers_to:"),
        (lambda: step_doubling([1.0, 2.0], [1.0], 2, 0.1), "coarse:"),
        (lambda: step_doubling([1.0], [1.0], 2, 0.1, refers_to="x"), "refers_to:"),
        (lambda: choose_model(build_model(CASES["slender_force"], "ne", 2)), "tol:"),
        (lambda: choose_model(build_model(CASES["slender_force"], "ne", 2), tol=1e-3, rtol=1e-3), "tol:"),
        (lambda: choose_model(build_model(CASES["slender_force"], "ne", 2), rtol=-1.0), "rtol:"),
        (lambda: choose_model(build_model(CASES["slender_force"], "ne", 2), rtol=1e-3, section="x"), "section:"),
        (lambda: choose_model(build_model(CASES["slender_force"], "ne", 2), rtol=1e-3, quantity="x"), "quantity:"),
        (lambda: choose_model({"material": None}, rtol=1e-3), "beam:"),
        (lambda: wp.run(jobs=0), "jobs:"),
    ],
)
def test_bad_input_names_the_parameter(call, message):
    with pytest.raises(ValueError, match=f"^{message}"):
        call()


# ---- estimates on the cantilevers: within a factor 3 of the true error -------------------------------------
@pytest.mark.parametrize("scene", ["table2", "table5"])
@pytest.mark.parametrize("element, meshes", [("ne", (10, 20, 40)), ("cable", (2, 4, 8))])
def test_mesh_estimate_within_a_factor_3_of_the_true_discretisation_error(scene, element, meshes):
    model = build_model(CASES[CASE[scene]], element, meshes[0])
    est = mesh_estimate(model, meshes)
    if element == "ne":
        true = true_error(scene, build_model(CASES[CASE[scene]], element, meshes[-1]))
    else:  # the cable converges to its own (Euler–Bernoulli) limit: its discretisation error against that
        true = float(np.linalg.norm(static_tip(build_model(CASES[CASE[scene]], element, 64)) - est.value))
    assert est.estimated_error / 3 <= true <= 3 * est.estimated_error, (est, true)


@pytest.mark.parametrize("scene", ["table2", "table5"])
def test_the_cables_model_error_estimate_within_a_factor_3(scene):
    """phi = E h^2 / (4 k G L^2) against the converged cable5's distance from the continuum reference."""
    model = build_model(CASES[CASE[scene]], "cable5", 8)
    phi = shear_ratio(model)
    true = true_error(scene, model) / np.linalg.norm(REF[scene])
    assert phi / 3 <= true <= 3 * phi, (phi, true)


# ---- the chosen model against the sweep --------------------------------------------------------------------
def cheapest_meeting(scene: str, tol: float, sweep: dict) -> float:
    cpus = []  # against the continuum, the physics the default selection assumes (the study rates cables
    for element, meshes in sweep.items():  # against the rod)
        for n in meshes:
            ac.element_kernel(ac.get_element(element), ac.Law.PLANE_STRESS)
            cpu, tip = median_cpu(lambda element=element, n=n: wp.static_tip(scene, element, n))
            if np.linalg.norm(tip - REF[scene]) <= tol:
                cpus.append(cpu)
    assert cpus, "no sweep entry meets the tolerance"
    return min(cpus)


def check_choice(scene: str, rtol: float, sweep: dict) -> None:
    choice = choose_model(build_model(CASES[CASE[scene]], "ne", 10), rtol=rtol)
    tol = rtol * np.linalg.norm(REF[scene])
    assert choice.met
    err = true_error(scene, choice.model)
    assert err < tol, (choice.as_dict(), err)
    assert choice.estimated_error / 3 <= err <= 3 * choice.estimated_error
    cpu, _ = median_cpu(lambda: wp.static_tip(scene, choice.element, choice.n_elements))
    assert cpu <= 2.0 * cheapest_meeting(scene, tol, sweep), choice.as_dict()
    record = choice.as_dict()
    for key in ("element", "n_elements", "integrator", "dt", "estimated_error", "candidates"):
        assert key in record
    assert record["reference"]["n_elements"] == 100 and record["reference"]["saving"] > 0


def test_slender_cantilever_rtol_1e_3_picks_a_cable():
    sweep = {"cable5": (1, 2, 4), "cable": (2, 4, 8), "ne": (10, 20, 40, 80), "ne_ans": (10, 20, 40, 80)}
    check_choice("table2", 1e-3, sweep)
    assert choose_model(build_model(CASES["slender_force"], "ne", 10), rtol=1e-3).element.startswith("cable")


def ref_tip(scene: str, physics: str) -> np.ndarray:
    return np.array(wp.REFERENCES[(scene, physics)]["tip"])


@pytest.mark.parametrize("scene", ["table2", "elastica", "rollup"])
def test_the_cables_model_error_with_the_strain_term_within_a_factor_3(scene):
    """phi + C mean((h kappa)^2) against the Green rod's distance from the continuum (both converged; roll-up:
    1.065e-3 against 1.068e-3)."""
    from ancf_casadi_studies import elastica, rollup

    if scene == "table2":
        model = build_model(CASES[CASE[scene]], "cable5", 8)
    else:
        model = elastica.model("cable5", 8, 10.0) if scene == "elastica" else rollup.model("cable5", 8)
    estimate = shear_ratio(model) + static_strain_ratio(model)
    cont, rod = ref_tip(scene, "continuum"), ref_tip(scene, "green_rod")
    true = float(np.linalg.norm(rod - cont) / np.linalg.norm(cont))
    assert estimate / 3 <= true <= 3 * estimate, (estimate, true)


def test_a_spatial_in_plane_scene_is_solved_with_planar_elements():
    model = build_model(CASES["slender_force"], "shen", 2)  # Lamé material, symmetry, in-plane load
    choice = choose_model(model, rtol=1e-3)
    assert choice.model.beam.dim == 2 and choice.element.startswith("cable")


def test_solution_estimate_of_a_meshed_model():
    model = build_model(CASES["slender_force"], "ne", 40)
    est = solution_estimate(model)
    assert est.meshes == (10, 20, 40) and est.order_source == "observed"
    assert est.estimated_error / 3 <= true_error("table2", model) <= 3 * est.estimated_error


@pytest.mark.slow
def test_dynamic_choice_meets_the_tolerance_on_the_gravity_cantilever():
    """Reference: Radau IIA at dt = 1.25e-4 (order 5: its own error is far below the tolerance)."""
    from ancf_casadi.solvers.dynamics import INTEGRATORS, RadauIIA, simulate
    from ancf_casadi_studies import cantilever_gravity

    model = cantilever_gravity.build("ne", 10)
    t_end, rtol = 0.02, 1e-2
    choice = choose_model(model, rtol=rtol, t_end=t_end, dt=2e-3, min_dt=2.5e-4)
    assert choice.met and choice.integrator in INTEGRATORS
    ref = simulate(model, RadauIIA(), t_end=t_end, dt=1.25e-4, progress=False).point_history()
    run = simulate(model, INTEGRATORS[choice.integrator](), t_end=t_end, dt=choice.dt, progress=False)
    every = round(choice.dt / 1.25e-4)
    err = float(np.max(np.abs(run.point_history() - ref[::every])))
    scale = float(np.max(np.abs(ref - ref[0])))
    assert err < rtol * scale
    assert choice.estimated_error / 3 <= err <= 3 * choice.estimated_error


# ---- every scene and tolerance: the table of studies/selection_table.py, one row per test -----------------
# the element family each row must pick (the rule's point: a cable where the section stays rigid)
FAMILY = {("elastica", "continuum", 1e-3): "cable", ("elastica", "continuum", 1e-5): "ne",
          ("table5", "continuum", 1e-3): "ne", ("table2", "continuum", 1e-5): "ne"}  # fmt: skip
SLOW_ROWS = [
    pytest.param(*r, id=f"{r[0]}-{r[1]}-{r[2]:g}")
    for r in st.ROWS
    if r != ("table2", "continuum", 1e-3)  # that one runs by default, above
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("scene, physics, rtol", SLOW_ROWS)
def test_the_choice_meets_the_tolerance_at_the_cost_of_the_cheapest_model_that_does(scene, physics, rtol):
    """The chosen model's true error (against the converged reference of its physics; dynamics: Radau IIA at
    dt = 6.25e-5) plus the reference's own error below the tolerance, its estimate within a factor 3 of it,
    its CPU time within 2x of the cheapest sweep entry that meets the tolerance (``selection_table.SWEEPS``)."""
    r = st.row(scene, physics, rtol)
    assert r["met"] and r["true_error"] + r["ref_error"] < r["tol"], r
    assert r["estimated_error"] / 3 <= r["true_error"] <= 3 * r["estimated_error"], r
    assert r["cpu_ratio"] <= 2.0, r
    if (scene, physics, rtol) in FAMILY:
        assert r["element"].startswith(FAMILY[(scene, physics, rtol)]), r
    if physics == "rod":
        assert r["element"].startswith("cable"), r


def test_median_cpu_returns_the_result():
    cpu, out = median_cpu(lambda: sum(range(1000)), 3)
    assert out == 499500 and cpu >= 0


# ---- the sweep: parallel == serial ------------------------------------------------------------------------
def test_parallel_sweep_gives_the_serial_rows():
    serial = wp.run(fast=True, jobs=1, scenes=("table2",), progress=False)["rows"]
    parallel = wp.run(fast=True, jobs=2, scenes=("table2",), progress=False)["rows"]
    keys = ("scene", "element", "n_elements", "integrator", "dt", "error")  # cpu_s is a measurement
    assert [tuple(r[k] for k in keys) for r in serial] == [tuple(r[k] for k in keys) for r in parallel]
    assert len(serial) == len(wp.ELEMENTS) * 3 and all(math.isfinite(r["error"]) for r in serial)
    assert any(r["pareto"] for r in serial)


@pytest.mark.slow
def test_dask_cluster_gives_the_serial_rows():
    distributed = pytest.importorskip("distributed")
    keys = ("scene", "element", "n_elements", "integrator", "dt", "error")
    serial = wp.run(fast=True, jobs=1, scenes=("table2",), progress=False)["rows"]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            rows = wp.run(fast=True, scenes=("table2",), progress=False, executor=client.get_executor())["rows"]
    assert [tuple(r[k] for k in keys) for r in serial] == [tuple(r[k] for k in keys) for r in rows]


def test_pareto_front():
    rows = [{"error": 1.0, "cpu_s": 1.0}, {"error": 0.5, "cpu_s": 2.0}, {"error": 2.0, "cpu_s": 3.0}]
    rows.append({"error": math.nan, "cpu_s": 0.1})
    assert wp.pareto(rows) == [True, True, False, False]
