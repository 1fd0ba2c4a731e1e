"""External loads: dead point forces, follower forces, point moments (paper Eqs. 18–22) and gravity.

Every load is scaled by the load factor ``lam``, by the model parameter named by its ``param`` (a control
input, default None: no factor) and, for forces and moments given a ``history`` in place of ``value``, by
a piecewise linear function of the time ``t``.  Time and parameters are symbolic inputs of the model's
Functions, so a history or a control changes no graph.  A load contributes its *work* ``W(q, t, p)``
(conservative: the total potential is ``U - lam * W``) or, when it is not conservative, a generalised
force ``Q(q, t, p)`` that enters the residual only.

A load kind is one class with ``validate(dofs, material)``, ``terms(ctx) -> LoadTerms`` and the
attributes of :class:`Load`, plus one line in :data:`LOADS` (the scene reads that registry).

Point moments, three formulations (``MomentFormulation``):

* ``ROTATION`` (default, conservative): ``W = M . theta(q)`` with the rotation angle of the section
  measured by ``atan2`` of a gradient projected on the plane normal to the moment component
  (r_X in X–Y for M_z, r_Y in Y–Z for M_x, r_Z in Z–X for M_y), unwrapped along the beam from the root
  (:mod:`ancf_casadi.model.rotation`), so it stays correct past a rotation of pi.  Its variation is the exact
  planar rotation ``(e_z x r_X) . delta r_X / |r_X|^2``, so it fits an energy minimisation.
* ``SECTION`` (planar, conservative): the same with the rotation of the cross-section, the angle of r_Y
  at the centreline point.  In a shear-deformable element a moment on r_X must reach the section through
  shear of the loaded element; on the section it is the resultant of the end tractions of pure bending.
* ``EQ22`` (the paper): the generalised force of Eq. 22, ``M_z S_X^T r_Y / (|r_X| |r_Y|)`` (+ the M_x, M_y
  terms in 3D); configuration dependent, no potential: only residual-based solvers (Newton) accept it.

A point moment M_z on a planar beam is already a follower moment (its axis e_z turns with every planar
section), so there is no separate follower moment; :class:`FollowerForce` is the force that turns.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import casadi as ca
import numpy as np

from ancf_casadi.kernels.fields import volume_factors
from ancf_casadi.kernels.materials import Material
from ancf_casadi.kernels.quadrature import tensor_rule
from ancf_casadi.kernels.shapes import expand, shape_values
from ancf_casadi.model.context import AssemblyContext
from ancf_casadi.model.dofs import DofMap
from ancf_casadi.model.frames import has_frame, point_operators, section_rotation
from ancf_casadi.model.history import History
from ancf_casadi.model.moment_work import local_components, local_rotation_work
from ancf_casadi.model.planar import FORCE, MOMENT, planar_form
from ancf_casadi.model.rotation import section_angle


class MomentFormulation(enum.Enum):
    ROTATION = "rotation"  # work on the rotation of r_X (the centreline tangent), conservative
    SECTION = "section"  # work on the rotation of r_Y (the cross-section), conservative, planar
    EQ22 = "eq22"  # the paper's generalised force, not conservative


def _vector(name: str, value, dim: int) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a vector of {dim} numbers, got {value!r}") from None
    if v.size != dim:
        raise ValueError(f"{name}: needs {dim} components for a {dim}D beam, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def _param_name(param) -> None:
    if param is not None and (not isinstance(param, str) or not param.isidentifier()):
        raise ValueError(f"param: must be None or a parameter name (an identifier), got {param!r}")


@dataclass(frozen=True)
class LoadTerms:
    """What a load adds to the model: its work (MX scalar) and a non-conservative force (MX column)."""

    work: ca.MX | float = 0.0
    force: ca.MX | None = None


@runtime_checkable
class Load(Protocol):
    """The load protocol.  ``kind`` is the scene name; ``param`` the model parameter that scales it."""

    kind: ClassVar[str]
    param: str | None

    def validate(self, dofs: DofMap, material: Material) -> None: ...

    def terms(self, ctx: AssemblyContext) -> LoadTerms: ...

    @property
    def conservative(self) -> bool: ...

    @property
    def time_dependent(self) -> bool: ...


class _Scaled:
    """Shared by the loads: the factor of the parameter and the value (or history) at time t."""

    param: str | None
    history: History | None

    conservative = True

    @property
    def time_dependent(self) -> bool:
        return self.history is not None

    def _init_value(self) -> None:
        _param_name(self.param)
        if (getattr(self, "value") is None) == (self.history is None):  # noqa: B009
            raise ValueError("value: give either value or history, not both or neither")
        if self.history is not None:
            object.__setattr__(self, "history", History.parse(self.history))

    def _on(self, dofs: DofMap) -> DofMap:
        """The view of the load's member (the beam itself for a single beam)."""
        return dofs.member(getattr(self, "member", None))

    def _check_point_value(self, dofs: DofMap) -> None:
        """A load at the centreline point ``at`` with a value (or history) of the beam's dimension."""
        dofs.beam.locate(getattr(self, "at"), "at")  # noqa: B009
        if self.history is not None:
            self._check_history(dofs.beam.dim)
        else:
            _vector("value", getattr(self, "value"), dofs.beam.dim)  # noqa: B009

    def _check_history(self, size: int) -> None:
        if self.history is not None and len(self.history.values[0]) != size:
            raise ValueError(
                f"history: each value needs {size} component(s) for this beam, got {len(self.history.values[0])}"
            )


