"""Every load kind gives its planar form (``planar()``), and the selection's planar copy of a spatial model
keeps every load, whatever its kind, or refuses it by its kind."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import pytest

import ancf_casadi as ac
from ancf_casadi.selection.remesh import planar_model

# per registered kind: (a spatial instance in the X–Y plane, the planar value it must give, one that leaves
# the plane); a kind added to ac.LOADS without an entry here fails test_every_kind_has_a_sample
IN_PLANE = {
    "force": (ac.PointForce(1.0, (3.0, -2.0, 0.0)), (3.0, -2.0), ac.PointForce(1.0, (3.0, -2.0, 0.5))),
    "follower": (ac.FollowerForce(1.0, (0.0, -2.0, 0.0)), (0.0, -2.0), ac.FollowerForce(1.0, (0.0, 0.0, 1.0))),
    "moment": (ac.PointMoment(1.0, (0.0, 0.0, 4.0)), 4.0, ac.PointMoment(1.0, (1.0, 0.0, 4.0))),
    "gravity": (ac.Gravity((0.0, -9.81, 0.0)), (0.0, -9.81), ac.Gravity((0.0, 0.0, -9.81))),
}


def test_every_kind_has_a_sample():
    assert set(IN_PLANE) == set(ac.LOADS)


@pytest.mark.parametrize("kind", sorted(ac.LOADS))
def test_every_load_kind_gives_its_planar_form_or_refuses_by_kind(kind):
    spatial, value, out_of_plane = IN_PLANE[kind]
    planar = spatial.planar()
    assert type(planar) is ac.LOADS[kind] and planar.value == value
    assert planar.planar() == planar  # a planar load is its own planar form
    mat = ac.plane_stress(2e11, 0.3, density=7800.0)
    ac.Model(ac.Beam("ne", 1.0, 0.01, 0.01, 2), mat, [ac.Clamp(0.0)], [planar])  # valid on a planar beam
    with pytest.raises(ValueError, match=rf"^loads: the '{kind}' load .* leaves the X–Y plane"):
        out_of_plane.planar()


@pytest.mark.parametrize(
    ("load", "rows"),
    [
        (ac.PointForce(1.0, history=[[0.0, [1.0, 2.0, 0.0]], [1.0, [3.0, 4.0, 0.0]]]), ((1.0, 2.0), (3.0, 4.0))),
        (ac.FollowerForce(1.0, history=[[0.0, [0.0, 0.0, 0.0]], [1.0, [0.0, -1.0, 0.0]]]), ((0.0, 0.0), (0.0, -1.0))),
        (ac.PointMoment(1.0, history=[[0.0, [0.0, 0.0, 0.0]], [1.0, [0.0, 0.0, 5.0]]]), ((0.0,), (5.0,))),
    ],
)
def test_a_history_gives_its_planar_rows(load, rows):
    planar = load.planar()
    assert planar.history.times == load.history.times and planar.history.values == rows


CLAMP_AND_SYMMETRY = (ac.Clamp(0.0), ac.Symmetry())


def spatial(loads, constraints=CLAMP_AND_SYMMETRY) -> ac.Model:
    mat = ac.isotropic(2e11, 0.3, density=7800.0, shear_factor=ac.paper_shear_factor(0.3))
    return ac.Model(ac.Beam("ne3d_eas", 1.0, 0.01, 0.01, 4), mat, constraints, loads)


def test_the_planar_copy_keeps_a_follower_force_beside_a_dead_force():
    """The defect: the copy kept only the kinds it knew (force, gravity, moment) and dropped the follower."""
    model = spatial([ac.FollowerForce(1.0, (0.0, -1.0, 0.0)), ac.PointForce(1.0, (0.5, 0.0, 0.0))])
    planar = planar_model(model)
    assert [ld.kind for ld in planar.loads] == ["follower", "force"]
    assert [ld.value for ld in planar.loads] == [(0.0, -1.0), (0.5, 0.0)]
    assert planar.beam.dim == 2 and not planar.conservative


def test_the_planar_copy_of_every_kind_at_once():
    model = spatial([IN_PLANE[k][0] for k in sorted(ac.LOADS)])
    assert [ld.kind for ld in planar_model(model).loads] == sorted(ac.LOADS)


@dataclass(frozen=True)
class Ramp:
    """A load kind without a planar form: a force growing with time (as a new kind would be written)."""

    kind: ClassVar[str] = "ramp"
    conservative: ClassVar[bool] = True
    time_dependent: ClassVar[bool] = True
    at: float
    value: tuple[float, ...]
    param: str | None = None

    def validate(self, dofs, material):
        ac.PointForce(self.at, self.value).validate(dofs, material)

    def terms(self, ctx):
        raise AssertionError("not built")


def test_a_kind_without_a_planar_form_is_refused_by_its_kind_never_dropped():
    model = spatial([ac.PointForce(1.0, (0.0, -1.0, 0.0)), Ramp(1.0, (0.0, -1.0, 0.0))])
    with pytest.raises(ValueError, match=r"^loads: the 'ramp' load has no planar form"):
        planar_model(model)


def test_an_out_of_plane_load_keeps_the_spatial_model():
    model = spatial([ac.PointForce(1.0, (0.0, -1.0, 0.2))], constraints=(ac.Clamp(0.0),))
    with pytest.raises(ValueError, match=r"^loads: the 'force' load \[0.0, -1.0, 0.2\] leaves the X–Y plane"):
        planar_model(model)
