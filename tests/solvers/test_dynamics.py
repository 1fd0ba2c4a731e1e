"""Implicit dynamics: energy behaviour, dissipation, Jacobians, agreement, the paper's examples."""

import csv
import json
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from conftest import run_cli
from models import gravity_cantilever, pendulum, thick_ne_beam

import ancf_casadi_studies
from ancf_casadi.solvers.dynamics import (
    BDF2,
    RK4,
    GeneralizedAlpha,
    Newmark,
    RadauIIA,
    System,
    highest_frequency,
    simulate,
)
from ancf_casadi_studies import spinup_prescribed  # the spin-up study's own functions are tested here


def test_trapezoidal_rule_conserves_energy_of_a_small_vibration():
    m = thick_ne_beam(4)
    v0 = np.zeros(m.n_free)
    v0[m.free_index[m.dofs.index(m.beam.n_nodes - 1, "r", 1)]] = 0.05
    tr = simulate(m, Newmark(), t_end=0.05, dt=1e-4, v0=v0)
    e = tr.energies["total"]
    assert tr.ok and np.max(np.abs(e - e[0])) < 1e-6 * e[0]


def test_dissipation_of_the_highest_mode_follows_rho_inf():
    """Start in the stiffest mode with h omega_max >> 1: generalized-alpha leaves it alone for rho_inf = 1
    and damps its amplitude by about rho_inf per step below."""
    m = thick_ne_beam(2)
    K = np.array(ca.densify(m.functions.tangent(np.zeros(m.n_free), 0.0, m.mat, 0.0, m.p_default)))
    M = np.array(ca.densify(m.mass[m.free.tolist(), m.free.tolist()]))
    Li = np.linalg.inv(np.linalg.cholesky(M))
    w2, V = np.linalg.eigh(Li @ K @ Li.T)
    mode = Li.T @ V[:, -1]
    x0 = 1e-5 * mode / np.max(np.abs(mode))  # small (linear), but far above the Newton tolerance
    h = 100.0 / math.sqrt(w2[-1])
    ratios = {}
    for rho in (1.0, 0.5, 0.0):
        tr = simulate(m, GeneralizedAlpha(rho), t_end=10 * h, dt=h, x0=x0)
        e = tr.energies["total"]
        # relative to the peak: the scheme overshoots on its first step (a known trait of generalized-alpha)
        ratios[rho] = e[-1] / e.max()
    assert ratios[1.0] == pytest.approx(1.0, rel=1e-3)
    assert ratios[0.5] < 1e-3
    assert ratios[0.0] < 1e-10  # asymptotic annihilation


def test_step_jacobian_matches_finite_differences(rng):
    m = pendulum("ne", 2)
    integ = GeneralizedAlpha(0.8)
    sys_ = System(m, integ)
    n = m.n_free
    x0 = 1e-3 * rng.normal(size=n)
    v0, a0 = rng.normal(size=n), rng.normal(size=n)
    z = np.zeros(m.fixed.size)  # the pin's coordinates do not move
    f0 = sys_.force(x0, z, 0.0)
    x1 = x0 + 1e-3 * v0
    args = (x0, v0, a0, f0, 1e-3, integ.coefficients(), z, z, z, m.mat, 1e-3, [])
    step = sys_.stepper.function
    res, dx = step(x1, *args)
    res, dx = np.asarray(res).ravel(), np.asarray(dx).ravel()
    d = 1e-8
    J = np.column_stack(
        [
            (np.asarray(step(x1 + d * e, *args)[0]).ravel() - np.asarray(step(x1 - d * e, *args)[0]).ravel()) / (2 * d)
            for e in np.eye(n)
        ]
    )
    np.testing.assert_allclose(J @ dx, -res, rtol=1e-5, atol=1e-6 * np.abs(res).max())


def test_two_integrators_agree_on_a_short_run():
    m = gravity_cantilever("ne", 4)
    a = simulate(m, GeneralizedAlpha(0.8), t_end=0.1, dt=2.5e-4).point_history()
    b = simulate(m, BDF2(), t_end=0.1, dt=2.5e-4).point_history()
    assert np.max(np.linalg.norm(a - b, axis=1)) < 2e-5


def test_gravity_cantilever_against_a_finer_reference():
    """NE, 10 elements, default integrator at dt = 1e-3 against the trapezoidal rule at dt = 1e-4 (first 0.2 s;
    the full second runs in the study)."""
    m = gravity_cantilever("ne", 10)
    a = simulate(m, GeneralizedAlpha(0.8), t_end=0.2, dt=1e-3)
    b = simulate(m, Newmark(), t_end=0.2, dt=1e-4, store_every=10)
    from ancf_casadi_studies._dynamics import tip_difference

    assert tip_difference(a, b) < 1e-4


