"""Loads and supports behind their protocols: time and parameters as symbolic inputs, histories, the
registries the scene reads, the element identity that keys the kernel caches and what a clamp fixes."""

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi import analytic, results
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi.model import loads
from ancf_casadi.model.constraints import RotatingClamp, SpinUpHistory
from ancf_casadi.model.rotation import section_angle

EI = 2e11 * 0.01**4 / 12


def cantilever(element="ne", n=4, loads_=(), constraints=None, density=None):
    beam = ac.Beam(element, 1.0, 0.01, 0.01, n)
    mat = ac.plane_stress(2e11, 0.3, density=density)
    return ac.Model(beam, mat, constraints or [ac.Clamp(0.0, "paper")], list(loads_))


def _work(model, x, t, p=None):
    p = model.p_default if p is None else p
    _, W = model.functions.energy_up(x, model.u_fixed[model.fixed], 1.0, model.mat, t, p)
    return float(W)


# ---- element identity (defect: the element cache trap) ------------------------------------------------


def test_an_energy_variant_is_another_element_with_its_own_kernel(rng):
    """A variant made with ``dataclasses.replace`` that changes only the energy compared equal to its base
    (same hash), so the cached kernels returned the base's energy.  Independent check: the variant's
    energy equals that of the registered ``ne_ans``, which has the same density and another name."""
    law = ac.Law.PLANE_STRESS
    variant = dataclasses.replace(ac.ELEMENTS["ne"], energy_density=ac.ELEMENTS["ne_ans"].energy_density)
    assert variant != ac.ELEMENTS["ne"]
    u = 0.05 * rng.normal(size=variant.n_dofs)
    geom, mat = [0.25, 0.01, 0.01], [2e11, 0.3, 1.0]
    base = float(element_kernel(ac.ELEMENTS["ne"], law).energy(u, geom, mat))
    ans = float(element_kernel(ac.ELEMENTS["ne_ans"], law).energy(u, geom, mat))
    got = float(element_kernel(variant, law).energy(u, geom, mat))
    assert abs(base - ans) > 1e-6 * abs(base)  # the two energies differ for this u
    assert got == pytest.approx(ans, rel=1e-14)


# ---- clamp semantics ------------------------------------------------------------------------------------


def test_full_clamp_of_cable5_fixes_position_and_slope_not_curvature():
    """Against the inextensible elastica (alpha = P L^2 / EI = 2; cable5 stretches by P / EA ~ 2e-5 of L,
    hence the tolerance).  Fixing r_XX (zero root curvature) left the 8-element tip 9.4e-3 m off."""
    model = cantilever("cable5", 8, [ac.PointForce(1.0, (0.0, -2 * EI))], [ac.Clamp(0.0, "full")])
    fixed = {model.dofs.index(0, "r_XX", k) for k in range(2)}
    assert not fixed & set(model.fixed.tolist())
    tip = ac.solve_static(model, ac.Newton(), steps=4).tip()["displacement"]
    ref = analytic.cantilever_elastica(2.0)
    assert tip[0] == pytest.approx(ref.ux, abs=1e-4) and tip[1] == pytest.approx(ref.uy, abs=1e-4)


def test_rotating_clamp_turns_position_and_slope_of_cable5_and_leaves_the_curvature_free():
    model = cantilever("cable5", 2, constraints=[RotatingClamp(0.0, SpinUpHistory(6.0, 15.0))], density=7800.0)
    r_xx = {model.dofs.index(0, "r_XX", k) for k in range(2)}
    r_x = {model.dofs.index(0, "r_X", k) for k in range(2)}
    assert r_x <= set(model.fixed.tolist()) and not r_xx & set(model.fixed.tolist())
    u, v, a = model.prescribed_motion(20.0)  # past the ramp: theta = 6 (20 - 7.5) rad, omega = 6 rad/s
    theta = 6.0 * (20.0 - 7.5)
    gx = model.fixed.tolist().index(model.dofs.index(0, "r_X", 0))
    assert u[gx] == pytest.approx(math.cos(theta) - 1.0, abs=1e-12)
    assert v[gx] == pytest.approx(-6.0 * math.sin(theta), abs=1e-12)
    assert a[gx] == pytest.approx(-36.0 * math.cos(theta), abs=1e-10)


