"""Exact rod references by shooting: planar and spatial, extensible, optionally shear-deformable.

Independent of the ANCF code (numpy and casadi only).  The rod of reference length L is clamped at the
origin with its section frame ``(d1, d2, d3) = (e_x, e_y, e_z)`` and loaded at the free end by a dead force
``P`` and a dead moment ``M``.  With ``X`` the reference arc length, position ``r(X)``, frame ``R(X)`` and the
stress resultants ``n`` (force) and ``m`` (moment) in space:

    n' = 0  (so n = P),      m' + r' x n = 0,      r' = R Gamma,      R' = R [K]_x

with the material strains ``Gamma = R^T r'`` and ``K`` (the rotation of the frame per reference length)
given by the constitutive law of :class:`Rod`:

* ``measure = "reissner"`` — the extensible Reissner (Simo–Reissner) rod: ``R^T n = C_n (Gamma - e1)``,
  ``R^T m = C_m (K - K0)``, ``C_n = diag(EA, GA, GA)``, ``C_m = diag(GJ, EI_y, EI_z)``; with ``GA = None``
  it is shear-rigid (Kirchhoff: ``Gamma = (1 + n1 / EA) e1``), with ``GJ = None`` torsion-rigid.  Axial force
  ``EA (|r'| - 1)``, moment ``EI`` times the curvature per reference length.
* ``measure = "green"`` — the *Green rod*, the limit of the ANCF cables under the Green measure: shear-rigid,
  stored energy ``EA eps^2 / 2 + sum_i C_i (K_i - K0_i)^2 / (2 lambda^2)`` per reference length with
  ``lambda = |r'|``, ``eps = (lambda^2 - 1) / 2`` (the curvature per deformed length is ``K / lambda``).  Then
  ``R^T m = C_m (K - K0) / lambda^2`` and the axial force ``n1 = lambda (EA eps - sum_i m_i^2 / C_i)``, a cubic
  in lambda solved by Newton at every evaluation.

The reference centreline is the solution at zero load: straight for ``K0 = 0``; a constant reference
curvature ``K0`` (material components) makes it a circular arc or helix, e.g. ``K0 = (0, 0, 1 / R)`` an arc of
radius R in the X–Y plane turning towards +Y (:meth:`Rod.arc`).

Numerics: the initial value problem is integrated by the classical fourth-order Runge–Kutta scheme with
``steps`` equal steps (error O(h^4); the frame is integrated as a matrix, its drift from orthonormality is
of the same order); the unknown root moment ``m(0)`` is found by Newton on ``m(L) = M`` with the exact Jacobian (casadi
AD through the integrator), and the load is applied in increments when a full Newton fails.  One casadi
graph per (measure, shear, torsion, steps), with the rod's stiffnesses, curvature, length and loads as
symbolic inputs.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from ancf_casadi.model.geometry import positive

# parameter vector p: [L, EA, GA, GJ, EI_y, EI_z, K0 (3), P (3)]
_NP = 12


class RodMeasure(enum.Enum):
    REISSNER = "reissner"
    GREEN = "green"


def _positive_or_none(name: str, value) -> float | None:
    return None if value is None else positive(name, value)


@dataclass(frozen=True)
class Rod:
    """A uniform rod: stiffnesses, strain measure and reference curvature (see the module documentation).

    Args:
        length: reference length L.
        EA: axial stiffness.
        EI_z: bending stiffness in the X–Y plane (about d3).
        EI_y: bending stiffness in the X–Z plane (about d2); ``None``: equal to ``EI_z``.
        GA: shear stiffness (both directions); ``None``: shear-rigid (Kirchhoff).
        GJ: torsional stiffness; ``None``: torsion-rigid.
        measure: ``"reissner"`` or ``"green"`` (the Green rod is shear-rigid).
        curvature: reference curvature ``K0 = (K1, K2, K3)`` in the material frame, per reference length.
    """

    length: float
    EA: float
    EI_z: float
    EI_y: float | None = None
    GA: float | None = None
    GJ: float | None = None
    measure: RodMeasure = RodMeasure.REISSNER
    curvature: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("length", "EA", "EI_z"):
            if _positive_or_none(name, getattr(self, name)) is None:
                raise ValueError(f"{name}: must be a positive finite number, got None")
        for name in ("EI_y", "GA", "GJ"):
            _positive_or_none(name, getattr(self, name))
        if not isinstance(self.measure, RodMeasure):
            try:
                object.__setattr__(self, "measure", RodMeasure(self.measure))
            except ValueError:
                raise ValueError(f"measure: unknown rod measure {self.measure!r}; known: reissner, green") from None
        if self.measure is RodMeasure.GREEN and self.GA is not None:
            raise ValueError("GA: the Green rod is shear-rigid; leave GA = None")
        k0 = np.asarray(self.curvature, dtype=float).ravel()
        if k0.size != 3 or not np.all(np.isfinite(k0)):
            raise ValueError(f"curvature: needs three finite material components, got {self.curvature!r}")
        object.__setattr__(self, "curvature", tuple(float(k) for k in k0))

    @classmethod
    def arc(cls, radius: float, angle: float, **stiffness) -> Rod:
        """A circular arc of ``radius`` over ``angle`` (rad) in the X–Y plane, tangent to +X at the root and
        turning towards +Y (towards -Y for a negative radius)."""
        r = float(radius)
        if not math.isfinite(r) or r == 0:
            raise ValueError(f"radius: must be a finite non-zero number, got {radius!r}")
        a = _positive_or_none("angle", angle)
        if a is None:
            raise ValueError("angle: must be a positive finite number, got None")
        return cls(length=abs(r) * a, curvature=(0.0, 0.0, 1.0 / r), **stiffness)

    def _params(self, force: np.ndarray) -> np.ndarray:
        """The graph's parameter vector ``[L, EA, GA, GJ, EI_y, EI_z, K0, P]`` (1 stands for a rigid GA or
        GJ: the graph of a rigid rod does not read it)."""
        big = 1.0
        return np.array(
            [
                self.length,
                self.EA,
                self.GA or big,
                self.GJ or big,
                self.EI_y or self.EI_z,
                self.EI_z,
                *self.curvature,
                *force,
            ]
        )


@dataclass(frozen=True)
class RodSolution:
    """The rod's configuration at ``steps + 1`` stations ``X``: positions (n, 3), frames (n, 3, 3) with the
    columns d1, d2, d3, moments in space (n, 3), material strains Gamma = R^T r' and curvatures K (n, 3);
    force P in space."""

    rod: Rod
    X: np.ndarray
    positions: np.ndarray
    frames: np.ndarray
    moments: np.ndarray
    strains: np.ndarray
    curvatures: np.ndarray
    force: np.ndarray
    iterations: int

    @property
    def tip(self) -> np.ndarray:
        """Tip position."""
        return self.positions[-1]

    @property
    def tip_displacement(self) -> np.ndarray:
        """Tip position minus its reference position."""
        return self.positions[-1] - reference_centreline(self.rod, 1)[-1]

    @property
    def tip_rotation(self) -> float:
        """Planar tip rotation (rad): angle of the tip tangent d1 in the X–Y plane, from +X."""
        d1 = self.frames[-1][:, 0]
        return math.atan2(d1[1], d1[0])

    @property
    def tip_stretch(self) -> float:
        """|r'| at the tip."""
        return float(np.linalg.norm(self.strains[-1]))


