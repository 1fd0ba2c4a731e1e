"""The pre-integrated element kernels: equal to the Gauss-point kernels, chosen where they apply, and the
paper's Shen entries unchanged."""

from __future__ import annotations

import dataclasses
import os
import shutil

import numpy as np
import pytest
from models import CASES, build_model

import ancf_casadi as ac
from ancf_casadi.elements.ne import NE
from ancf_casadi.kernels.compiled import COMPILED, CompileOptions, compile_kernel
from ancf_casadi.kernels.kernel import element_kernel, strain_energy
from ancf_casadi.kernels.materials import Measure
from ancf_casadi.kernels.preintegration import (
    Integration,
    applies,
    pays,
    preintegrated_kernel,
    preintegrated_tangent_kernel,
    select_kernel,
    shape_scaling,
)
from ancf_casadi_studies.static_tables import paper_values  # the paper's printed values (reference data)

# ne3d's Gauss kernel takes as long to build as shen's: in the slow run only
CONTINUUM = ("omsh", "ne", "patsh", "omsh3d", pytest.param("ne3d", marks=pytest.mark.slow), "shen")
OTHERS = ("cable", "cable3d", "cable5", "ne_ans", "ne3d_eas")
# the paper prints 8 decimals: its entries carry +-5e-9 m of rounding
PAPER_TOL = 5e-9


def _laws(el: ac.Element) -> list[ac.Law]:
    return [ac.Law.ISOTROPIC] if el.dim == 3 else [ac.Law.PLANE_STRESS, ac.Law.PLANE_STRAIN]


def _outputs(f, *args) -> np.ndarray:
    return np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in f.call(list(args))])


@pytest.mark.parametrize("name", CONTINUUM)
def test_energy_gradient_hessian_equal_the_gauss_kernel(name):
    """Both kernels sum the same polynomial over the same Gauss rule: equal to round-off (1e-12 relative to
    the largest entry) on random configurations, sections and materials, for every law of the element."""
    el = ac.get_element(name)
    rng = np.random.default_rng(7)
    for law in _laws(el):
        gauss, pre = element_kernel(el, law), preintegrated_kernel(el, law)
        for _ in range(3):
            geom = np.array([rng.uniform(0.05, 2.0), rng.uniform(0.005, 0.5), rng.uniform(0.005, 0.5)])
            mat = np.array([rng.uniform(1e6, 3e11), rng.uniform(-0.5, 0.45), rng.uniform(0.5, 1.0)])
            u = rng.uniform(0.01, 0.3) * rng.standard_normal(el.n_dofs)  # large strains: the quartic counts
            for what in ("energy", "gradient", "hessian"):
                a = _outputs(getattr(gauss, what), u, geom, mat)
                b = _outputs(getattr(pre, what), u, geom, mat)
                assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a)), (name, law, what)


def test_hessian_is_symmetric_and_the_gradient_is_the_energys():
    """The closed-form Hessian and gradient against central differences of the energy and the gradient."""
    el = ac.get_element("omsh3d")
    pre = preintegrated_kernel(el, ac.Law.ISOTROPIC)
    rng = np.random.default_rng(3)
    geom, mat = np.array([0.3, 0.05, 0.02]), np.array([1e9, 0.3, 0.8])
    u = 0.1 * rng.standard_normal(el.n_dofs)
    H = np.asarray(pre.hessian(u, geom, mat))
    np.testing.assert_array_equal(H, H.T)
    g = np.asarray(pre.gradient(u, geom, mat)[1]).ravel()
    d = 1e-6 * rng.standard_normal(el.n_dofs)
    dU = float(pre.energy(u + d, geom, mat)) - float(pre.energy(u - d, geom, mat))
    assert abs(dU - 2 * g @ d) < 1e-6 * abs(dU)  # central difference: O(|d|^2) relative
    dg = np.asarray(pre.gradient(u + d, geom, mat)[1]).ravel() - np.asarray(pre.gradient(u - d, geom, mat)[1]).ravel()
    np.testing.assert_allclose(dg, 2 * H @ d, rtol=0, atol=1e-6 * np.max(np.abs(dg)))


def test_shape_functions_factor_into_a_geometry_monomial():
    """Shen: r_YZ's shape function is N Y Z = h w N eta zeta, r_X's the length times a Hermite polynomial."""
    exps = shape_scaling(ac.get_element("shen"))
    coords = ac.get_element("shen").coordinates
    assert exps[coords.index("r_X")].tolist() == [1, 0, 0]
    assert exps[coords.index("r_YZ")].tolist() == [0, 1, 1]
    assert exps[coords.index("r")].tolist() == [0, 0, 0]


def test_an_element_whose_shape_does_not_factor_keeps_the_gauss_kernel():
    """Y + Y^2 mixes two powers of the height: not a monomial times a function of Y / h, so no
    pre-integration (the geometry could not stay symbolic); ``auto`` falls back to Gauss points."""

    def shape(xi, y, z, length, height, width):
        return (
            *NE.shape(xi, y, z, length, height, width)[:3],
            y + y**2,
            *NE.shape(xi, y, z, length, height, width)[4:],
        )

    odd = dataclasses.replace(NE, name="ne_odd", shape=shape)
    assert shape_scaling(odd) is None
    assert not applies(odd, ac.Law.PLANE_STRESS)
    with pytest.raises(ValueError, match="^integration:"):
        select_kernel(odd, ac.Law.PLANE_STRESS, integration="preintegrated")