def test_every_element_declares_what_a_full_clamp_fixes():
    for el in ac.ELEMENTS.values():
        assert "r" in el.clamped_coordinates and "r_X" in el.clamped_coordinates
        assert not any(c.startswith("r_XX") for c in el.clamped_coordinates)


# ---- time and parameters ----------------------------------------------------------------------------------


def test_force_history_is_piecewise_linear_in_time_and_held_outside():
    """The work of a tip force is F(t) . r_tip (r_tip = (1, 0) + u_tip); F(t) from the table by hand."""
    rows = [[0.0, [0.0, 0.0]], [1.0, [0.0, -10.0]], [3.0, [4.0, -10.0]]]
    model = cantilever(loads_=[ac.PointForce(1.0, history=rows)])
    assert model.time_dependent
    x = np.zeros(model.n_free)
    tip = model.free_index[[model.dofs.index(4, "r", 0), model.dofs.index(4, "r", 1)]]
    x[tip] = [0.01, 0.02]
    for t, f in ((-1.0, (0, 0)), (0.5, (0, -5)), (1.0, (0, -10)), (2.0, (2, -10)), (9.0, (4, -10))):
        assert _work(model, x, t) == pytest.approx(1.01 * f[0] + 0.02 * f[1], abs=1e-14)


def test_moment_with_a_parameter_scales_the_load_and_the_functions_take_it_symbolically():
    model = cantilever(loads_=[ac.PointMoment(1.0, 3.0, param="u"), ac.PointForce(1.0, (0.0, -1.0))])
    assert model.parameters == ("u",) and model.n_params == 1 and list(model.p_default) == [1.0]
    f = model.functions
    x = 1e-3 * np.arange(model.n_free)
    r1 = np.array(f.residual(x, 1.0, model.mat, 0.0, [1.0])).ravel()
    r2 = np.array(f.residual(x, 1.0, model.mat, 0.0, [2.0])).ravel()
    r0 = np.array(f.residual(x, 1.0, model.mat, 0.0, [0.0])).ravel()
    np.testing.assert_allclose(r2 - r0, 2 * (r1 - r0), rtol=1e-9, atol=1e-9)
    assert np.max(np.abs(r1 - r0)) > 1.0
    # keyword calls may omit t and p (defaults 0 and p_default)
    np.testing.assert_array_equal(np.array(f.residual(x=x, lam=1.0, mat=model.mat)["R"]).ravel(), r1)


def test_a_static_solve_does_not_rebuild_for_another_parameter_value():
    model = cantilever(loads_=[ac.PointForce(1.0, (0.0, -10.0), param="scale")])
    fns = model.functions
    sol = ac.solve_static(model, ac.Newton())
    assert model.functions is fns and sol.tip()["displacement"][1] < 0


def test_load_input_errors_name_the_parameter():
    with pytest.raises(ValueError, match=r"^value:"):
        ac.PointForce(1.0)
    with pytest.raises(ValueError, match=r"^value:"):
        ac.PointForce(1.0, (0.0, 1.0), history=[[0.0, [0.0, 1.0]]])
    with pytest.raises(ValueError, match=r"^param:"):
        ac.PointMoment(1.0, 1.0, param="not a name")
    beam, mat = ac.Beam("ne", 1.0, 0.01, 0.01, 2), ac.plane_stress(2e11, 0.3)
    with pytest.raises(ValueError, match=r"^history:"):
        ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointForce(1.0, history=[[1.0, [0.0, 1.0]], [0.5, [0.0, 2.0]]])])
    with pytest.raises(ValueError, match=r"^history:"):
        ac.Model(beam, mat, [ac.Clamp(0.0)], [ac.PointMoment(1.0, history=[[0.0, [0.0, 1.0]]])])


# ---- registries and scenes ----------------------------------------------------------------------------


