"""Section frames: the orthonormal frame ``D = [d1, d2(, d3)]`` a section carries at a centreline point,
built from the position gradients there, and the rotation of that frame from the reference.

* planar (every planar element): ``d1 = r_X / |r_X|``, ``d2 = e_z x d1`` — the frame turns with the
  centreline tangent, by the angle of r_X;
* spatial, for elements with a section (r_Y, r_Z among the coordinates): Gram–Schmidt from the tangent,
  ``d1 = r_X / |r_X|``, ``d2`` the part of r_Y normal to d1, normalised, ``d3 = d1 x d2``.  A sheared or
  distorted section (r_Y not normal to r_X, r_Z not normal to both) still gives a rotation; r_Z only fixes
  the handedness, which the reference already does.  A spatial cable (r and r_X only) has no section to
  define the turn about its own axis, so it has no frame.

The rotation of the section is ``R(q) = D(q) D_ref^T``: it maps the reference frame onto the deformed one,
so ``R(q) v`` is the vector ``v`` (components at the reference) carried by the section.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ancf_casadi.kernels.shapes import expand, shape_values
from ancf_casadi.model.dofs import DofMap


def point_operators(dofs: DofMap, x: float, what: str = "at") -> tuple[list[int], np.ndarray, list[np.ndarray]]:
    """(element dofs, S, [B_X, B_Y, ...]) at the centreline point X = ``x``: ``r = S q_e`` and the gradient
    along axis k is ``B[k] q_e``."""
    beam = dofs.beam
    e, xi = beam.locate(x, what)
    vals = shape_values(beam.element, beam.geom, xi)
    return dofs.element_dofs()[e].tolist(), expand(vals[0], beam.dim), [expand(d, beam.dim) for d in vals[1:]]


def has_frame(dofs: DofMap) -> bool:
    """Whether the beam's sections carry a frame: every planar element, and spatial ones with a section."""
    return dofs.beam.dim == 2 or dofs.beam.element.has_section


def section_frame(grads: list, dim: int):
    """``D = [d1, d2(, d3)]`` (columns) from the gradients ``[r_X, r_Y, ...]`` (casadi MX or DM columns)."""
    d1 = grads[0] / ca.norm_2(grads[0])
    if dim == 2:
        return ca.horzcat(d1, ca.vertcat(-d1[1], d1[0]))
    a = grads[1] - ca.dot(grads[1], d1) * d1
    d2 = a / ca.norm_2(a)
    return ca.horzcat(d1, d2, ca.cross(d1, d2))


def section_rotation(dofs: DofMap, q, x: float, what: str = "at"):
    """``R(q) = D(q) D_ref^T`` at the centreline point X = ``x``, with ``D_ref`` from the reference
    coordinates ``dofs.reference()``; ``q`` all nodal coordinates (casadi MX, or numpy for a number)."""
    if not has_frame(dofs):
        raise ValueError(f"{what}: element {dofs.beam.element.name!r} carries no section frame in 3D")
    dim = dofs.beam.dim
    idx, _, B = point_operators(dofs, x, what)
    qe = ca.DM(np.asarray(q, dtype=float)[idx]) if isinstance(q, np.ndarray) else q[idx]
    ref = ca.DM(dofs.reference()[idx])
    current = section_frame([ca.DM(b) @ qe for b in B[:dim]], dim)
    reference = np.array(section_frame([ca.DM(b) @ ref for b in B[:dim]], dim))
    return current @ ca.DM(reference.T)
