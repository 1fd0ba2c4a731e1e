"""Scene tables of the geometry: ``[beam]`` (one member), ``[[member]]`` and ``[[joint]]``.

A beam or member table takes, besides ``element``, ``length``, ``height``, ``width`` and ``elements``, the
geometry keys of its reference centreline (:mod:`ancf_casadi.model.geometry`):

* ``start`` (the first node, default the origin), ``direction`` and ``normal`` (d2) of a straight beam;
* ``arc = {radius, angle | degrees, tangent, normal}``: a circular arc from ``start`` (``length`` may be
  left out: it is ``radius * angle``);
* ``curve = {points, tangents, normals}``: nodes and tangents given (``elements`` = points - 1).

``[[member]]`` tables add ``name``; ``element``, ``height`` and ``width`` default to the first member's.
``[[joint]]`` tables: ``kind`` (``rigid`` | ``hinge``), members ``a`` and ``b``, and ``at_a`` / ``at_b``
(``"start"``, ``"end"`` or the arclength of a node; default the end of a and the start of b).  Every error
names its key (``member[1].arc.radius``).
"""

from __future__ import annotations

import math
import warnings
from typing import Any

from ancf_casadi.app.scene_tables import SceneError, check_table, under
from ancf_casadi.model.dofs import DofMap
from ancf_casadi.model.geometry import Arc, Curve, Geometry, Straight, check_planar, check_section
from ancf_casadi.model.mesh import Beam
from ancf_casadi.model.reference_checks import GeometryWarning
from ancf_casadi.model.structure import Joint, Member, Structure, joint_map

BEAM_KEYS = {"element", "length", "height", "width", "elements"}
GEOMETRY_KEYS = {"start", "direction", "normal", "arc", "curve"}
ARC_KEYS = {"radius", "angle", "degrees", "tangent", "normal"}
CURVE_KEYS = {"points", "tangents", "normals"}
JOINT_KEYS = {"kind", "a", "b", "at_a", "at_b"}
# the scene key of each parameter a geometry's check may name (out of the X–Y plane, curved too tightly
# for its section), by the geometry's key
GEOMETRY_PARAMS = {
    "curve": {"points": "curve.points", "tangents": "curve.tangents"},
    "arc": {"origin": "start", "tangent": "arc.tangent", "normal": "arc.normal", "radius": "arc.radius"},
    "direction": {"origin": "start"},
    "start": {"origin": "start"},
}


def geometry(d: dict, where: str) -> Geometry | None:
    """The geometry of a beam or member table (None: the default straight beam along X)."""
    given = [k for k in ("direction", "arc", "curve") if k in d]
    if len(given) > 1:
        raise SceneError(f"{where}.{given[1]}: give one of direction, arc, curve")
    start = d.get("start", (0.0, 0.0, 0.0))
    if "arc" in d:
        if "normal" in d:
            raise SceneError(f"{where}.normal: an arc takes its normal in the arc table")
        a = check_table(d["arc"], f"{where}.arc", ARC_KEYS, {"radius"})
        if ("angle" in a) == ("degrees" in a):
            raise SceneError(f"{where}.arc.angle: give the angle (radians) or degrees, one of them")
        angle: Any = a.get("angle")
        if "degrees" in a:
            deg = a["degrees"]
            if isinstance(deg, bool) or not isinstance(deg, (int, float)):
                raise SceneError(f"{where}.arc.degrees: must be a number, got {deg!r}")
            angle = math.radians(deg)
        try:
            return Arc(a["radius"], angle, start, a.get("tangent", (1.0, 0.0, 0.0)), a.get("normal", (0.0, 1.0, 0.0)))
        except ValueError as exc:
            if str(exc).startswith("origin:"):  # start is a key of the beam's table, not of the arc's
                raise under(where, exc, {"origin": "start"}) from None
            raise under(f"{where}.arc", exc, {"angle": "degrees" if "degrees" in a else "angle"}) from None
    if "curve" in d:
        c = check_table(d["curve"], f"{where}.curve", CURVE_KEYS, {"points"})
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", GeometryWarning)
                curve = Curve(_tuples(c["points"]), _tuples(c.get("tangents")), _tuples(c.get("normals")))
        except ValueError as exc:
            key = str(exc).partition(":")[0].split("[")[0]
            raise under(f"{where}.curve", exc, {str(exc).partition(":")[0]: key}) from None
        for w in caught:  # said at the scene's key
            warnings.warn(f"{where}.curve.{w.message}", w.category, stacklevel=2)
        return curve
    if not ({"start", "direction", "normal"} & set(d)):
        return None
    try:
        return Straight(start, d.get("direction", (1.0, 0.0, 0.0)), d.get("normal"))
    except ValueError as exc:
        raise under(where, exc, {"origin": "start"}) from None


