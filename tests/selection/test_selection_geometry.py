"""A chosen model is the user's model with element and mesh changed: its reference geometry, supports, loads
and hub inertias carry over (the defect: the candidate beam was built anew, straight along X)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.selection.model_error import bending_strain_ratio
from ancf_casadi.selection.remesh import planar_model, with_element

PLANAR = ac.plane_stress(2e11, 0.3, shear_factor=ac.paper_shear_factor(0.3))
SPATIAL = ac.isotropic(2e11, 0.3, shear_factor=ac.paper_shear_factor(0.3))


def vertical(element: str = "ne", n: int = 8) -> ac.Model:
    """The slender Table 2 cantilever (1 x 0.01 x 0.01 m) standing up along Y, a 10 N tip force along -X."""
    beam = ac.Beam(element, 1.0, 0.01, 0.01, n, ac.Straight(direction=(0.0, 1.0)))
    return ac.Model(beam, PLANAR, [ac.Clamp(0.0)], [ac.PointForce(1.0, (-10.0, 0.0))])


def half_circle(element: str = "ne", n: int = 8) -> ac.Model:
    """A half-circle arch of length 1 m (radius 1/pi) clamped at its start, a 2 N force at its free end."""
    beam = ac.Beam(element, None, 0.01, 0.01, n, ac.Arc(1.0 / math.pi, math.pi))
    return ac.Model(beam, PLANAR, [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -2.0))])


def tip(model: ac.Model) -> np.ndarray:
    return np.asarray(ac.solve_static(model, ac.Newton()).tip()["position"], dtype=float)


@pytest.mark.parametrize("build", [vertical, half_circle])
def test_the_chosen_model_keeps_the_geometry_and_solves_the_users_model(build):
    model = build()
    choice = ac.choose_model(model, rtol=1e-2)
    chosen = choice.model
    assert choice.met
    assert chosen.beam.reference_geometry == model.beam.reference_geometry
    assert (chosen.beam.element.name, chosen.beam.n_elements) == (choice.element, choice.n_elements)
    assert chosen.constraints == model.constraints and chosen.loads == model.loads
    el = ac.get_element(choice.element)
    direct = replace(model, beam=replace(model.beam, element=el, n_elements=choice.n_elements))
    # the same model solved twice by Newton (tolerance 1e-10 on the scaled residual): equal to round-off
    np.testing.assert_allclose(tip(chosen), tip(direct), rtol=0, atol=1e-9)
    # and not the straight beam along X (whose tip stays near (1, 0)): the vertical tip is at about
    # (-PL^3/3EI, L) = (-0.02, 1.0) (beam theory, to the 2e-4 m shortening), the arch's near (0, 2/pi)
    expected = (-0.02, 1.0) if build is vertical else (0.0, 2.0 / math.pi)
    np.testing.assert_allclose(tip(chosen), expected, atol=0.02)


def test_a_spatial_vertical_cantilever_keeps_its_geometry_in_the_planar_copy():
    beam = ac.Beam("ne3d_eas", 1.0, 0.01, 0.01, 4, ac.Straight(direction=(0.0, 1.0, 0.0)))
    model = ac.Model(beam, SPATIAL, [ac.Clamp(0.0), ac.Symmetry()], [ac.PointForce(1.0, (-10.0, 0.0, 0.0))])
    planar = planar_model(model)
    assert planar.beam.dim == 2 and planar.beam.reference_geometry == model.beam.reference_geometry
    choice = ac.choose_model(model, rtol=1e-2)
    assert choice.model.beam.dim == 2 and choice.model.beam.reference_geometry == model.beam.reference_geometry
    np.testing.assert_allclose(tip(choice.model), (-0.02, 1.0), atol=0.02)


def test_a_section_turned_out_of_the_plane_is_not_planar():
    """Height along Z: bending in X–Y is about the other axis, which a planar element cannot model."""
    beam = ac.Beam("ne3d_eas", 1.0, 0.01, 0.02, 4, ac.Straight(normal=(0.0, 0.0, 1.0)))
    model = ac.Model(beam, SPATIAL, [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -1.0, 0.0))])
    with pytest.raises(ValueError, match=r"^geometry: the section's direction d2 leaves the X–Y plane"):
        planar_model(model)


def test_hub_inertias_supports_and_options_carry_over():
    model = replace(vertical(), inertias=(ac.HubInertia(0.5, 0.0),), integration="gauss")
    for m in (with_element(model, "cable5", 5), planar_model(replace(model, beam=model.beam))):
        assert m.inertias == model.inertias and m.constraints == model.constraints
        assert m.integration == model.integration and m.beam.reference_geometry == model.beam.reference_geometry


def test_a_curve_and_a_structure_are_refused_by_name():
    points = [(math.sin(0.1 * k), 1.0 - math.cos(0.1 * k), 0.0) for k in range(6)]  # equally spaced on a circle
    beam = ac.Beam("ne", None, 0.01, 0.01, 5, ac.Curve(points))
    curve = ac.Model(beam, PLANAR, [ac.Clamp(0.0)], [ac.PointForce(beam.length, (0.0, -1.0))])
    with pytest.raises(ValueError, match=r"^geometry: a Curve's points are its mesh"):
        ac.choose_model(curve, rtol=1e-2)
    second = ac.Beam("ne", 1.0, 0.01, 0.01, 2, ac.Straight(origin=(1.0, 0.0), direction=(0.0, 1.0)))
    members = (ac.Member("a", ac.Beam("ne", 1.0, 0.01, 0.01, 2)), ac.Member("b", second))
    frame = ac.Model(ac.Structure(members, (ac.Joint("rigid", "a", "b"),)), PLANAR, [ac.Clamp(0.0, member="a")])
    with pytest.raises(ValueError, match=r"^beam: the selection meshes a single Beam; a Structure"):
        ac.choose_model(frame, rtol=1e-2)


def test_the_cables_strain_term_measures_the_change_of_curvature():
    """An unloaded arch is unstrained: its strain term is 0, not C (h / R)^2 = 2.5e-4 of its reference
    curvature (the term entered the cable's model error on a curved reference)."""
    arch = half_circle("cable5", 8)
    assert bending_strain_ratio(arch, arch.q_ref) == pytest.approx(0.0, abs=1e-15)
    straight = with_element(replace(arch, beam=ac.Beam("cable5", 1.0, 0.01, 0.01, 8)), "cable5", 8)
    assert bending_strain_ratio(straight, straight.q_ref) == 0.0
