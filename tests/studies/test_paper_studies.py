"""The paper's studies compute each result once and by its cheap path, with the same values as the direct one."""

import casadi as ca
import numpy as np
import pytest
from models import pendulum

import ancf_casadi as ac
from ancf_casadi.assembly import functions as assembly
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, simulate
from ancf_casadi_studies import _dynamics as dyn
from ancf_casadi_studies import static_tables


def test_tip_history_is_the_trajectorys_point_history():
    tr = simulate(pendulum("ne", 4), GeneralizedAlpha(0.8), t_end=0.05, dt=1e-3, progress=False)
    np.testing.assert_allclose(dyn.tip_history(tr), tr.point_history(), rtol=0, atol=1e-14)
    rows = dyn.rows_of({"ne": tr})
    assert [r["t"] for r in rows] == tr.t.tolist()
    ref = tr.rows()
    for key in ("tip_x", "tip_y", "kinetic", "total"):
        np.testing.assert_allclose([r[key] for r in rows], [r[key] for r in ref], rtol=0, atol=1e-14)


def test_a_run_asked_for_twice_is_computed_once():
    models = dyn.Reuse(lambda element, n: pendulum(element, n))
    integ = GeneralizedAlpha(0.8)
    first = models.simulate("ne", integ, 4, t_end=0.02, dt=1e-3, store_every=1)
    assert models.simulate("ne", integ, 4, t_end=0.02, dt=1e-3) is first  # store_every=1 is the default
    other = models.simulate("ne", integ, 4, t_end=0.02, dt=5e-4)
    assert other is not first and other.steps == 2 * first.steps


def test_tip_moment_loads_are_differentiated_as_sx_with_the_same_residual_and_tangent(monkeypatch):
    """A tip moment's unwrapped angle visits every node; differentiated in MX its tangent graph had 158828 nodes
    at 50 elements (0.8 s to build at 100); as SX it is one call.  Residual and tangent as in MX, to round-off."""
    case = static_tables.CASES["slender_moment"]
    fast = static_tables.build_model(case, "ne", 50)
    assert fast.functions.tangent_up.n_nodes() < 1000
    monkeypatch.setattr(assembly, "SX_LOAD_NODES", 10**9)
    direct = static_tables.build_model(case, "ne", 50)
    assert direct.functions.tangent_up.n_nodes() > 10**5
    x = 1e-3 * np.random.default_rng(8).standard_normal(fast.n_free)
    for name in ("residual", "tangent", "potential"):
        a = ca.DM(getattr(fast.functions, name)(x, 0.7, fast.mat, 0.0, fast.p_default)).full()
        b = ca.DM(getattr(direct.functions, name)(x, 0.7, direct.mat, 0.0, direct.p_default)).full()
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_small_loads_are_one_sx_call_too():
    """A tip moment on 4 elements: its MX tangent had 9109 nodes and its step call cost 2.5x that of 5 elements,
    where a bound of 100 MX nodes switched to SX; gravity and a root moment likewise are one SX call."""
    from ancf_casadi_studies import rollup, spinup

    assert rollup.model("cable5", 4).functions.tangent_up.n_nodes() < 100
    assert spinup.build("ne", 4).functions.tangent_up.n_nodes() < 100


@pytest.mark.parametrize("case", ["slender_force", "slender_moment"])
def test_newtons_row_is_ipopts_row(case):
    """A table row is Newton's equilibrium; IPOPT (polished by Newton) gives the same tip to 1e-12 m."""
    model = static_tables.build_model(static_tables.CASES[case], "patsh", 5)
    newton = ac.solve_static(model, ac.Newton()).tip()["displacement"]
    ipopt = ac.solve_static(model, ac.Ipopt()).tip()["displacement"]
    np.testing.assert_allclose(newton, ipopt, rtol=0, atol=1e-12)


def test_table_solves_om_sh_once_for_both_clamps():
    res = static_tables.run_table("slender_force", elements=("omsh", "ne"), meshes=(5,), progress=False)
    paper = {r["element"]: r for r in res.rows}
    full = {r["element"]: r for r in res.full_clamp}
    assert full["omsh"]["tip_uy"] == paper["omsh"]["tip_uy"]  # the same model: one solve
    assert full["ne"]["tip_uy"] != paper["ne"]["tip_uy"]
    assert set(res.histories[5]) == {"ipopt", "newton"}  # NE keeps both solvers for its iteration figure


def test_studies_run_with_one_blas_thread(monkeypatch, tmp_path):
    """Waking OpenBLAS's threads for the studies' small dense algebra cost more CPU than the work."""
    import sys
    import types
    from argparse import Namespace

    from ancf_casadi.app import study_command
    from ancf_casadi.kernels import blas

    setter, getter = blas._openblas()
    if getter is None:
        pytest.skip("no OpenBLAS found in this process")
    seen = []
    probe = types.ModuleType("ancf_casadi_probe_study")
    probe.TITLE = "probe"
    probe.run = lambda fast=False: seen.append(int(getter())) or {}
    probe.save = lambda results, out: seen.append(int(getter())) or []
    monkeypatch.setitem(sys.modules, probe.__name__, probe)
    monkeypatch.setattr(study_command, "_studies", lambda: {"probe": probe.__name__})
    before = int(getter())
    setter(2)
    try:
        assert study_command.cmd_study(Namespace(list=False, name="probe", out=str(tmp_path / "out"), fast=True)) == 0
        assert int(getter()) == 2  # restored afterwards
    finally:
        setter(before)
    assert seen == [1, 1]