SCENE = """
[beam]
element = "ne"
length = 1.0
height = 0.01
width = 0.01
elements = 4

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3
density = 7800.0

[[constraint]]
kind = "clamp"

[[load]]
kind = "moment"
at = 1.0
history = [[0.0, 0.0], [0.1, 5.0]]

[analysis]
kind = "dynamic"
t_end = 0.1
dt = 0.01
"""


def test_scene_reads_a_history_for_a_dynamic_analysis_and_refuses_it_otherwise():
    import tomllib

    from ancf_casadi.app.scene import SceneError, scene_from_dict

    scene = scene_from_dict(tomllib.loads(SCENE))
    (moment,) = scene.model.loads
    assert moment.history.times == (0.0, 0.1) and moment.history.values == ((0.0,), (5.0,))
    static = SCENE.replace('kind = "dynamic"\nt_end = 0.1\ndt = 0.01', 'kind = "static"')
    with pytest.raises(SceneError, match=r"^load\[0\]\.history:"):
        scene_from_dict(tomllib.loads(static))
    bad = SCENE.replace("[0.1, 5.0]", "[0.1, [5.0, 1.0]]")
    with pytest.raises(SceneError, match=r"^load\[0\]\.history:"):
        scene_from_dict(tomllib.loads(bad))


def test_a_new_load_kind_is_one_class_and_one_registry_line(monkeypatch):
    """A ramp force F(t) = value * t / ramp: the scene reads it from the registry, nothing else changes."""
    import tomllib

    from ancf_casadi.app.scene import scene_from_dict

    @dataclass(frozen=True)
    class Ramp:
        kind: ClassVar[str] = "ramp"
        conservative: ClassVar[bool] = True
        time_dependent: ClassVar[bool] = True
        at: float
        value: tuple[float, ...]
        ramp: float = 1.0
        param: str | None = None

        def validate(self, dofs, material):
            ac.PointForce(self.at, self.value).validate(dofs, material)

        def terms(self, ctx):
            f = ac.PointForce(self.at, self.value).generalized_force(ctx.dofs)
            return loads.LoadTerms(work=ctx.t / self.ramp * ca.dot(ca.DM(f), ctx.q))

    monkeypatch.setitem(loads.LOADS, "ramp", Ramp)
    text = SCENE.replace(
        'kind = "moment"\nat = 1.0\nhistory = [[0.0, 0.0], [0.1, 5.0]]',
        'kind = "ramp"\nat = 1.0\nvalue = [0.0, -2.0]\nramp = 0.5',
    )
    model = scene_from_dict(tomllib.loads(text)).model
    x = np.zeros(model.n_free)
    x[model.free_index[model.dofs.index(4, "r", 1)]] = 0.1
    assert _work(model, x, 0.25) == pytest.approx(0.1 * -2.0 * 0.5, rel=1e-14)


# ---- post-processing ------------------------------------------------------------------------------------


def test_vectorised_rotation_and_points_equal_the_element_by_element_ones(rng):
    model = cantilever("cable", 6, [ac.PointMoment(1.0, 6 * EI)])
    q = ac.solve_static(model, ac.Newton(), steps=4).q  # rolled past pi
    xs = np.linspace(0.0, 1.0, 13)
    rot = results.rotation(model.dofs, q, xs)
    ref = [float(section_angle(model.dofs, q, x)) for x in xs]
    np.testing.assert_allclose(rot, ref, rtol=0, atol=1e-13)
    assert rot[-1] == pytest.approx(6.0, rel=1e-2)  # the arc M L / EI = 6 rad, 6 cubic elements: 0.7 % off
    pos, _ = results.point(model.dofs, q, xs)
    for x, p in zip(xs, pos, strict=True):
        np.testing.assert_allclose(p, model.material_point(q, x), rtol=0, atol=1e-14)


def test_every_package_is_installed():
    """pyproject.toml lists the packages explicitly (the studies install under another name): a package
    missing from the list would be absent from a regular, non-editable install."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(root).parts) for p in (root / "ancf_casadi").rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)
