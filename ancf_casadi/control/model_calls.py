"""The one place where the control package calls a model's Functions, and the load parametrisation.

Everything in :mod:`ancf_casadi.control` reaches the model through :class:`ModelCalls`: the static
residual and tangent as expressions of symbolic ``(x, lam, mat)`` plus a column of external generalised
forces, an observation operator for displacements of centreline points, and a Newton forward solve whose
material and loads are inputs (one Function per problem, reused for every solve).

Controlled loads are a :class:`ForceBasis`: unit dead point forces, so that the generalised force of the
controls ``u`` is ``B u`` over the free coordinates.  When the model's Functions take named parameters
``p``, this is the single spot to switch to them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ancf_casadi.assembly.functions import point_matrix
from ancf_casadi.diagnostics.scaling import scaled_norm, scaling
from ancf_casadi.model.loads import PointForce

AXES = "xyz"


def _model_call(model, fn: ca.Function, x, lam, mat):
    """Call a static model Function ``(x, lam, mat, t, p)`` at t = 0 with the model's default parameters."""
    return fn(x, lam, mat, 0.0, ca.DM(np.asarray(model.p_default, dtype=float)))


@dataclass(frozen=True)
class ForceBasis:
    """Dead point forces per unit control: ``matrix[:, i]`` is the generalised force (free coordinates)
    of a unit force along axis ``axes[i]`` at the centreline point ``at[i]``."""

    at: tuple[float, ...]
    axes: tuple[int, ...]
    matrix: np.ndarray
    dim: int
    member: str | None = None  # the structure's member whose centreline coordinates ``at`` are

    @property
    def n(self) -> int:
        return len(self.at)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f"F{AXES[a]}@{x:g}" for x, a in zip(self.at, self.axes, strict=True))

    def loads(self, u) -> list[PointForce]:
        """The point forces (N) of controls ``u``, one per loaded point, for a forward model."""
        u = np.asarray(u, dtype=float).ravel()
        per_point: dict[float, np.ndarray] = {}
        for x, a, ui in zip(self.at, self.axes, u, strict=True):
            per_point.setdefault(x, np.zeros(3))[a] += ui
        return [PointForce(x, tuple(v[: self.dim]), member=self.member) for x, v in per_point.items()]


def _axes(name: str, axes, dim: int) -> tuple[int, ...]:
    """The axes ``axes`` (None: all of the beam's ``dim``) as a tuple of integers in 0..dim-1."""
    if axes is None:
        return tuple(range(dim))
    if isinstance(axes, (str, bytes)) or not isinstance(axes, (Sequence, np.ndarray)):
        raise ValueError(f"{name}: a sequence of axes, got {axes!r}")
    if not all(isinstance(a, (int, np.integer)) and not isinstance(a, bool) for a in axes):
        raise ValueError(f"{name}: axes are integers, got {tuple(axes)!r}")
    if not axes or any(a < 0 or a >= dim for a in axes):
        raise ValueError(f"{name}: components must lie in 0..{dim - 1}, got {tuple(axes)}")
    return tuple(int(a) for a in axes)


def point_forces(
    model, at: Sequence[float], axes: Sequence[int] | None = None, member: str | None = None
) -> ForceBasis:
    """Controls for force components at the centreline points ``at`` (of the structure's ``member``): every
    axis of the beam's dimension at every point (``axes=None``), or the listed axes at every point."""
    dim = model.beam.dim
    if isinstance(at, (str, bytes)) or not isinstance(at, (Sequence, np.ndarray)):
        raise ValueError(f"at: a sequence of centreline coordinates, got {at!r}")
    if not all(isinstance(a, (int, float, np.integer, np.floating)) and not isinstance(a, bool) for a in at):
        raise ValueError(f"at: centreline coordinates are numbers, got {tuple(at)!r}")
    model.dofs.member(member)  # a ValueError naming 'member' for a structure without one, or an unknown one
    at = tuple(float(a) for a in at)
    if not at:
        raise ValueError("at: needs at least one loaded point")
    axes = _axes("axes", axes, dim)
    pts, axs, cols = [], [], []
    for x in at:
        for a in axes:
            unit = np.zeros(dim)
            unit[a] = 1.0
            cols.append(PointForce(x, tuple(unit), member=member).generalized_force(model.dofs)[model.free])
            pts.append(x)
            axs.append(a)
    return ForceBasis(tuple(pts), tuple(axs), np.column_stack(cols), dim, member)


@dataclass(frozen=True)
class Observation:
    """Displacements of centreline points, linear in ``x``: ``H x + offset`` (components ``axes`` at every
    point, point-major)."""

    at: tuple[float, ...]
    axes: tuple[int, ...]
    H: np.ndarray
    offset: np.ndarray

    @property
    def n(self) -> int:
        return self.H.shape[0]

    def __call__(self, x):
        return ca.DM(self.H) @ x + ca.DM(self.offset) if isinstance(x, ca.MX) else self.H @ x + self.offset