def _skew(k):
    return ca.vertcat(
        ca.horzcat(0, -k[2], k[1]),
        ca.horzcat(k[2], 0, -k[0]),
        ca.horzcat(-k[1], k[0], 0),
    )


def _strains(measure: RodMeasure, shear: bool, torsion: bool, n_m, m_m, p):
    """(Gamma, K) from the material force and moment."""
    EA, GA, GJ, EIy, EIz = p[1], p[2], p[3], p[4], p[5]
    k0 = p[6:9]
    mk = ca.vertcat(m_m[0] / GJ if torsion else 0, m_m[1] / EIy, m_m[2] / EIz)
    if measure is RodMeasure.REISSNER:
        gamma = ca.vertcat(1 + n_m[0] / EA, n_m[1] / GA if shear else 0, n_m[2] / GA if shear else 0)
        return gamma, k0 + mk
    # Green rod: n1 = lam (EA (lam^2 - 1) / 2 - s), s = sum m_i^2 / C_i
    s = m_m[1] ** 2 / EIy + m_m[2] ** 2 / EIz + (m_m[0] ** 2 / GJ if torsion else 0)
    lam = 1 + n_m[0] / EA  # Newton from the linear estimate: quadratic, 12 iterations reach round-off
    for _ in range(12):
        f = lam * (EA * (lam**2 - 1) / 2 - s) - n_m[0]
        lam = lam - f / (EA * (3 * lam**2 - 1) / 2 - s)
    return ca.vertcat(lam, 0, 0), k0 + lam**2 * mk


