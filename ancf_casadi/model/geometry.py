"""Reference geometry of a beam: the centreline and the section frame of the unstressed beam.

A geometry gives, at the reference arclength ``s``, a :class:`Station`: the position ``r0``, the unit
tangent ``t`` (= dr0/ds), the curvature vector ``k = dt/ds`` and the section directions ``d2``, ``d3``
(``(t, d2, d3)`` right-handed and orthonormal).  The beam's material point (s, Y, Z) sits at
``r0(s) + Y d2(s) + Z d3(s)`` in the reference, which fixes every element's nodal reference coordinates
(``r``, ``r_X = t``, ``r_Y = d2``, ``r_Z = d3``, ``r_XX = k``, second section gradients 0).

* :class:`Straight` — ``Straight(origin, direction)``; the default ``Straight()`` (origin 0, along X)
  gives the kernels no reference data: they are the element's plain kernels, bit for bit.
* :class:`Arc` — ``Arc(radius, angle, origin, tangent, normal)``: a circular arc of ``angle`` radians that
  starts at ``origin`` tangent to ``tangent`` and curves towards ``normal`` (planar or in space; its
  length is ``radius * angle``).  ``d2`` is the in-plane normal (towards the centre), ``d3 = tangent x
  normal`` the binormal.
* :class:`Curve` — ``Curve(points, tangents)``: nodes and tangents given (the mesh nodes are the points;
  the curvature at a node is that of the cubic Hermite interpolant).

A planar element uses the x and y components and the frame ``d2 = e_z x t``; its geometry must lie in the
X–Y plane.  All vectors are given with 2 or 3 components (z = 0 for 2).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ancf_casadi.model.reference_checks import (
    CHORD_TURN_LIMIT_DEG,
    GeometryWarning,
    check_spacing,
    check_turns,
)


class Station(NamedTuple):
    """The reference at one arclength: position, unit tangent, curvature vector dt/ds, section d2, d3."""

    position: np.ndarray
    tangent: np.ndarray
    curvature: np.ndarray
    d2: np.ndarray
    d3: np.ndarray


def vector3(name: str, value) -> np.ndarray:
    """A finite vector of 2 or 3 numbers as 3 floats (a ValueError naming ``name`` otherwise)."""
    if isinstance(value, (str, bytes, bool)):
        raise ValueError(f"{name}: must be a vector of 2 or 3 numbers, got {value!r}")
    try:
        v = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a vector of 2 or 3 numbers, got {value!r}") from None
    if v.size not in (2, 3):
        raise ValueError(f"{name}: must have 2 or 3 components, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return np.concatenate([v, np.zeros(3 - v.size)])


def _unit(name: str, value) -> np.ndarray:
    v = vector3(name, value)
    n = float(np.linalg.norm(v))
    if n < 1e-300:
        raise ValueError(f"{name}: must not be the zero vector")
    return v / n


def positive(name: str, value) -> float:
    """``value`` as a positive finite float; a ValueError naming ``name`` otherwise."""
    if isinstance(value, (bool, str, bytes)):
        raise ValueError(f"{name}: must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: must be a positive finite number, got {value!r}")
    return v


def default_normal(t: np.ndarray) -> np.ndarray:
    """The section direction d2 of a straight beam along ``t``: ``e_z x t`` normalised (e_y for t = e_x),
    e_y if ``t`` is along Z."""
    a = np.cross([0.0, 0.0, 1.0], t)
    n = float(np.linalg.norm(a))
    return a / n if n > 1e-12 else np.array([0.0, 1.0, 0.0])


def _normal_to(name: str, t: np.ndarray, value) -> np.ndarray:
    """``value`` made normal to the unit ``t`` (Gram–Schmidt), a ValueError naming ``name`` if parallel."""
    n = vector3(name, value)
    a = n - np.dot(n, t) * t
    norm = float(np.linalg.norm(a))
    if norm < 1e-9 * max(1.0, float(np.linalg.norm(n))):
        raise ValueError(f"{name}: must not be parallel to the tangent {t.tolist()}")
    return a / norm


@dataclass(frozen=True)
class Straight:
    """A straight centreline from ``origin`` along ``direction``; ``normal`` (default
    :func:`default_normal`) is the section direction d2.  Its length is the beam's."""

    origin: tuple[float, ...] = (0.0, 0.0, 0.0)
    direction: tuple[float, ...] = (1.0, 0.0, 0.0)
    normal: tuple[float, ...] | None = None
    length = None

    def __post_init__(self) -> None:
        t = _unit("direction", self.direction)
        n = default_normal(t) if self.normal is None else _normal_to("normal", t, self.normal)
        object.__setattr__(self, "origin", tuple(vector3("origin", self.origin)))
        object.__setattr__(self, "direction", tuple(t))
        object.__setattr__(self, "normal", tuple(n))

    @property
    def is_default(self) -> bool:
        """Whether this is the beam along X from the origin (the kernels need no reference data)."""
        return self.origin == (0.0, 0.0, 0.0) and self.direction == (1.0, 0.0, 0.0) and self.normal == (0.0, 1.0, 0.0)

    @property
    def curved(self) -> bool:
        return False

    def station(self, s: float) -> Station:
        t, n = np.array(self.direction), np.array(self.normal)
        return Station(np.array(self.origin) + s * t, t, np.zeros(3), n, np.cross(t, n))