def observe(model, at: Sequence[float], axes: Sequence[int] | None = None, member: str | None = None) -> Observation:
    """The displacements of the centreline points ``at`` (of ``member``, for a structure), components
    ``axes`` (default all)."""
    if isinstance(at, (str, bytes)) or not isinstance(at, (Sequence, np.ndarray)):
        raise ValueError(f"points: a sequence of centreline coordinates, got {at!r}")
    if not all(isinstance(a, (int, float, np.integer, np.floating)) and not isinstance(a, bool) for a in at):
        raise ValueError(f"points: centreline coordinates are numbers, got {tuple(at)!r}")
    at = tuple(float(a) for a in at)
    if not at:
        raise ValueError("points: needs at least one observed point")
    if member is not None and not isinstance(member, str):
        raise ValueError(f"member: a member's name, got {member!r}")
    dofs = model.dofs.member(member)
    dim = model.beam.dim
    axes = _axes("components", axes, dim)
    u0 = model.u_fixed
    rows, offset = [], []
    for x in at:
        idx, s, _ = point_matrix(dofs, x, "points")
        full = np.zeros((dim, model.dofs.n_dofs))
        full[:, idx] = s
        for a in axes:
            rows.append(full[a, model.free])
            offset.append(full[a] @ u0)
    return Observation(at, axes, np.array(rows), np.array(offset))


class ModelCalls:
    """Static residual, tangent and a forward Newton solve of a model, with material, load factor and
    external generalised forces as inputs.  ``scale`` is the statics' scaling: positions by the beam
    length, forces by ``E I / L^2`` of the model's material."""

    def __init__(self, model):
        self.model = model
        beam = model.beam
        d, self.s = scaling(model)
        self.d = np.asarray(d, dtype=float)
        self.force_scale = model.material.E * beam.second_moment / beam.length**2

    def residual(self, x, lam, mat, f_ext=0.0):
        """R(x) - f_ext (an expression)."""
        return _model_call(self.model, self.model.functions.residual, x, lam, mat) - f_ext

    def tangent(self, x, lam, mat):
        return _model_call(self.model, self.model.functions.tangent, x, lam, mat)

    @cached_property
    def _newton(self) -> ca.Function:
        n = self.model.n_free
        x, lam, mat, f = ca.MX.sym("x", n), ca.MX.sym("lam"), ca.MX.sym("mat", 3), ca.MX.sym("f", n)
        R = self.residual(x, lam, mat, f)
        dx = -ca.solve(self.tangent(x, lam, mat), R, "csparse")
        return ca.Function("control_newton", [x, lam, mat, f], [R, dx], ["x", "lam", "mat", "f"], ["R", "dx"])

    @cached_property
    def _scaled_tangent(self) -> ca.Function:
        n = self.model.n_free
        x, lam, mat = ca.MX.sym("x", n), ca.MX.sym("lam"), ca.MX.sym("mat", 3)
        D = ca.diag(ca.DM(self.d))
        return ca.Function("control_K", [x, lam, mat], [self.s * (D @ self.tangent(x, lam, mat) @ D)])

    def min_eig(self, x, lam, mat) -> float:
        """Lowest eigenvalue of the scaled tangent over the free coordinates (> 0: a stable equilibrium)."""
        K = np.array(ca.densify(self._scaled_tangent(x, lam, mat)))
        return float(np.linalg.eigvalsh(0.5 * (K + K.T))[0])

    def equilibrium(self, lam, mat, f_ext, x0=None, steps: int = 4, tol: float = 1e-11, max_iter: int = 30):
        """Equilibrium under ``lam`` times the model's loads plus ``f_ext``, by Newton with the load
        applied in ``steps`` increments (halved on failure).  Returns (x, converged)."""
        n = self.model.n_free
        x = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float).copy()
        f_ext = np.asarray(f_ext, dtype=float).ravel() * np.ones(n)
        h, inc = 0.0, 1.0 / steps
        while h < 1.0 - 1e-14:
            target = min(1.0, h + inc)
            xt = self.newton_solve(x, target * lam, mat, target * f_ext, tol, max_iter)
            if xt is None:
                inc /= 2
                if inc < 1e-4:
                    return x, False
                continue
            x, h = xt, target
        return x, True

    def newton_solve(self, x, lam, mat, f, tol, max_iter):
        """Equilibrium under ``lam`` times the model's loads plus ``f`` by full Newton steps from ``x`` (scaled
        residual below ``tol`` or a scaled step below 1e-13); None when it fails within ``max_iter``."""
        for _ in range(max_iter):
            R, dx = self._newton(x, lam, mat, f)
            r = scaled_norm(R, self.d, self.s)
            dx = np.asarray(dx).ravel()
            if not (math.isfinite(r) and np.all(np.isfinite(dx))):
                return None
            if r < tol:
                return x
            x = x + dx
            if float(np.max(np.abs(dx / self.d), initial=0.0)) < 1e-13:
                return x
        return None
