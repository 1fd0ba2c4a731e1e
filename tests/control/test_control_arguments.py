"""The control package's arguments under bad input: each refusal a ValueError naming the argument before
any solve; two controls on one parameter refused; unknowns the data do not determine reported as a failure;
the points of a structure's member observed by name.

Reference values: the identification's truth is the forward equilibrium at the model's E (computed data, so
the estimate returns it to IPOPT's tolerance, 1e-8 relative as in test_control.py)."""

import numpy as np
import pytest
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.control import (
    Control,
    Identification,
    IpoptOptions,
    OcpOptions,
    OptimalControl,
    ShapeControl,
    point_forces,
)
from ancf_casadi.model.geometry import Straight
from ancf_casadi.solvers.ipopt import linear_solver_refusal
from studies import slew

E_TRUE = 2e11


@pytest.fixture(scope="module")
def slew_model():
    return slew.build_model(2)


@pytest.fixture(scope="module")
def thick():
    return build_model(CASES["thick_force"], "ne", 4)


def test_two_controls_on_one_parameter_are_refused_by_index(slew_model):
    c = Control("u", -1.0, 1.0)
    with pytest.raises(ValueError, match=r"^controls\[1\]: the parameter 'u' is already controlled by controls\[0\]"):
        OptimalControl(slew_model, (c, Control("u", -2.0, 2.0, "constant")), 5, 1.0)


