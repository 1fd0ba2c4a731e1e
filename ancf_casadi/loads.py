"""External loads: dead point forces, point moments (paper Eqs. 18–22) and gravity.

Every load is scaled by the load factor ``lam``.  A load contributes its *work* ``W(q)`` (conservative:
the total potential is ``U - lam * W``) or, when it is not conservative, a generalised force ``Q(q)``
that enters the residual only.

Point moments, two formulations (``MomentFormulation``):

* ``ROTATION`` (default, conservative): ``W = M . theta(q)`` with the rotation angle of the section
  measured by ``atan2`` of a gradient projected on the plane normal to the moment component
  (r_X in X–Y for M_z, r_Y in Y–Z for M_x, r_Z in Z–X for M_y), unwrapped along the beam from the root
  (:mod:`ancf_casadi.rotation`), so it stays correct past a rotation of pi.  Its variation is the exact
  planar rotation ``(e_z x r_X) . delta r_X / |r_X|^2``, so it fits an energy minimisation.
* ``SECTION`` (planar, conservative): the same with the rotation of the cross-section, the angle of r_Y
  at the centreline point.  In a shear-deformable element a moment on r_X must reach the section through
  shear of the loaded element; on the section it is the resultant of the end tractions of pure bending.
* ``EQ22`` (the paper): the generalised force of Eq. 22,
  ``M_z S_X^T r_Y / (|r_X| |r_Y|)`` (+ the M_x, M_y terms in 3D); configuration dependent and
  not the gradient of a potential, so only residual-based solvers (Newton) accept it.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .dofs import DofMap
from .quadrature import tensor_rule
from .rotation import section_angle
from .shapes import expand, shape_values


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


@dataclass(frozen=True)
class LoadTerms:
    """What a load adds to the model: its work (MX scalar) and a non-conservative force (MX column)."""

    work: ca.MX | float = 0.0
    force: ca.MX | None = None


@dataclass(frozen=True)
class PointForce:
    """A dead force ``value`` (N; 2 or 3 components) at the centreline point X = ``at``."""

    at: float
    value: tuple[float, ...]

    def validate(self, dofs: DofMap) -> None:
        dofs.beam.locate(self.at, "at")
        _vector("value", self.value, dofs.beam.dim)

    def generalized_force(self, dofs: DofMap) -> np.ndarray:
        beam = dofs.beam
        e, xi = beam.locate(self.at, "at")
        s = shape_values(beam.element, beam.geom, xi)[0]
        f = np.zeros(dofs.n_dofs)
        idx = dofs.element_dofs()[e]
        f[idx] = expand(s, beam.dim).T @ _vector("value", self.value, beam.dim)
        return f

    def terms(self, dofs: DofMap, q: ca.MX) -> LoadTerms:
        return LoadTerms(work=ca.dot(ca.DM(self.generalized_force(dofs)), q))


@dataclass(frozen=True)
class Gravity:
    """A body force density rho * ``value`` (``value`` an acceleration, m/s^2) over the volume."""

    value: tuple[float, ...]

    def validate(self, dofs: DofMap, density: float | None = None) -> None:
        _vector("value", self.value, dofs.beam.dim)

    def generalized_force(self, dofs: DofMap, density: float) -> np.ndarray:
        beam = dofs.beam
        el = beam.element
        g = _vector("value", self.value, beam.dim)
        pts, wts = tensor_rule(el.quadrature)
        s_int = np.zeros(el.n_shape)
        for (xi, eta, zeta), wt in zip(pts, wts, strict=True):
            s_int += wt * shape_values(el, beam.geom, xi, eta * beam.height, zeta * beam.width)[0]
        fe = density * beam.element_length * beam.area * (expand(s_int, beam.dim).T @ g)
        f = np.zeros(dofs.n_dofs)
        for idx in dofs.element_dofs():
            f[idx] += fe
        return f

    def terms(self, dofs: DofMap, q: ca.MX, density: float) -> LoadTerms:
        return LoadTerms(work=ca.dot(ca.DM(self.generalized_force(dofs, density)), q))


@dataclass(frozen=True)
class PointMoment:
    """A moment fixed in space at the section X = ``at``: ``M_z`` (a number) for a planar beam,
    ``(M_x, M_y, M_z)`` in 3D; see the module documentation for the two formulations."""

    at: float
    value: float | tuple[float, ...]
    formulation: MomentFormulation = MomentFormulation.ROTATION

    def __post_init__(self) -> None:
        if not isinstance(self.formulation, MomentFormulation):
            try:
                object.__setattr__(self, "formulation", MomentFormulation(self.formulation))
            except ValueError:
                raise ValueError(
                    f"formulation: unknown moment formulation {self.formulation!r}; known: rotation, section, eq22"
                ) from None

    def components(self, dim: int) -> np.ndarray:
        """(M_x, M_y, M_z)."""
        if dim == 2:
            v = np.asarray(self.value, dtype=float).ravel()
            if v.size != 1 or not math.isfinite(v[0]):
                raise ValueError(f"value: a planar moment is one finite number M_z, got {self.value!r}")
            return np.array([0.0, 0.0, v[0]])
        return _vector("value", self.value, 3)

    def validate(self, dofs: DofMap) -> None:
        dofs.beam.locate(self.at, "at")
        self.components(dofs.beam.dim)
        el = dofs.beam.element
        if self.formulation is not MomentFormulation.ROTATION and not el.has_section:
            raise ValueError(
                f"formulation: {self.formulation.value!r} needs r_Y, which element {el.name!r} "
                "does not have; use 'rotation'"
            )
        m = self.components(dofs.beam.dim)
        if dofs.beam.dim == 3 and not el.has_section and (m[0] != 0.0 or m[1] != 0.0):
            raise ValueError(
                f"value: element {el.name!r} has no section gradients, so M_x and M_y do no work on it; "
                "only M_z (the rotation of r_X in the X–Y plane) applies"
            )
        if self.formulation is MomentFormulation.SECTION and dofs.beam.dim != 2:
            raise ValueError("formulation: 'section' is planar; use 'rotation' or 'eq22' in 3D")

    @property
    def conservative(self) -> bool:
        return self.formulation is not MomentFormulation.EQ22

    def terms(self, dofs: DofMap, q: ca.MX) -> LoadTerms:
        beam = dofs.beam
        dim = beam.dim
        e, xi = beam.locate(self.at, "at")
        idx = dofs.element_dofs()[e].tolist()
        qe = q[idx]
        # B[g] maps the element coordinates to the gradient r_X, r_Y, r_Z at the centreline point
        derivs = shape_values(beam.element, beam.geom, xi)[1 : 1 + dim]
        B = [ca.DM(expand(d, dim)) for d in derivs]
        grads = [b @ qe for b in B]
        m = self.components(dim)
        # (moment component k, gradient g that turns, gradient t it turns towards): Eq. 21's structure
        triples = ((2, 0, 1),) if dim == 2 else ((0, 1, 2), (1, 2, 0), (2, 0, 1))
        if self.formulation is MomentFormulation.SECTION:
            # the section's angle: r_Y measured from e_y, i.e. the angle of r_Y minus pi/2
            return LoadTerms(work=m[2] * (section_angle(dofs, q, self.at, axis=1) - math.pi / 2))
        if self.conservative:
            work = 0.0
            for k, g, t in triples:
                if m[k] != 0.0:
                    # the unwrapped angle of r_g in the plane normal to axis k, from axis g towards axis t
                    work += m[k] * section_angle(dofs, q, self.at, axis=g, first=g, second=t)
            return LoadTerms(work=work)
        qe_force = 0.0
        for k, g, t in triples:
            if m[k] != 0.0:
                rg, rt = grads[g], grads[t]
                qe_force += m[k] * (B[g].T @ rt) / (ca.norm_2(rg) * ca.norm_2(rt))
        force = ca.MX.zeros(dofs.n_dofs)
        force[idx] = qe_force
        return LoadTerms(force=force)


Load = PointForce | PointMoment | Gravity