@dataclass(frozen=True)
class PointForce(_Scaled):
    """A dead force ``value`` (N; 2 or 3 components) at the centreline point X = ``at``, or a ``history``
    of it: rows (t_k, vector), piecewise linear in time."""

    kind: ClassVar[str] = "force"
    at: float
    value: tuple[float, ...] | None = None
    history: History | None = None
    param: str | None = None
    member: str | None = None

    def __post_init__(self) -> None:
        self._init_value()

    def validate(self, dofs: DofMap, material: Material | None = None) -> None:
        self._check_point_value(self._on(dofs))

    def _operator(self, dofs: DofMap) -> tuple[list[int], np.ndarray]:
        dofs = self._on(dofs)
        beam = dofs.beam
        e, xi = beam.locate(self.at, "at")
        s = shape_values(beam.element, beam.geom, xi)[0]
        return dofs.element_dofs()[e].tolist(), expand(s, beam.dim)

    def planar(self) -> PointForce:
        """This force on a planar beam, X and Y (a ValueError naming the kind if Z is not zero)."""
        return planar_form(self, FORCE)

    def generalized_force(self, dofs: DofMap) -> np.ndarray:
        """The generalised force of ``value`` over all coordinates."""
        idx, N = self._operator(dofs)
        f = np.zeros(dofs.n_dofs)
        f[idx] = N.T @ _vector("value", self.value, dofs.beam.dim)
        return f

    def terms(self, ctx: AssemblyContext) -> LoadTerms:
        scale = ctx.param(self.param)
        if self.history is None:
            return LoadTerms(work=scale * ca.dot(ca.DM(self.generalized_force(ctx.dofs)), ctx.q))
        idx, N = self._operator(ctx.dofs)
        return LoadTerms(work=scale * ca.dot(self.history(ctx.t), ca.DM(N) @ ctx.q[idx]))


@dataclass(frozen=True)
class Gravity:
    """A body force density rho * ``value`` (``value`` an acceleration, m/s^2) over the volume."""

    kind: ClassVar[str] = "gravity"
    value: tuple[float, ...]
    param: str | None = None
    conservative: ClassVar[bool] = True
    time_dependent: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _param_name(self.param)

    def validate(self, dofs: DofMap, material: Material | None = None) -> None:
        _vector("value", self.value, dofs.beam.dim)
        if material is not None and material.density is None:
            raise ValueError("density: gravity needs the material's density")

    def planar(self) -> Gravity:
        """This acceleration on a planar beam, X and Y (a ValueError naming the kind if Z is not zero)."""
        return planar_form(self, FORCE)

    def generalized_force(self, dofs: DofMap, density: float) -> np.ndarray:
        views = dofs.views()
        if len(views) > 1:  # a structure: every member
            return sum((self.generalized_force(v, density) for v in views), np.zeros(dofs.n_dofs))
        beam = dofs.beam
        el = beam.element
        g = _vector("value", self.value, beam.dim)
        pts, wts = tensor_rule(el.quadrature)
        if beam.plain:
            s_one = np.zeros(el.n_shape)
            for (xi, eta, zeta), wt in zip(pts, wts, strict=True):
                s_one += wt * shape_values(el, beam.geom, xi, eta * beam.height, zeta * beam.width)[0]
            f_one = density * beam.element_length * beam.area * (expand(s_one, beam.dim).T @ g)
            f = np.zeros(dofs.n_dofs)
            for idx in dofs.element_dofs():
                f[idx] += f_one
            return f
        S = np.array(
            [shape_values(el, beam.geom, xi, eta * beam.height, zeta * beam.width)[0] for xi, eta, zeta in pts]
        )
        s_int = (volume_factors(dofs, pts) * np.asarray(wts)) @ S  # (n_el, n_shape): int S dV per element
        fe = density * beam.element_length * beam.area * np.einsum("ea,d->ead", s_int, g).reshape(len(s_int), -1)
        f = np.zeros(dofs.n_dofs)
        for idx, v in zip(dofs.element_dofs(), fe, strict=True):
            f[idx] += v
        return f

    def terms(self, ctx: AssemblyContext) -> LoadTerms:
        density = ctx.material.density
        if density is None:
            raise ValueError("density: gravity needs the material's density")
        f = ca.DM(self.generalized_force(ctx.dofs, density))
        return LoadTerms(work=ctx.param(self.param) * ca.dot(f, ctx.q))


