"""A candidate of the model selection is the user's model with element and mesh changed: every registered
support and load kind, on either remeshable geometry, comes through unchanged (the defect: the candidate was
built anew from the load kinds the selection knew, straight along X).  A kind added to ``ac.SUPPORTS`` or
``ac.LOADS`` without a sample here fails ``test_every_kind_has_a_sample``."""

from __future__ import annotations

import math

import pytest

import ancf_casadi as ac
from ancf_casadi.selection.remesh import with_element

SUPPORT_SAMPLES = {
    "clamp": ac.Clamp(0.0),
    "pin": ac.Pin(0.0),
    "symmetry": ac.Symmetry(),
    "prescribed": ac.Prescribed(1.0, "r.z", 0.0),
}
LOAD_SAMPLES = {
    "force": ac.PointForce(1.0, (0.0, -2.0, 0.0)),
    "follower": ac.FollowerForce(1.0, (0.0, -2.0, 0.0)),
    "moment": ac.PointMoment(1.0, (0.0, 0.0, 0.5)),
    "gravity": ac.Gravity((0.0, -9.81, 0.0)),
}
GEOMETRIES = {  # (length, geometry): a straight beam is given its length, an arc has its own
    "straight up": (1.0, ac.Straight(direction=(0.0, 1.0, 0.0))),
    "arc": (None, ac.Arc(1.0 / math.pi, math.pi)),
}


def test_every_kind_has_a_sample():
    assert set(SUPPORT_SAMPLES) == set(ac.SUPPORTS)
    assert set(LOAD_SAMPLES) == set(ac.LOADS)


@pytest.mark.parametrize("geometry", sorted(GEOMETRIES))
@pytest.mark.parametrize("load", sorted(LOAD_SAMPLES))
@pytest.mark.parametrize("support", sorted(SUPPORT_SAMPLES))
def test_a_candidate_carries_the_geometry_supports_and_loads(support, load, geometry):
    supports = (ac.Clamp(0.0),) if support == "clamp" else (ac.Clamp(0.0), SUPPORT_SAMPLES[support])
    length, shape = GEOMETRIES[geometry]
    beam = ac.Beam("ne3d_eas", length, 0.01, 0.01, 4, shape)
    model = ac.Model(beam, ac.isotropic(2e11, 0.3, density=7800.0), supports, (LOAD_SAMPLES[load],))
    chosen = with_element(model, "ne3d", 6)
    assert chosen.beam.element.name == "ne3d" and chosen.beam.n_elements == 6
    assert chosen.beam.reference_geometry == model.beam.reference_geometry
    assert chosen.beam.length == pytest.approx(model.beam.length, rel=1e-15)
    assert chosen.constraints == model.constraints and chosen.loads == model.loads
    assert chosen.material == model.material
