"""References validated where they are built: a Curve's spacing and folds, a reference out of the plane of
a planar element, degenerate arcs, and joints that join a node twice or in a loop."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.model.geometry import Arc, Curve
from ancf_casadi.model.reference_checks import SPACING_LIMIT, SPACING_WARN, GeometryWarning


def _straight(x) -> list[tuple[float, float]]:
    return [(float(v), 0.0) for v in x]


def test_points_far_from_equally_spaced_are_refused_with_the_ratio():
    # the case: solved as equally spaced, the tip came out 0.34x the right value
    with pytest.raises(ValueError, match=r"^points: the longest chord \(points 2 to 3\) is 998 times the shortest"):
        Curve(_straight([0.0, 0.001, 0.002, 1.0]))


def test_points_somewhat_unevenly_spaced_warn_with_the_ratio():
    ratio = (SPACING_WARN + SPACING_LIMIT) / 2  # between the two bounds
    x = np.concatenate([[0.0], np.cumsum([1.0, 1.0, ratio])])
    with pytest.warns(GeometryWarning, match=rf"^points: the longest chord .* is {ratio:.3g} times the shortest"):
        Curve(_straight(x))


def test_equally_spaced_points_of_an_arc_pass_without_a_warning():
    arc = Arc(1.0, math.pi)
    st = [arc.station(s) for s in np.linspace(0.0, arc.length, 9)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Curve([s.position for s in st], [s.tangent for s in st])
        Curve([s.position for s in st])


def test_tangents_that_turn_back_against_the_chord_are_refused():
    # the other case: a straight line whose given tangents point backwards at one node
    points = _straight([0.0, 1.0, 2.0, 3.0])
    tangents = [(1.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (1.0, 0.0)]
    with pytest.raises(ValueError, match=r"^tangents\[2\]: the tangent at point 2 turns back against the chord"):
        Curve(points, tangents)


def test_tangents_far_from_the_chords_warn():
    points = _straight([0.0, 1.0, 2.0])
    c, s = math.cos(math.radians(60.0)), math.sin(math.radians(60.0))
    with pytest.warns(GeometryWarning, match=r"^tangents: the tangent at point 1 is 60 degrees from the chord"):
        Curve(points, [(1.0, 0.0), (c, s), (1.0, 0.0)])


def test_points_that_fold_back_are_refused():
    # there and back along X: the default tangent at point 2 is zero (now: the fold named at its point)
    points = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (1.0, 0.01)]
    with pytest.raises(ValueError, match=r"^points: the curve turns back at point 2"):
        Curve(points)


def test_coinciding_points_name_them():
    with pytest.raises(ValueError, match=r"^points: points 1 and 2 coincide"):
        Curve([(0.0, 0.0), (1.0, 0.0), (1.0, 0.0)])


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (lambda: Arc(0.0, 1.0), "radius"),
        (lambda: Arc(1.0, 0.0), "angle"),
        (lambda: Arc(1.0, -1.0), "angle"),
        (lambda: Arc(1.0, 2 * math.pi + 0.1), "angle"),
        (lambda: Arc(1.0, math.nan), "angle"),
        (lambda: Arc(1.0, 1.0, tangent=(0.0, 0.0)), "tangent"),
        (lambda: Arc(1.0, 1.0, normal=(2.0, 0.0)), "normal"),
    ],
)
def test_degenerate_arcs_are_refused_by_name(make, key):
    with pytest.raises(ValueError, match=f"^{key}:"):
        make()


def test_a_curve_that_leaves_the_plane_after_its_first_point_is_refused_by_the_beam():
    # before: accepted by Beam (only the first station was checked), failing later in the Model
    points = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (3.0, 0.0, 0.1)]
    with pytest.raises(ValueError, match=r"^geometry: points\[3\] has z = 0.1; a planar element"):
        ac.Beam("cable", None, 0.01, 0.01, 3, Curve(points))
    ac.Beam("cable3d", None, 0.01, 0.01, 3, Curve(points))  # a spatial element takes it


def _members(n: int = 3) -> tuple:
    """Members meeting at the point (1, 0): a along X, b and c from there."""
    a = ac.Member("a", ac.Beam("ne", 1.0, 0.01, 0.01, 2))
    b = ac.Member("b", ac.Beam("ne", 1.0, 0.01, 0.01, 2, ac.Straight(origin=(1.0, 0.0), direction=(0.0, 1.0))))
    c = ac.Member("c", ac.Beam("ne", 1.0, 0.01, 0.01, 2, ac.Straight(origin=(1.0, 0.0), direction=(1.0, 0.0))))
    return (a, b, c)[:n]


def test_a_node_joined_twice_as_b_is_refused_naming_the_joint():
    joints = (ac.Joint("rigid", "a", "b"), ac.Joint("rigid", "c", "b", at_a="start"))
    with pytest.raises(ValueError, match=r"^b: joint 1 joins member 'b' at 'start' as 'b', as joint 0 does"):
        ac.Structure(_members(), joints)


def test_a_loop_of_joints_is_refused_naming_the_joint():
    joints = (
        ac.Joint("rigid", "a", "b"),
        ac.Joint("rigid", "b", "c", "start"),
        ac.Joint("hinge", "c", "a", "start", "end"),
    )
    with pytest.raises(ValueError, match=r"^b: joint 2 joins member 'c' at 'start' and member 'a' at 'end', which"):
        ac.Structure(_members(), joints)
    ac.Structure(_members(), joints[:2])  # three members at one node, each joined once


def test_an_arc_tighter_than_its_section_is_refused_and_a_thick_one_warns():
    # h = 0.01: the inner fibre (y = h/2) of an arc of radius R has the length 1 - h / (2 R) per unit length
    with pytest.raises(ValueError, match=r"^geometry: an arc of radius 0.004 m .* inner fibre is -0.25 times"):
        ac.Beam("ne", None, 0.01, 0.01, 4, Arc(0.004, 1.0))
    with pytest.warns(GeometryWarning, match=r"^radius: an arc of radius 0.009 m .* inner fibre is 0.444 times"):
        ac.Beam("ne", None, 0.01, 0.01, 4, Arc(0.009, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ac.Beam("ne", None, 0.01, 0.01, 4, Arc(0.05, 1.0))  # R = 5 h: 0.9


def test_a_curve_tighter_than_its_section_names_its_point():
    arc = Arc(0.004, 1.0)  # the points of the arc above: the curvature of the Hermite interpolant at a node
    points = [arc.station(s).position for s in np.linspace(0.0, arc.length, 5)]
    with pytest.raises(ValueError, match=r"^geometry: the curve at point \d with a section of 0.01 x 0.01 m"):
        ac.Beam("ne", None, 0.01, 0.01, 4, Curve(points))