@dataclass(frozen=True)
class PointMoment(_Scaled):
    """A moment fixed in space at the section X = ``at``: ``M_z`` (a number) for a planar beam,
    ``(M_x, M_y, M_z)`` in 3D, or a ``history`` of it (rows (t_k, M)); see the module documentation for
    the formulations."""

    kind: ClassVar[str] = "moment"
    at: float
    value: float | tuple[float, ...] | None = None
    formulation: MomentFormulation = MomentFormulation.ROTATION
    history: History | None = None
    param: str | None = None
    member: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.formulation, MomentFormulation):
            try:
                object.__setattr__(self, "formulation", MomentFormulation(self.formulation))
            except ValueError:
                raise ValueError(
                    f"formulation: unknown moment formulation {self.formulation!r}; known: rotation, section, eq22"
                ) from None
        self._init_value()

    def components(self, dim: int) -> np.ndarray:
        """(M_x, M_y, M_z) of ``value`` (for a history: 1 where a component is ever non-zero)."""
        if self.history is not None:
            self._check_history(1 if dim == 2 else 3)
            nz = self.history.nonzero().astype(float)
            return np.array([0.0, 0.0, nz[0]]) if dim == 2 else nz
        if dim == 2:
            v = np.asarray(self.value, dtype=float).ravel()
            if v.size != 1 or not math.isfinite(v[0]):
                raise ValueError(f"value: a planar moment is one finite number M_z, got {self.value!r}")
            return np.array([0.0, 0.0, v[0]])
        return _vector("value", self.value, 3)

    def planar(self) -> PointMoment:
        """This moment on a planar beam, M_z (a ValueError naming the kind if M_x or M_y is not zero)."""
        return planar_form(self, MOMENT, scalar=True)

    def _moment(self, ctx: AssemblyContext) -> list:
        """(M_x, M_y, M_z) at the context's time, each a number or an MX."""
        dim = ctx.dofs.beam.dim
        if self.history is None:
            return list(self.components(dim))
        v = self.history(ctx.t)
        return [0.0, 0.0, v[0]] if dim == 2 else [v[0], v[1], v[2]]

    def validate(self, dofs: DofMap, material: Material | None = None) -> None:
        dofs = self._on(dofs)
        dofs.beam.locate(self.at, "at")
        self.components(dofs.beam.dim)
        el = dofs.beam.element
        if self.formulation is not MomentFormulation.ROTATION and not el.has_section:
            raise ValueError(
                f"formulation: {self.formulation.value!r} needs r_Y, which element {el.name!r} "
                "does not have; use 'rotation'"
            )
        m = self.components(dofs.beam.dim)
        if dofs.beam.dim == 3 and not dofs.beam.plain and self.history is None:
            m = local_components(dofs, self.at, m)  # the moment's components in the reference section frame
        if dofs.beam.dim == 3 and not el.has_section and (m[0] != 0.0 or m[1] != 0.0):
            raise ValueError(
                f"value: element {el.name!r} has no section gradients, so M_x and M_y do no work on it; "
                "only M_z (the rotation of r_X in the X–Y plane) applies"
            )
        if self.formulation is MomentFormulation.EQ22 and dofs.beam.dim == 3 and not dofs.beam.plain:
            raise ValueError("formulation: 'eq22' in 3D takes the beam along X; use 'rotation'")
        if self.formulation is MomentFormulation.SECTION and dofs.beam.dim != 2:
            raise ValueError("formulation: 'section' is planar; use 'rotation' or 'eq22' in 3D")

    @property
    def conservative(self) -> bool:  # type: ignore[override]
        return self.formulation is not MomentFormulation.EQ22

    def terms(self, ctx: AssemblyContext) -> LoadTerms:
        dofs, q = self._on(ctx.dofs), ctx.q
        beam = dofs.beam
        dim = beam.dim
        scale = ctx.param(self.param)
        active = self.components(dim) != 0.0
        m = self._moment(ctx)
        # (moment component k, gradient g that turns, gradient t it turns towards): Eq. 21's structure
        triples = ((2, 0, 1),) if dim == 2 else ((0, 1, 2), (1, 2, 0), (2, 0, 1))
        if self.formulation is MomentFormulation.SECTION:
            # the section's angle: r_Y measured from e_y, i.e. the angle of r_Y minus pi/2
            return LoadTerms(work=scale * (m[2] * (section_angle(dofs, q, self.at, axis=1) - math.pi / 2)))
        if self.conservative and (beam.plain or dim == 2):
            work = 0.0
            for k, g, t in triples:
                if active[k]:
                    # the unwrapped angle of r_g in the plane normal to axis k, from axis g towards axis t
                    work += m[k] * section_angle(dofs, q, self.at, axis=g, first=g, second=t)
            return LoadTerms(work=scale * work)
        if self.conservative:
            active = (
                local_components(dofs, self.at, self.components(dim)) != 0.0 if self.history is None else [True] * 3
            )
            return LoadTerms(work=scale * local_rotation_work(dofs, q, self.at, m, triples, active))
        e, xi = beam.locate(self.at, "at")
        idx = dofs.element_dofs()[e].tolist()
        qe = q[idx]
        # B[g] maps the element coordinates to the gradient r_X, r_Y, r_Z at the centreline point
        derivs = shape_values(beam.element, beam.geom, xi)[1 : 1 + dim]
        B = [ca.DM(expand(d, dim)) for d in derivs]
        grads = [b @ qe for b in B]
        qe_force = 0.0
        for k, g, t in triples:
            if active[k]:
                rg, rt = grads[g], grads[t]
                qe_force += m[k] * (B[g].T @ rt) / (ca.norm_2(rg) * ca.norm_2(rt))
        force = ca.MX.zeros(dofs.n_dofs)
        force[idx] = scale * qe_force
        return LoadTerms(force=force)