def test_default_integrator_on_the_undamped_pendulum_energy():
    tr = simulate(pendulum("ne", 10), t_end=1.0, dt=1e-3)
    e = tr.energies
    peak = e["kinetic"].max()
    assert tr.ok
    assert (e["total"].max() - e["total"][0]) <= 5e-3 * peak
    assert (e["total"][0] - e["total"][-1]) <= 5e-2 * peak


def test_rk4_fails_beyond_its_stability_limit():
    m = pendulum("ne", 4)
    w = highest_frequency(m)
    assert simulate(m, RK4(), t_end=0.01, dt=2.0 / w).ok
    assert not simulate(m, RK4(), t_end=0.01, dt=4.0 / w).ok


def test_spinup_prescribed_bounded_with_stiffening_diverging_without():
    m = spinup_prescribed.build("cable5", 4)
    tr = simulate(m, GeneralizedAlpha(0.8), t_end=12.0, dt=2e-2)
    assert tr.ok
    defl = spinup_prescribed.hub_frame_deflection(tr)
    assert 0.4 < np.max(np.abs(defl)) < 0.7  # Simo & Vu-Quoc: about 0.55 m near t = 6 s
    _, lin = spinup_prescribed.linear_without_stiffening(12.0, dt=2e-3)
    assert not np.all(np.isfinite(lin)) or np.nanmax(np.abs(lin)) > 100


def test_dynamic_scene_writes_the_trajectory(tmp_path):
    scene = tmp_path / "pend.toml"
    text = (Path(ancf_casadi_studies.__file__).parent / "scenes" / "pendulum_ne10.toml").read_text()
    scene.write_text(text.replace("t_end = 1.0", "t_end = 0.05").replace("elements = 10", "elements = 4"))
    res = run_cli("solve", scene, "--out", tmp_path / "o")
    assert res.returncode == 0, res.stderr
    with (tmp_path / "o" / "trajectory.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["t", "tip_x", "tip_y", "tip_z", "kinetic", "strain", "potential", "total"]
    assert len(rows) == 51 and float(rows[-1]["t"]) == pytest.approx(0.05)
    assert float(rows[-1]["tip_y"]) < 0  # it falls
    assert json.loads((tmp_path / "o" / "result.json").read_text())["status"] == "converged"


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ('integrator = "generalized_alpha"', 'integrator = "euler"', "analysis.integrator"),
        ("rho_inf = 0.8", "rho_inf = 1.5", "analysis.rho_inf"),
        ("dt = 1.0e-3", "dt = -1.0", "analysis.dt"),
        ("density = 7750.0", "", "material.density"),
    ],
)
def test_dynamic_scene_errors_name_the_key(old, new, key):
    import tomllib

    from ancf_casadi.app.scene import SceneError, scene_from_dict

    text = (Path(ancf_casadi_studies.__file__).parent / "scenes" / "pendulum_ne10.toml").read_text()
    assert old in text
    with pytest.raises(SceneError) as err:
        scene_from_dict(tomllib.loads(text.replace(old, new)))
    assert str(err.value).startswith(key + ":"), str(err.value)


@pytest.mark.slow
def test_gravity_cantilever_full_second_against_the_reference():
    """NE, 10 elements, 1 s, against the trapezoidal rule at dt = 1e-4 (itself within 4e-7 m of
    generalized-alpha at dt = 1e-4): Radau IIA at dt = 1e-3 within 1e-4 m; the second-order default at
    dt = 1e-3 within 1.5e-4 m (phase error of the higher bending modes) and at dt = 5e-4 within 1e-4 m."""
    from ancf_casadi_studies._dynamics import tip_difference

    m = gravity_cantilever("ne", 10)
    ref = simulate(m, Newmark(), t_end=1.0, dt=1e-4, store_every=10)
    assert tip_difference(simulate(m, RadauIIA(), t_end=1.0, dt=1e-3), ref) < 1e-4
    assert tip_difference(simulate(m, GeneralizedAlpha(0.8), t_end=1.0, dt=1e-3), ref) < 1.5e-4
    assert tip_difference(simulate(m, GeneralizedAlpha(0.8), t_end=1.0, dt=5e-4), ref) < 1e-4
