"""A generated bad-input suite over the optimal-control, identification, shape-control and model-selection
arguments: every case corrupts one argument (or leaves it valid by chance) and must end as a ValueError whose
message starts with that argument's name, or as a built object.  Small ``max_examples``, derandomised so CI
is reproducible; the whole file takes about 20 s on one core."""

import math
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.control import (
    Control,
    Identification,
    IpoptOptions,
    OcpOptions,
    OptimalControl,
    Parameter,
    ShapeControl,
    point_forces,
)
from ancf_casadi.selection.models import check_arguments

SETTINGS = settings(
    max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

# values a user might pass by mistake: wrong types, non-finite numbers, wrong lengths, out of range
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=3),
    st.integers(-3, 3),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.lists(st.floats(-2.0, 2.0, width=32), max_size=4).map(tuple),
    st.sampled_from([(), ("E",), {"E": 1.0}, "1.0", float("nan"), -1.0, 0, 1e300]),
)


def outcome(key: str, build):
    """Build; a refusal must be a ValueError naming ``key`` (``key:``, ``key[i]``, ``key.attr``)."""
    try:
        return build()
    except ValueError as exc:
        assert re.match(rf"^{re.escape(key)}(\[[^\]]*\])?(\.\w+)?: ", str(exc)), f"{key}: {exc}"
        return None


@pytest.fixture(scope="module")
def loaded():
    """A cable cantilever with two named load parameters, F and s (2 elements)."""
    beam = ac.Beam("cable", 1.0, 0.01, 0.1, 2)
    loads = [ac.PointForce(1.0, (0.0, 1.0), param="F"), ac.PointForce(0.5, (0.0, 1.0), param="s")]
    return ac.Model(beam, ac.Material(ac.Law.PLANE_STRESS, 2e9, 0.3, 7750.0), [ac.Clamp(0.0)], loads)


@pytest.fixture(scope="module")
def thick():
    return build_model(CASES["thick_force"], "ne", 4)


VALID_OCP = {
    "controls": (Control("F", -10.0, 10.0),),
    "intervals": 3,
    "horizon": 1.0,
    "steps": 1,
    "x0": None,
    "v0": None,
    "options": None,
    "transcription": "single",
    "free": (),
}
OCP_VALUES = {
    "controls": st.one_of(
        JUNK,
        st.just((Control("F", -1.0, 1.0), Control("F", -2.0, 2.0))),
        st.just((Control("G", -1.0, 1.0),)),
        st.just((Control("F", -1.0, 1.0), Control("s", 0.0, 1.0, "constant"))),
    ),
    "intervals": JUNK,
    "horizon": st.one_of(JUNK, st.tuples(st.floats(-1, 2), st.floats(-1, 2), st.floats(-1, 2))),
    "steps": JUNK,
    "x0": JUNK,
    "v0": JUNK,
    "options": st.one_of(JUNK, st.just(OcpOptions(max_iter=5))),
    "transcription": st.one_of(JUNK, st.sampled_from(["single", "shooting", "direct", "collocation"])),
    "free": st.one_of(JUNK, st.just((Parameter("E", 1e9, 4e9, 2e9),)), st.just((Parameter("F", 1.0, 2.0, 1.5),))),
}


@SETTINGS
@given(data=st.data())
def test_optimal_control_arguments(loaded, data):
    key = data.draw(st.sampled_from(sorted(OCP_VALUES)), label="argument")
    kwargs = VALID_OCP | {key: data.draw(OCP_VALUES[key], label=key)}
    ocp = outcome(key, lambda: OptimalControl(loaded, **kwargs))
    if ocp is not None:
        assert ocp.N == kwargs["intervals"] and ocp.x(-1).shape == (ocp.n, 1)


@SETTINGS
@given(data=st.data())
def test_ocp_helpers_arguments(loaded, data):
    ocp = OptimalControl(loaded, (Control("F", -10.0, 10.0),), 3, 1.0)
    which = data.draw(st.sampled_from(["x", "v", "warm_start", "rollout", "path"]), label="helper")
    value = data.draw(st.one_of(JUNK, st.integers(-6, 6), st.lists(st.floats(-1, 1), max_size=9)), label="value")
    if which in ("x", "v"):
        res = outcome("k", lambda: getattr(ocp, which)(value))
        assert res is None or res.shape == (ocp.n, 1)
    elif which == "path":
        assert outcome("lower", lambda: ocp.path(lambda x, v, mat: x[0], value, 1.0)) is None or value <= 1.0
    else:
        res = outcome("u_nodes", lambda: getattr(ocp, which)(value))
        assert res is None or res.shape == (3 * ocp.n, 4)


CONSTRUCTORS = {
    "Control": (Control, {"name": "F", "lower": -1.0, "upper": 1.0, "kind": "linear"}),
    "Parameter": (Parameter, {"name": "E", "lower": 1e9, "upper": 4e9, "guess": 2e9, "log": None}),
    "OcpOptions": (OcpOptions, {"max_iter": 5, "tol": 1e-8, "hessian": "exact", "newton_tol": 1e-10}),
    "IpoptOptions": (IpoptOptions, {"tol": 1e-10, "max_iter": 5, "print_level": 0, "expand": True}),
}