@dataclass(frozen=True)
class FollowerForce(_Scaled):
    """A force at the centreline point X = ``at`` that turns with the section: ``value`` (or a ``history``)
    in reference components (``(0, -P)`` is normal to the straight beam), ``R(q) value`` when deformed, ``R``
    the section's rotation from the reference (:mod:`ancf_casadi.model.frames`: planar, the turn of r_X; spatial,
    the frame of r_X and r_Y, so ``cable3d`` is refused).  ``S^T R(q) value`` has no potential: Newton and
    continuation take it, its load stiffness in the tangent by AD; IPOPT refuses it."""

    kind: ClassVar[str] = "follower"
    conservative = False
    at: float
    value: tuple[float, ...] | None = None
    history: History | None = None
    param: str | None = None
    member: str | None = None

    def __post_init__(self) -> None:
        self._init_value()

    def validate(self, dofs: DofMap, material: Material | None = None) -> None:
        self._check_point_value(self._on(dofs))
        if not has_frame(dofs):
            name = dofs.beam.element.name
            raise ValueError(f"kind: element {name!r} has no section frame for a 'follower' force to turn with")

    def planar(self) -> FollowerForce:
        """This force on a planar beam, X and Y of its reference components (in the plane the frame of r_X
        and r_Y turns as r_X does); a ValueError naming the kind if Z is not zero."""
        return planar_form(self, FORCE)

    def terms(self, ctx: AssemblyContext) -> LoadTerms:
        dofs, dim = self._on(ctx.dofs), ctx.dofs.beam.dim
        idx, S, _ = point_operators(dofs, self.at)
        value = ca.DM(_vector("value", self.value, dim)) if self.history is None else self.history(ctx.t)
        force = ca.MX.zeros(dofs.n_dofs)
        force[idx] = ctx.param(self.param) * (ca.DM(S).T @ (section_rotation(dofs, ctx.q, self.at) @ value))
        return LoadTerms(force=force)


# the scene kinds: adding a load kind is one class above and one line here
LOADS: dict[str, type] = {cls.kind: cls for cls in (PointForce, FollowerForce, PointMoment, Gravity)}