@dataclass(frozen=True)
class Arc:
    """A circular arc of ``radius`` and ``angle`` (radians, in (0, 2 pi]) from ``origin``, tangent to
    ``tangent`` there and curving towards ``normal`` (made normal to the tangent).  Length ``radius * angle``."""

    radius: float
    angle: float
    origin: tuple[float, ...] = (0.0, 0.0, 0.0)
    tangent: tuple[float, ...] = (1.0, 0.0, 0.0)
    normal: tuple[float, ...] = (0.0, 1.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", positive("radius", self.radius))
        angle = positive("angle", self.angle)
        if angle > 2 * math.pi * (1 + 1e-12):
            raise ValueError(f"angle: an arc turns by at most 2 pi (radians), got {angle}")
        object.__setattr__(self, "angle", angle)
        t = _unit("tangent", self.tangent)
        object.__setattr__(self, "origin", tuple(vector3("origin", self.origin)))
        object.__setattr__(self, "tangent", tuple(t))
        object.__setattr__(self, "normal", tuple(_normal_to("normal", t, self.normal)))

    @property
    def length(self) -> float:
        return self.radius * self.angle

    @property
    def curved(self) -> bool:
        return True

    def station(self, s: float) -> Station:
        t0, n0, R = np.array(self.tangent), np.array(self.normal), self.radius
        phi = s / R
        c, sn = math.cos(phi), math.sin(phi)
        t = c * t0 + sn * n0
        n = -sn * t0 + c * n0
        pos = np.array(self.origin) + R * sn * t0 + R * (1 - c) * n0
        return Station(pos, t, n / R, n, np.cross(t0, n0))


def _transport(d: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``d`` turned by the smallest rotation that takes the unit ``a`` to the unit ``b`` (Rodrigues)."""
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-15:
        return d.copy()
    k = axis / s
    return d * c + np.cross(k, d) * s + k * np.dot(k, d) * (1 - c)


@dataclass(frozen=True)
class Curve:
    """A centreline through ``points`` (the mesh nodes, n_elements = len(points) - 1) with unit
    ``tangents`` there (default: the direction of the neighbouring chords).  ``normals`` gives d2 at each
    point (default: :func:`default_normal` at the first, carried along by the smallest rotations).  The
    length is the sum of the chords and the nodes count as equally spaced in arclength, so the points are
    checked (:mod:`ancf_casadi.model.reference_checks`): a spacing far from uniform is refused, a milder one
    warns; a tangent that turns back against the chord of its segment (a fold) is refused, one far from
    it warns."""

    points: tuple = field(repr=False)
    tangents: tuple | None = field(default=None, repr=False)
    normals: tuple | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.points, (str, bytes, dict)):
            raise ValueError(f"points: must be a list of at least 2 points, got {self.points!r}")
        try:
            n = len(self.points)
        except TypeError:
            raise ValueError(f"points: must be a list of at least 2 points, got {self.points!r}") from None
        if n < 2:
            raise ValueError(f"points: a curve needs at least 2 points, got {n}")
        P = np.array([vector3(f"points[{i}]", p) for i, p in enumerate(self.points)])
        chords = np.diff(P, axis=0)
        lengths = np.linalg.norm(chords, axis=1)
        if np.any(lengths < 1e-300):
            k = int(np.argmin(lengths))
            raise ValueError(f"points: points {k} and {k + 1} coincide")
        check_spacing(lengths)
        if self.tangents is None:
            T = np.empty_like(P)
            T[0], T[-1] = chords[0], chords[-1]
            T[1:-1] = (
                chords[:-1] / np.linalg.norm(chords[:-1], axis=1)[:, None]
                + chords[1:] / np.linalg.norm(chords[1:], axis=1)[:, None]
            )
            u = chords / lengths[:, None]
            for i in range(1, n - 1):
                turn = math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(u[i - 1], u[i]))))))
                if turn >= CHORD_TURN_LIMIT_DEG:
                    raise ValueError(f"points: the curve turns back at point {i} (its chords {turn:.3g} degrees apart)")
        else:
            T = np.array([vector3(f"tangents[{i}]", t) for i, t in enumerate(_per_point("tangents", self.tangents, n))])
        T = np.array([_unit(f"tangents[{i}]", t) for i, t in enumerate(T)])
        check_turns(chords / lengths[:, None], T, "tangents" if self.tangents is not None else "points")
        if self.normals is None:
            D2 = [default_normal(T[0])]
            for i in range(1, n):
                d = _transport(D2[-1], T[i - 1], T[i])
                D2.append(_normal_to("normals", T[i], d))
        else:
            D2 = [_normal_to(f"normals[{i}]", T[i], d) for i, d in enumerate(_per_point("normals", self.normals, n))]
        object.__setattr__(self, "points", tuple(map(tuple, P)))
        object.__setattr__(self, "tangents", tuple(map(tuple, T)))
        object.__setattr__(self, "normals", tuple(map(tuple, D2)))

    @property
    def n_elements(self) -> int:
        return len(self.points) - 1

    @property
    def length(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(np.array(self.points), axis=0), axis=1)))

    @property
    def curved(self) -> bool:
        return True

    def _curvatures(self) -> np.ndarray:
        """d^2 r / ds^2 at each node: of the cubic Hermite segments, averaged at interior nodes."""
        P, T = np.array(self.points), np.array(self.tangents)
        L = self.length / self.n_elements
        K = np.zeros_like(P)
        count = np.zeros(len(P))
        for k in range(self.n_elements):
            d = P[k + 1] - P[k]
            K[k] += (6 * d - 4 * L * T[k] - 2 * L * T[k + 1]) / L**2
            K[k + 1] += (-6 * d + 2 * L * T[k] + 4 * L * T[k + 1]) / L**2
            count[k] += 1
            count[k + 1] += 1
        return K / count[:, None]

    def station(self, s: float) -> Station:
        """The station at a node (s a multiple of length / n_elements); between nodes a ValueError."""
        L = self.length / self.n_elements
        k = round(s / L)
        if abs(s / L - k) > 1e-9 or not 0 <= k <= self.n_elements:
            raise ValueError(f"at: a Curve is known at its points only (s multiple of {L:g}), got s = {s}")
        assert self.tangents is not None and self.normals is not None  # filled in __post_init__
        t, d2 = np.array(self.tangents[k]), np.array(self.normals[k])
        return Station(np.array(self.points[k]), t, self._curvatures()[k], d2, np.cross(t, d2))


def _per_point(name: str, value, n: int) -> list:
    """``value`` as a list of one vector per point (a ValueError naming ``name`` otherwise)."""
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__len__"):
        raise ValueError(f"{name}: must be a list of one vector per point ({n}), got {value!r}")
    if len(value) != n:
        raise ValueError(f"{name}: needs one per point ({n}), got {len(value)}")
    return list(value)


def check_planar(g: Straight | Arc | Curve) -> None:
    """A ValueError naming the parameter (``origin``, ``direction``, ``tangent``, ``normal``, ``points``,
    ``tangents``) whose value takes the reference out of the X–Y plane (a planar element needs it there)."""
    tail = "a planar element needs a reference in the X–Y plane (z = 0)"
    if isinstance(g, Curve):
        vectors = {"points": g.points, "tangents": g.tangents or ()}
    elif isinstance(g, Arc):
        vectors = {"origin": (g.origin,), "tangent": (g.tangent,), "normal": (g.normal,)}
    else:
        vectors = {"origin": (g.origin,), "direction": (g.direction,)}
    for name, values in vectors.items():
        for i, v in enumerate(values):
            if abs(v[2]) > 1e-12 * max(1.0, max(abs(x) for x in v)):
                at = f"[{i}]" if len(values) > 1 else ""
                raise ValueError(f"{name}: {name}{at} has z = {v[2]:g}; {tail}")


# The inner fibre of a curved beam at distance y from the centreline has the length (1 - y k) per unit
# centreline: at y k = 1 it vanishes (the reference map is singular there), beyond it the section
# folds.  Refused from SECTION_LIMIT, warned beyond SECTION_WARN (the inner fibre half the centreline's).
SECTION_LIMIT = 1.0
SECTION_WARN = 0.5


def check_section(g: Straight | Arc | Curve, height: float, width: float) -> None:
    """Refuse (a ValueError naming ``radius`` or ``points``) a reference curved so tightly that the section
    overlaps itself, ``(h/2 |k.d2| + w/2 |k.d3|) >= 1`` at a node; warn beyond :data:`SECTION_WARN`."""
    if isinstance(g, Straight):
        return
    if isinstance(g, Arc):
        worst, key, where = 0.5 * height / g.radius, "radius", f"an arc of radius {g.radius:g} m"
    else:
        assert g.normals is not None and g.tangents is not None  # filled in __post_init__
        K = g._curvatures()
        D2, D3 = np.array(g.normals), np.cross(np.array(g.tangents), np.array(g.normals))
        reach = 0.5 * height * np.abs(np.sum(K * D2, axis=1)) + 0.5 * width * np.abs(np.sum(K * D3, axis=1))
        i = int(np.argmax(reach))
        worst, key, where = float(reach[i]), "points", f"the curve at point {i}"
    what = (
        f"{where} with a section of {height:g} x {width:g} m: its inner fibre is {1 - worst:.3g} times as "
        "long as the centreline"
    )
    if worst >= SECTION_LIMIT:
        raise ValueError(f"{key}: {what} (the section overlaps itself); curve it less or take a thinner section")
    if worst > SECTION_WARN:
        warnings.warn(f"{key}: {what}; a very thick curved beam", GeometryWarning, stacklevel=4)


Geometry = Straight | Arc | Curve


def check_geometry(value) -> Geometry:
    if not isinstance(value, (Straight, Arc, Curve)):
        raise ValueError(f"geometry: expected Straight, Arc or Curve, got {type(value).__name__}")
    return value


def planar_station(st: Station) -> Station:
    """The station of a planar beam: the X–Y components, d2 = e_z x t (a ValueError naming ``geometry``
    if the reference leaves the plane)."""
    if abs(st.position[2]) > 1e-12 * max(1.0, float(np.abs(st.position).max())) or abs(st.tangent[2]) > 1e-12:
        raise ValueError("geometry: a planar element needs a reference in the X–Y plane (z = 0)")
    if abs(st.curvature[2]) > 1e-12 * max(1.0, float(np.abs(st.curvature).max())):
        raise ValueError("geometry: a planar element needs a reference in the X–Y plane (z = 0)")
    t = st.tangent
    return Station(st.position, t, st.curvature, np.array([-t[1], t[0], 0.0]), np.array([0.0, 0.0, 1.0]))


def reference_value(
    st: Station, derivative: tuple[int, int, int], at: tuple[float, float], height: float, width: float
):
    """The value (3 floats) of the nodal coordinate d^(a+b+c) r / dX^a dY^b dZ^c at the section point
    ``at`` (fractions of height and width) of the station ``st``."""
    a, b, c = derivative
    y, z = at[0] * height, at[1] * width
    if b == 0 and c == 0:
        if a == 0:
            return st.position + y * st.d2 + z * st.d3
        if a == 1 and y == 0 and z == 0:
            return st.tangent
        if a == 2 and y == 0 and z == 0:
            return st.curvature
    elif a == 0 and b + c == 1:
        return st.d2 if b else st.d3
    elif a == 0:
        return np.zeros(3)
    raise ValueError(f"geometry: no reference value for the coordinate with derivatives {derivative}")
