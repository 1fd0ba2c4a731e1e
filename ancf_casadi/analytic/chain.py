"""Planar structures made of rod segments in a chain, by shooting: frames with rigid corners, arches, supports
hinged or clamped at both ends, point loads (dead or follower) between segments.

Each segment is a :class:`~.rod.Rod` (straight, or a circular arc through its reference curvature
``(0, 0, k)``) integrated by the shooting graph of :mod:`.rod`; a rod is invariant under rigid motions, so a
segment that starts at ``r0`` with the frame ``R0``, the force ``n`` and the moment ``m`` (in space) ends at
``r0 + R0 r_l(L)`` with the frame ``R0 R_l(L)`` and the moment ``R0 m_l(L)``, where ``(r_l, R_l, m_l)`` solves the
rod clamped at the origin with the identity frame, the force ``R0^T n`` and the root moment ``R0^T m``.

Sign of the internal force (as in :mod:`.rod`): ``n(X)`` is the force the part beyond ``X`` exerts on the part
before it, so a point load ``F`` at a junction lowers ``n`` by ``F``; the moment is continuous everywhere, also
across a rigid corner (a junction whose reference tangent turns by ``angle``).  A follower load keeps its angle
to the section: ``F = R R_ref^T F_ref`` with ``R`` the current and ``R_ref`` the reference frame there.

Unknowns (scaled by the length ``Lc`` and the bending stiffness ``EIc`` of the chain) at the start: a hinge
gives the rotation of the first section and the force ``n`` (``n Lc^2 / EIc``); a clamp the moment
(``m Lc / EIc``) and the force.  Residuals at the end: the position (over ``Lc``) and, for a hinge, the moment
(``m Lc / EIc``), for a clamp the sine of the section's rotation.  The load factor ``lam`` multiplies every
junction load ``F_ref`` given in units of ``EIc / Lc^2``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ancf_casadi.analytic.rod import Rod, shooting_graphs


class Support(enum.Enum):
    HINGE = "hinge"
    CLAMP = "clamp"


@dataclass(frozen=True)
class Junction:
    """What happens between two segments: the reference tangent turns by ``angle`` (rad, a rigid corner) and a
    point load ``lam * load * EIc / Lc^2`` acts (dead, or follower when ``follower``).

    ``offset``: where the load acts, from the centreline, in the reference configuration (global axes, length
    units; e.g. ``(0, h / 2)`` the top surface of a horizontal member of depth h).  The offset is a material
    fibre of the section: it turns with it, so the load adds the moment ``d x F`` with ``d`` the turned offset."""

    angle: float = 0.0
    load: tuple[float, float] = (0.0, 0.0)
    follower: bool = False
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("load", "offset"):
            v = getattr(self, name)
            try:
                pair = tuple(float(c) for c in v)
            except (TypeError, ValueError):
                raise ValueError(f"{name}: needs two numbers, got {v!r}") from None
            if len(pair) != 2 or not all(math.isfinite(c) for c in pair):
                raise ValueError(f"{name}: needs two finite numbers, got {v!r}")
            object.__setattr__(self, name, pair)
        if not (isinstance(self.angle, (int, float)) and math.isfinite(self.angle)):
            raise ValueError(f"angle: must be a finite number, got {self.angle!r}")


@dataclass(frozen=True)
class PlanarChain:
    """Segments in a chain from ``start`` (reference tangent at ``start_angle`` rad from +X) to its end.

    ``steps`` RK4 steps in all, shared by the segments in proportion to their lengths."""

    segments: tuple[Rod, ...]
    junctions: tuple[Junction, ...]
    start_support: Support
    end_support: Support
    length_scale: float
    stiffness_scale: float
    start: tuple[float, float] = (0.0, 0.0)
    start_angle: float = 0.0
    steps: int = 2000

    def __post_init__(self) -> None:
        if not self.segments or not all(isinstance(s, Rod) for s in self.segments):
            raise ValueError("segments: needs at least one Rod")
        for s in self.segments:
            if s.curvature[0] != 0 or s.curvature[1] != 0:
                raise ValueError(f"segments: a planar chain needs curvatures (0, 0, k), got {s.curvature}")
        if len(self.junctions) != len(self.segments) - 1:
            raise ValueError(
                f"junctions: needs {len(self.segments) - 1} (one between segments), got {len(self.junctions)}"
            )
        for name in ("start_support", "end_support"):
            v = getattr(self, name)
            if not isinstance(v, Support):
                try:
                    object.__setattr__(self, name, Support(v))
                except ValueError:
                    raise ValueError(f"{name}: must be 'hinge' or 'clamp', got {v!r}") from None
        for name in ("length_scale", "stiffness_scale"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a positive number, got {v!r}")
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 8 * len(self.segments):
            raise ValueError(f"steps: must be an integer of at least 8 per segment, got {self.steps!r}")

    def segment_steps(self) -> list[int]:
        total = sum(s.length for s in self.segments)
        return [max(8, round(self.steps * s.length / total)) for s in self.segments]

    def reference(self) -> tuple[list[np.ndarray], list[float]]:
        """Reference position and tangent angle at the start of every segment and at the end (closed form:
        straight lines and circular arcs)."""
        r, th = np.array(self.start, dtype=float), float(self.start_angle)
        points, angles = [r.copy()], [th]
        for i, seg in enumerate(self.segments):
            k, length = seg.curvature[2], seg.length
            if k == 0:
                r = r + length * np.array([math.cos(th), math.sin(th)])
            else:
                r = (
                    r
                    + np.array([math.sin(th + k * length) - math.sin(th), math.cos(th) - math.cos(th + k * length)]) / k
                )
            th += k * length
            if i < len(self.junctions):
                th += self.junctions[i].angle
            points.append(r.copy())
            angles.append(th)
        return points, angles


def _rz(angle) -> ca.MX:
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _params(rod: Rod, force_local) -> ca.MX:
    return ca.vertcat(
        rod.length, rod.EA, rod.GA or 1.0, rod.GJ or 1.0, rod.EI_y or rod.EI_z, rod.EI_z, *rod.curvature, force_local
    )


@dataclass(frozen=True)
class ChainGraphs:
    """``residual(y) -> F`` (3) with ``y = (z, lam)`` the scaled unknowns and the load factor, and
    ``shape(y) -> positions (3, stations)``; ``junction_stations[i]`` indexes the station of junction i."""

    residual: ca.Function
    shape: ca.Function
    junction_stations: tuple[int, ...]


def chain_graphs(chain: PlanarChain) -> ChainGraphs:
    """Build the chain's shooting graphs (once per chain; the load factor is their input)."""
    if not isinstance(chain, PlanarChain):
        raise ValueError(f"chain: expected a PlanarChain, got {type(chain).__name__}")
    Lc, EIc = chain.length_scale, chain.stiffness_scale
    points, angles = chain.reference()
    y = ca.MX.sym("y", 4)
    lam = y[3]
    n = ca.vertcat(y[1], y[2], 0) * EIc / Lc**2
    if chain.start_support is Support.HINGE:
        R, m = _rz(chain.start_angle + y[0]), ca.MX.zeros(3)
    else:
        R, m = _rz(chain.start_angle), ca.vertcat(0, 0, y[0] * EIc / Lc)
    r: ca.MX = ca.MX(ca.DM([chain.start[0], chain.start[1], 0.0]))
    shapes: list[ca.MX] = [r]
    stations: list[int] = []
    count = 1
    theta_ref = chain.start_angle
    for i, (seg, steps) in enumerate(zip(chain.segments, chain.segment_steps(), strict=True)):
        path = shooting_graphs(seg.measure, seg.GA is not None, seg.GJ is not None, steps)[1]
        states = path(R.T @ m, _params(seg, R.T @ n))[0]
        shapes.append(ca.repmat(r, 1, steps) + R @ states[0:3, 1:])
        count += steps
        r = r + R @ states[0:3, -1]
        m = R @ states[12:15, -1]
        R = R @ ca.reshape(states[3:12, -1], 3, 3)
        theta_ref += seg.curvature[2] * seg.length
        if i < len(chain.junctions):
            jn = chain.junctions[i]
            stations.append(count - 1)
            force = lam * ca.vertcat(jn.load[0], jn.load[1], 0) * EIc / Lc**2
            if jn.follower:
                force = R @ _rz(-theta_ref) @ force
            n = n - force
            if jn.offset != (0.0, 0.0):
                arm = R @ _rz(-theta_ref) @ ca.DM([jn.offset[0], jn.offset[1], 0.0])
                m = m - ca.cross(arm, force)
            R = R @ _rz(jn.angle)
            theta_ref += jn.angle
    end = points[-1]
    res_pos = (r[0:2] - ca.DM(end)) / Lc
    if chain.end_support is Support.HINGE:
        last = m[2] * Lc / EIc
    else:
        last = math.cos(angles[-1]) * R[1, 0] - math.sin(angles[-1]) * R[0, 0]
    residual = ca.Function("chain_residual", [y], [ca.vertcat(res_pos, last)])
    shape = ca.Function("chain_shape", [y], [ca.horzcat(*shapes)])
    return ChainGraphs(residual=residual, shape=shape, junction_stations=tuple(stations))