@SETTINGS
@given(data=st.data())
def test_option_and_bound_constructors(data):
    cls, valid = CONSTRUCTORS[data.draw(st.sampled_from(sorted(CONSTRUCTORS)), label="class")]
    key = data.draw(st.sampled_from(sorted(valid)), label="argument")
    kwargs = valid | {key: data.draw(JUNK, label=key)}
    try:
        obj = cls(**kwargs)
    except ValueError as exc:  # a bound may be refused as the other bound or the guess it contradicts
        names = set(valid) if cls in (Control, Parameter) else {key}
        assert any(str(exc).startswith(f"{n}: ") for n in names), f"{key}: {exc}"
        return
    assert isinstance(obj, cls)


IDENT_VALUES = {
    "points": st.one_of(JUNK, st.lists(st.floats(-0.5, 1.5), max_size=3).map(tuple)),
    "unknowns": st.one_of(JUNK, st.lists(st.sampled_from(["E", "nu", "lam", "rho"]), max_size=3).map(tuple)),
    "components": st.one_of(JUNK, st.lists(st.integers(-1, 2), max_size=3).map(tuple)),
    "noise_std": JUNK,
    "options": st.one_of(JUNK, st.just(IpoptOptions(max_iter=5))),
    "member": st.one_of(JUNK, st.just("a")),
}


@SETTINGS
@given(data=st.data())
def test_identification_arguments(thick, data):
    key = data.draw(st.sampled_from(sorted(IDENT_VALUES)), label="argument")
    kwargs = {"points": (1.0,), key: data.draw(IDENT_VALUES[key], label=key)}
    idf = outcome(key, lambda: Identification(thick, **kwargs))
    if idf is not None:
        assert idf.obs.n >= 1 and len(idf.names) >= 1


@SETTINGS
@given(data=st.data())
def test_shape_control_arguments(thick, data):
    forces = point_forces(thick, (1.0,))
    key = data.draw(st.sampled_from(["points", "options", "member", "targets", "weights", "start"]), label="argument")
    value = data.draw(IDENT_VALUES.get(key, JUNK), label=key)
    if key in ("points", "options", "member"):
        kwargs = {"points": (0.5,), key: value}
        shape = outcome(key, lambda: ShapeControl(thick, forces, **kwargs))
        assert shape is None or shape.obs.n >= 1
        return
    shape = ShapeControl(thick, forces, (0.5,), options=IpoptOptions(max_iter=3))
    kwargs = {"targets": [0.5, 0.05], "weights": (1.0,), "start": "penalty"} | {key: value}
    res = outcome(key, lambda: shape.solve(**kwargs))
    assert res is None or isinstance(res.success, bool)  # a solve capped at 3 iterations says its status


@SETTINGS
@given(data=st.data())
def test_point_forces_arguments(thick, data):
    key = data.draw(st.sampled_from(["at", "axes", "member"]), label="argument")
    value = data.draw(st.one_of(JUNK, st.lists(st.integers(-1, 2), min_size=1, max_size=2).map(tuple)), label=key)
    kwargs = {"at": (1.0,), key: value}
    basis = outcome(key, lambda: point_forces(thick, **kwargs))
    if basis is not None:
        assert basis.matrix.shape == (thick.n_free, basis.n) and basis.n >= 1


SELECTION_VALID = {
    "tol": None,
    "rtol": 1e-3,
    "quantity": "tip",
    "section": "auto",
    "max_elements": 320,
    "repeats": 3,
    "t_end": 1.0,
    "dt": 4e-3,
    "integrators": None,
    "min_dt": 1e-4,
}


@SETTINGS
@given(data=st.data())
def test_choose_model_arguments(data):
    key = data.draw(st.sampled_from(sorted(SELECTION_VALID)), label="argument")
    kwargs = SELECTION_VALID | {key: data.draw(JUNK, label=key)}
    try:
        check_arguments(**kwargs)
    except ValueError as exc:
        # a second tolerance, or a missing one, is refused as 'tol'; a step out of range as 'dt' or 'min_dt'
        names = {key, "tol", "rtol"} if key in ("tol", "rtol") else {key, "dt", "min_dt"}
        assert any(str(exc).startswith(f"{n}: ") for n in names), f"{key}: {exc}"
        model = build_model(CASES["slender_force"], "ne", 2)
        with pytest.raises(ValueError, match=f"^{re.escape(str(exc).split(':')[0])}: "):
            ac.choose_model(model, **kwargs)
        return
    t_end, dt, min_dt = kwargs["t_end"], kwargs["dt"], kwargs["min_dt"]
    assert t_end is None or (math.isfinite(t_end) and 0 < 2 * min_dt * (1 - 1e-9) <= dt <= t_end)