@cache
def shooting_graphs(measure: RodMeasure, shear: bool, torsion: bool, steps: int) -> tuple[ca.Function, ca.Function]:
    """The shooting graphs of a clamped rod, integrated from the root by ``steps`` RK4 steps (built once per
    argument tuple).

    ``shear`` and ``torsion`` say whether the rod has a finite GA and GJ.  Both graphs take the root moment
    ``m0`` (3, in the root frame) and the parameter vector ``p = [L, EA, GA, GJ, EI_y, EI_z, K0 (3), P (3)]``
    (``P`` the dead tip force in the root frame; any value stands for a rigid GA or GJ, which is not read).

    Returns:
        ``shoot(m0, p, M) -> (res, d res / d m0)``: the tip moment's mismatch with ``M`` and its Jacobian;
        ``path(m0, p) -> (states, strains)``: the states ``[r (3), R (9, column-major), m (3)]`` at the
        ``steps + 1`` stations (15, steps + 1), and the material strains ``[Gamma (3), K (3)]`` there (6, steps + 1).
    """
    y = ca.SX.sym("y", 15)  # r (3), R (9, column-major), m (3)
    p = ca.SX.sym("p", _NP)
    force = p[9:12]

    def rhs(state):
        R = ca.reshape(state[3:12], 3, 3)
        m = state[12:15]
        gamma, k = _strains(measure, shear, torsion, R.T @ force, R.T @ m, p)
        dr = R @ gamma
        return ca.vertcat(dr, ca.vec(R @ _skew(k)), -ca.cross(dr, force))

    h = p[0] / steps
    k1 = rhs(y)
    k2 = rhs(y + h / 2 * k1)
    k3 = rhs(y + h / 2 * k2)
    k4 = rhs(y + h * k3)
    step = ca.Function("rk4", [y, p], [y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    run = step.mapaccum("rod", steps)
    m0 = ca.MX.sym("m0", 3)
    pp = ca.MX.sym("p", _NP)
    moment = ca.MX.sym("M", 3)
    y0 = ca.vertcat(ca.DM.zeros(3), ca.vec(ca.DM.eye(3)), m0)
    traj = run(y0, ca.repmat(pp, 1, steps))
    res = traj[12:15, -1] - moment
    shoot = ca.Function("shoot", [m0, pp, moment], [res, ca.jacobian(res, m0)])
    states = ca.horzcat(y0, traj)
    ys = ca.SX.sym("y", 15)
    R = ca.reshape(ys[3:12], 3, 3)
    gamma, k = _strains(measure, shear, torsion, R.T @ force, R.T @ ys[12:15], p)
    strains = ca.Function("strains", [ys, p], [ca.vertcat(gamma, k)]).map(steps + 1)
    path = ca.Function("path", [m0, pp], [states, strains(states, ca.repmat(pp, 1, steps + 1))])
    return shoot, path


def _vector3(name: str, value, planar_scalar: bool) -> np.ndarray:
    v = np.asarray(value, dtype=float).ravel()
    if planar_scalar and v.size == 1:  # a planar moment M_z
        v = np.array([0.0, 0.0, v[0]])
    elif v.size == 2:  # a planar force (F_x, F_y)
        v = np.array([v[0], v[1], 0.0])
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: needs 2 (planar) or 3 finite components, got {value!r}")
    return v


def solve_rod(rod: Rod, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), steps: int = 1000) -> RodSolution:
    """The clamped rod under the dead tip ``force`` (2 or 3 components) and ``moment`` (M_z or 3
    components), by shooting on the root moment (see the module documentation).

    Raises ValueError for bad input and RuntimeError if Newton fails even with small load increments.
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"rod: expected a Rod, got {type(rod).__name__}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps: must be a positive integer, got {steps!r}")
    P = _vector3("force", force, planar_scalar=False)
    M = _vector3("moment", moment, planar_scalar=True)
    shoot, path = shooting_graphs(rod.measure, rod.GA is not None, rod.GJ is not None, steps)
    scale = max(float(np.linalg.norm(M)) + float(np.linalg.norm(P)) * rod.length, rod.EI_z / rod.length)
    # initial guess: the root moment of the straight (reference) rod under the full load
    tip_ref = reference_centreline(rod, 1)[-1]

    def newton(m0, factor):
        p = rod._params(factor * P)
        for it in range(40):
            r, J = shoot(m0, p, factor * M)
            r = np.asarray(r).ravel()
            if np.max(np.abs(r)) <= 1e-13 * scale:
                return m0, it
            dm = np.linalg.solve(np.asarray(J), -r)
            m0 = m0 + dm
            if not np.all(np.isfinite(m0)) or np.max(np.abs(dm)) > 1e3 * scale:
                return None, it
            if np.max(np.abs(dm)) <= 1e-14 * scale:  # the residual is at its round-off floor
                return m0, it + 1
        return None, it

    m0 = np.zeros(3)
    factor, inc, total = 0.0, 1.0, 0
    while factor < 1.0:
        target = min(1.0, factor + inc)
        guess = m0 * (target / factor) if factor > 0 else target * (M + np.cross(tip_ref, P))
        sol, it = newton(guess, target)
        total += it
        if sol is None:
            inc /= 2
            if inc < 1e-4:
                raise RuntimeError("rod: shooting Newton failed to converge even with load increments of 1e-4")
            continue
        m0, factor = sol, target
        inc = min(2 * inc, 1.0)
    traj, strains = (np.asarray(v) for v in path(m0, rod._params(P)))
    frames = traj[3:12].T.reshape(-1, 3, 3).transpose(0, 2, 1)
    return RodSolution(
        rod=rod,
        X=np.linspace(0.0, rod.length, steps + 1),
        positions=traj[0:3].T.copy(),
        frames=frames,
        moments=traj[12:15].T.copy(),
        strains=strains[0:3].T.copy(),
        curvatures=strains[3:6].T.copy(),
        force=P,
        iterations=total,
    )


def reference_centreline(rod: Rod, n: int) -> np.ndarray:
    """The unloaded centreline at ``n + 1`` equal stations (n, 3): straight, or the arc / helix of constant
    reference curvature (closed form)."""
    X = np.linspace(0.0, rod.length, n + 1)
    k = np.array(rod.curvature)
    kn = float(np.linalg.norm(k))
    if kn == 0:
        return np.column_stack([X, np.zeros_like(X), np.zeros_like(X)])
    # R(X) = exp(X [k]_x) (constant material curvature); r = int_0^X R e1
    a = k / kn
    out = np.zeros((X.size, 3))
    e1 = np.array([1.0, 0.0, 0.0])
    par = a * a[0]  # component of e1 along the axis
    perp = e1 - par
    cr = np.cross(a, e1)
    for i, s in enumerate(X):
        t = kn * s
        out[i] = par * s + (perp * math.sin(t) + cr * (1 - math.cos(t))) / kn
    return out