@pytest.mark.parametrize(
    "horizon, match",
    [
        ("1.0", "horizon: expected a number"),
        ((0.5, 1.0), "horizon: a free horizon is \\(lower, upper, guess\\), got 2 values"),
        ((0.5, "1", 0.7), "horizon\\[1\\]: expected a number"),
        ((1.0, 2.0, 3.0), "horizon: need 0 < lower <= guess <= upper"),
        (float("nan"), "horizon: expected a finite number"),
        (-1.0, "horizon: must be positive"),
        (None, "horizon: expected a number"),
    ],
)
def test_the_horizon_forms_are_checked_by_name(slew_model, horizon, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        OptimalControl(slew_model, (Control("u", -1.0, 1.0),), 5, horizon)


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: Control("u", "-1", 1.0), "lower: expected a number"),
        (lambda: Control("u", -1.0, None), "upper: expected a number"),
        (lambda: Control("", -1.0, 1.0), "name: "),
        (lambda: OcpOptions(max_iter=2.5), "max_iter: "),
        (lambda: OcpOptions(tol="1e-8"), "tol: "),
        (lambda: IpoptOptions(max_iter=True), "max_iter: "),
        (lambda: IpoptOptions(expand="yes"), "expand: "),
        (lambda: ac.control.Parameter("E", 1e9, 2e9, "1.5e9"), "guess: "),
    ],
)
def test_bounds_and_options_of_the_wrong_type_are_refused_by_name(build, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        build()


def test_node_indices_and_warm_start_shapes_are_checked(slew_model):
    ocp = OptimalControl(slew_model, (Control("u", -1.0, 1.0),), 5, 1.0)
    assert ocp.x(-1).shape == ocp.x(5).shape == (ocp.n, 1)
    for k in (6, 99, -7):
        with pytest.raises(ValueError, match=rf"^k: node {k} out of range, the nodes are 0..5"):
            ocp.x(k)
    with pytest.raises(ValueError, match="^k: a node index is an integer"):
        ocp.v(1.5)
    # 12 values fit 2 x 6 but not one control at 6 nodes: no silent reshape
    with pytest.raises(ValueError, match=r"^u_nodes: expected shape \(1, 6\)"):
        ocp.warm_start(np.zeros(12))
    with pytest.raises(ValueError, match=r"^u_nodes: expected shape \(1, 6\)"):
        ocp.rollout(np.zeros((6, 1)))
    with pytest.raises(ValueError, match="^mat: "):
        ocp.warm_start(np.zeros(6), mat=[1.0, 0.3])
    with pytest.raises(ValueError, match="^free: "):
        ocp.warm_start(np.zeros(6), free={"E": 1.0})
    assert ocp.rollout(np.zeros(6)).shape == (3 * ocp.n, 6)  # a vector is the one control's row


def test_identification_from_data_without_information_on_E_is_a_failure_naming_E(thick):
    # the clamped root does not move whatever E is: the sensitivities are zero
    idf = Identification(thick, points=(0.0,), unknowns=("E",))
    x, ok = idf.forward({})
    est = idf.solve(idf.measure(x), {"E": 0.5 * E_TRUE})
    assert not est.success and est.undetermined == ("E",)
    assert "undetermined by the data: E" in est.return_status


def test_identification_of_E_and_the_load_factor_together_is_undetermined(thick):
    # the elastic forces are linear in E and the loads in lam: the displacements depend on lam / E alone
    idf = Identification(thick, points=(1.0,), unknowns=("E", "lam"))
    x, _ = idf.forward({})
    est = idf.solve(idf.measure(x), {"E": 0.5 * E_TRUE})
    assert not est.success and est.undetermined == ("E", "lam")
    alone = Identification(thick, points=(1.0,), unknowns=("E",))
    good = alone.solve(alone.measure(x), {"E": 0.5 * E_TRUE})
    assert good.success and good.undetermined == () and abs(good.values["E"] / E_TRUE - 1) < 1e-8


def _two_members():
    mat = ac.plane_stress(1e7, 0.3)
    a = ac.Member("a", ac.Beam("ne", 0.5, 0.02, 0.02, 2))
    b = ac.Member("b", ac.Beam("ne", 0.5, 0.02, 0.02, 2, geometry=Straight(origin=(0.5, 0.0))))
    return ac.Model(
        ac.Structure((a, b), (ac.Joint("rigid", "a", "b"),)),
        mat,
        [ac.Clamp(0.0, member="a")],
        [ac.PointForce(at=0.5, value=(0.0, -0.5), member="b")],
    )


def test_identification_observes_the_points_of_a_named_member():
    model = _two_members()
    with pytest.raises(ValueError, match="^member: "):
        Identification(model, points=(0.5,))
    with pytest.raises(ValueError, match="^member: unknown member 'c'"):
        Identification(model, points=(0.5,), member="c")
    idf = Identification(model, points=(0.5,), member="b")
    x, ok = idf.forward({})
    assert ok
    q = model.full(x)
    tip = model.point(q, 0.5, member="b")[0] - model.point(model.q_ref, 0.5, member="b")[0]
    np.testing.assert_allclose(idf.measure(x), tip, rtol=0, atol=1e-14)
    est = idf.solve(idf.measure(x), {"E": 3e7})
    assert est.success, est.return_status
    assert abs(est.values["E"] / 1e7 - 1) < 1e-8


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda m: Identification(m, points=1.0), "points: "),
        (lambda m: Identification(m, points=("1",)), "points: "),
        (lambda m: Identification(m, points=(1.0,), unknowns="E"), "unknowns: "),
        (lambda m: Identification(m, points=(1.0,), components="x"), "components: "),
        (lambda m: Identification(m, points=(1.0,), noise_std="1e-3"), "noise_std: "),
        (lambda m: Identification(m, points=(1.0,), options={"tol": 1e-8}), "options: "),
        (lambda m: ShapeControl(m, point_forces(m, (1.0,)), (0.5,), options=3), "options: "),
        (lambda m: ShapeControl(m, point_forces(m, (1.0,)), "0.5"), "points: "),
    ],
)
def test_constructor_arguments_are_refused_by_name(thick, call, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        call(thick)


def test_solve_arguments_are_refused_by_name(thick):
    idf = Identification(thick, points=(1.0,))
    with pytest.raises(ValueError, match="^data: "):
        idf.solve(["a", "b"])
    with pytest.raises(ValueError, match="^guess: "):
        idf.solve(np.zeros(2), guess=2e11)
    with pytest.raises(ValueError, match="^guess\\['E'\\]: "):
        idf.solve(np.zeros(2), guess={"E": "2e11"})
    shape = ShapeControl(thick, point_forces(thick, (1.0,)), (0.5,))
    with pytest.raises(ValueError, match="^targets: "):
        shape.solve("ab")
    with pytest.raises(ValueError, match="^weights: "):
        shape.solve([0.5, 0.1], weights="1")


@pytest.mark.skipif(linear_solver_refusal("ma57") is None, reason="MA57 is installed here")
def test_an_unavailable_linear_solver_is_refused_when_the_problem_is_built(thick, slew_model):
    with pytest.raises(ValueError, match="^options.linear_solver: IPOPT cannot load 'ma57'"):
        Identification(thick, points=(1.0,), options=IpoptOptions(linear_solver="ma57"))
    with pytest.raises(ValueError, match="^options.linear_solver: IPOPT cannot load 'ma57'"):
        OptimalControl(slew_model, (Control("u", -1.0, 1.0),), 5, 1.0, options=OcpOptions(linear_solver="ma57"))


def test_path_bounds_and_quantity_are_checked_by_name(slew_model):
    ocp = OptimalControl(slew_model, (Control("u", -1.0, 1.0),), 5, 1.0)
    with pytest.raises(ValueError, match="^lower: expected a number"):
        ocp.path(lambda x, v, mat: x[0], None, 1.0)
    with pytest.raises(ValueError, match="^upper: expected a number"):
        ocp.path(lambda x, v, mat: x[0], 0.0, "1")
    with pytest.raises(ValueError, match="^fn: "):
        ocp.path("x", 0.0, 1.0)


def test_point_forces_and_shape_control_on_a_named_member():
    model = _two_members()
    with pytest.raises(ValueError, match="^member: "):
        point_forces(model, (0.5,))
    with pytest.raises(ValueError, match="^axes: axes are integers"):
        point_forces(model, (0.5,), axes=("y",), member="b")
    forces = point_forces(model, (0.5,), axes=(1,), member="b")
    unit = ac.PointForce(0.5, (0.0, 1.0), member="b").generalized_force(model.dofs)[model.free]
    np.testing.assert_array_equal(forces.matrix[:, 0], unit)
    assert forces.loads([2.0]) == [ac.PointForce(0.5, (0.0, 2.0), member="b")]
    shape = ShapeControl(model, forces, (0.5,), member="b")
    ref = model.point(model.q_ref, 0.5, member="b")[0]
    np.testing.assert_array_equal(shape.ref_positions, ref)