@pytest.mark.parametrize("name", OTHERS)
def test_cables_and_assumed_or_enhanced_strains_are_not_preintegrated(name):
    el = ac.get_element(name)
    law = ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS
    assert not applies(el, law)
    if el.element_energy is None:  # (building the enhanced-strain kernel takes seconds)
        assert select_kernel(el, law, integration="auto") is element_kernel(el, law)
    with pytest.raises(ValueError, match="^integration: 'preintegrated' applies"):
        select_kernel(el, law, integration="preintegrated")


def test_auto_preintegrates_the_tangent_of_the_spatial_rules_only():
    shen, ne = ac.get_element("shen"), ac.get_element("ne")
    assert pays(shen) and pays(ac.get_element("ne3d")) and pays(ac.get_element("omsh3d"))
    assert not pays(ne) and not pays(ac.get_element("omsh")) and not pays(ac.get_element("patsh"))
    auto = select_kernel(shen, ac.Law.ISOTROPIC)
    assert auto is preintegrated_tangent_kernel(shen, ac.Law.ISOTROPIC)
    assert auto.hessian is preintegrated_kernel(shen, ac.Law.ISOTROPIC).hessian
    assert auto.energy is strain_energy(shen, ac.Law.ISOTROPIC, None, Measure.GREEN, False)
    assert select_kernel(ne, ac.Law.PLANE_STRESS) is element_kernel(ne, ac.Law.PLANE_STRESS)
    assert select_kernel(ne, ac.Law.PLANE_STRESS, integration="preintegrated") is preintegrated_kernel(
        ne, ac.Law.PLANE_STRESS
    )
    assert select_kernel(ne, ac.Law.PLANE_STRESS, integration="preintegrated_tangent") is preintegrated_tangent_kernel(
        ne, ac.Law.PLANE_STRESS
    )
    assert select_kernel(shen, ac.Law.ISOTROPIC, integration=Integration.GAUSS) is element_kernel(
        shen, ac.Law.ISOTROPIC
    )
    # a curved reference is not the straight one the matrices are integrated on: Gauss kernel
    curved = select_kernel(ne, ac.Law.PLANE_STRESS, curved=True, integration="preintegrated")
    assert curved is element_kernel(ne, ac.Law.PLANE_STRESS, curved=True)


def test_tangent_kernel_shares_the_gauss_kernels_energy_and_gradient():
    """``preintegrated_tangent``: the Gauss kernel's energy and gradient Functions, graph and name, so that
    their compiled libraries are the same files; the pre-integrated Hessian."""
    el, law = ac.get_element("patsh"), ac.Law.PLANE_STRAIN
    tangent, gauss = preintegrated_tangent_kernel(el, law), element_kernel(el, law)
    assert tangent.energy is gauss.energy
    assert tangent.gradient.name() == gauss.gradient.name()
    assert tangent.gradient.serialize() == gauss.gradient.serialize()
    assert tangent.hessian is preintegrated_kernel(el, law).hessian


def test_model_option_is_validated_before_any_graph():
    beam = ac.Beam("cable", 1.0, 0.01, 0.01, 2)
    mat = ac.plane_stress(2e11, 0.3)
    with pytest.raises(ValueError, match="^integration: unknown integration 'exact'"):
        ac.Model(beam, mat, integration="exact")
    with pytest.raises(ValueError, match="^integration: 'preintegrated' applies"):
        ac.Model(beam, mat, integration="preintegrated")
    assert ac.Model(beam, mat).integration is Integration.AUTO
    assert ac.Model(ac.Beam("ne", 1.0, 0.01, 0.01, 2), mat, integration="gauss").integration is Integration.GAUSS


@pytest.mark.parametrize("integration", ["auto", "preintegrated"])
@pytest.mark.parametrize("case", ["slender_force", "slender_moment", "thick_force"])
def test_shen_table_entries_unchanged(case, integration):
    """Tables 2, 3 and 5, Shen, 5 elements: the pre-integrated models reproduce the paper's entries to their
    printed precision (IPOPT's tolerance puts the tip within about 1e-10 m of the discrete solution)."""
    model = dataclasses.replace(build_model(CASES[case], "shen", 5), integration=integration)
    sol = ac.solve_static(model)
    assert sol.status is ac.Status.CONVERGED
    assert abs(sol.tip()["displacement"][1] - paper_values()[(case, "shen", 5)]) < PAPER_TOL


@pytest.mark.slow
@pytest.mark.parametrize("case", ["slender_force", "slender_moment", "thick_force"])
def test_shen_table_entries_unchanged_10_elements(case):
    model = dataclasses.replace(build_model(CASES[case], "shen", 10), integration="preintegrated")
    assert abs(ac.solve_static(model).tip()["displacement"][1] - paper_values()[(case, "shen", 10)]) < PAPER_TOL


@pytest.mark.skipif(shutil.which(os.environ.get("CC") or "cc") is None, reason="no C compiler on this machine")
def test_compiled_preintegrated_kernel_equals_interpreted(tmp_path):
    """The compiled path compiles the pre-integrated kernel like the Gauss one (omsh: a second at -O1)."""
    el = ac.get_element("omsh")
    pre = preintegrated_kernel(el, ac.Law.PLANE_STRESS)
    ck = compile_kernel(pre, CompileOptions(flags=("-O1",), cache_dir=str(tmp_path)))
    assert all(p.path == COMPILED for p in ck.parts)
    rng = np.random.default_rng(1)
    u, geom, mat = 0.1 * rng.standard_normal(el.n_dofs), np.array([0.2, 0.02, 0.01]), np.array([2e11, 0.3, 0.9])
    for what in ("energy", "gradient", "hessian"):
        a = _outputs(getattr(pre, what), u, geom, mat)
        b = _outputs(getattr(ck.kernel, what), u, geom, mat)
        assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(a))