def _tuples(value):
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def beam(data, where: str = "beam", defaults: dict | None = None) -> Beam:
    """The beam of a ``[beam]`` or ``[[member]]`` table; ``defaults`` fill the keys it omits (a member's
    element, height and width from the first member's; element and mesh of a model chosen to a tolerance)."""
    extra = {"name"} if where != "beam" else set()
    d = check_table(data, where, BEAM_KEYS | GEOMETRY_KEYS | extra)
    d = (defaults or {}) | d
    required = {"height", "width", "element", "elements"} | (set() if {"arc", "curve"} & set(d) else {"length"})
    for k in sorted(required):
        if k not in d:
            raise SceneError(f"{where}.{k}: missing")
    geom = geometry(d, where)
    key = next((k for k in ("arc", "curve", "direction", "start") if k in d), "start")
    try:
        length: Any = d.get("length")  # None: the geometry's length
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", GeometryWarning)
            made = Beam(d["element"], length, d["height"], d["width"], d["elements"], geom)
    except ValueError as exc:
        if str(exc).startswith("geometry:") and geom is not None:
            try:
                check_planar(geom)
                check_section(geom, d["height"], d["width"])
            except ValueError as inner:  # the geometry key at fault
                raise under(where, inner, GEOMETRY_PARAMS[key]) from None
        raise under(where, exc, {"n_elements": "elements", "geometry": key}) from None
    for w in caught:  # said at the scene's key
        param, _, rest = str(w.message).partition(":")
        warnings.warn(f"{where}.{GEOMETRY_PARAMS[key].get(param, param)}:{rest}", w.category, stacklevel=2)
    return made


def structure(members, joints) -> Structure:
    """The structure of ``[[member]]`` and ``[[joint]]`` tables."""
    if isinstance(members, dict):
        members = [members]
    if not isinstance(members, list) or not members:
        raise SceneError("member: must be an array of tables ([[member]])")
    built: list[Member] = []
    defaults: dict = {}
    for i, m in enumerate(members):
        where = f"member[{i}]"
        check_table(m, where, BEAM_KEYS | GEOMETRY_KEYS | {"name"}, {"name"})
        if i == 0:
            defaults = {k: m[k] for k in ("element", "height", "width") if k in m}
        elif "element" in m and m["element"] != defaults.get("element"):
            raise SceneError(f"{where}.element: a model has one element type ({defaults.get('element')!r})")
        b = beam(m, where, defaults=defaults)
        try:
            built.append(Member(m["name"], b))
        except ValueError as exc:
            raise under(where, exc, {}) from None
    if isinstance(joints, dict):
        joints = [joints]
    if not isinstance(joints, list):
        raise SceneError("joint: must be an array of tables ([[joint]])")
    made: list[Joint] = []
    for i, j in enumerate(joints):
        where = f"joint[{i}]"
        check_table(j, where, JOINT_KEYS, {"kind", "a", "b"})
        try:
            made.append(Joint(j["kind"], j["a"], j["b"], j.get("at_a", "end"), j.get("at_b", "start")))
        except ValueError as exc:
            raise under(where, exc, {}) from None
    names = [m.name for m in built]
    for k, n in enumerate(names):
        if names.index(n) != k:
            raise SceneError(f"member[{k}].name: two members are called {n!r}")
    result = Structure(tuple(built))
    for i in range(len(made)):  # joint by joint, so that an error names its joint
        try:
            result = Structure(tuple(built), tuple(made[: i + 1]))
            joint_map(result, DofMap(result))  # type: ignore[arg-type]  # a Structure numbers like a Beam
        except ValueError as exc:
            raise under(f"joint[{i}]", exc, {"joints": "kind"}) from None
    return result
