"""Rotation angles of the section, unwrapped along the beam.

The angle of a gradient (r_X for rotations about Z) at a centreline point is accumulated from the root:
``theta = angle(r_X at node 0) + sum_i angle(r_X at node i -> r_X at node i+1) + angle(last node -> point)``,
each increment the principal ``atan2`` of two neighbouring vectors.  As long as no single element turns by
more than pi, the sum is the continuous (unwrapped) angle however far the beam rolls up, and it is a smooth
function of the coordinates — so a moment's work ``M theta`` is a valid potential past theta = pi.  Its
variation telescopes to the exact rotation of the end vector, ``(e_z x r_X) . delta r_X / |r_X|^2``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ancf_casadi.kernels.shapes import expand, shape_values
from ancf_casadi.model.dofs import DofMap


def gradient_operators(dofs: DofMap, x: float, axis: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(element dofs, B) with ``B q_e`` the gradient d r / d(axis) at node 0, 1, ..., up to the point X."""
    beam = dofs.beam
    e_end, xi_end = beam.locate(x, "at")
    stations = [(e, 0.0) for e in range(e_end + 1)] + [(e_end, xi_end)]
    ops = []
    for e, xi in stations:
        d = shape_values(beam.element, beam.geom, xi)[1 + axis]
        ops.append((dofs.element_dofs()[e], expand(d, beam.dim)))
    return ops


def unwrapped_angle(vectors, first: int = 0, second: int = 1):
    """Continuous angle of the last of ``vectors`` (2D components ``first``, ``second``), accumulated along
    the sequence from the principal angle of the first.  Works on floats, numpy arrays and casadi MX."""

    def ang(a, b):
        cross = a[first] * b[second] - a[second] * b[first]
        dot = a[first] * b[first] + a[second] * b[second]
        return ca.atan2(cross, dot)

    v0 = vectors[0]
    theta = ca.atan2(v0[second], v0[first])
    for a, b in zip(vectors[:-1], vectors[1:], strict=True):
        theta = theta + ang(a, b)
    return theta


def section_angle(dofs: DofMap, q, x: float, axis: int = 0, first: int = 0, second: int = 1):
    """Unwrapped angle at X of the gradient along ``axis`` (0: r_X), in the plane (first, second)."""
    vectors = [
        B @ q[idx] if isinstance(q, np.ndarray) else B @ q[idx.tolist()] for idx, B in gradient_operators(dofs, x, axis)
    ]
    return unwrapped_angle(vectors, first, second)
