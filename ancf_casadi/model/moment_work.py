"""The work of a point moment on a turned or curved spatial reference.

The ``rotation`` formulation of :class:`~ancf_casadi.model.loads.PointMoment` measures the turn about each axis by
the angle of a gradient in the plane normal to it (r_Y in Y–Z for M_x, r_Z in Z–X for M_y, r_X in X–Y for
M_z).  On the beam along X these gradients are normal to their axes; on any other spatial reference the
same formulation is taken in the reference section frame at the point, so that a turned straight beam is
the beam along X turned (a planar beam's M_z needs no frame).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ancf_casadi.model.dofs import DofMap
from ancf_casadi.model.rotation import gradient_operators, unwrapped_angle


def _frame(dofs: DofMap, at: float) -> np.ndarray:
    """The reference section frame ``D0 = [t, d2, d3]`` at the point X = ``at`` (columns)."""
    st = dofs.beam.reference_geometry.station(float(at))
    return np.column_stack([st.tangent, st.d2, st.d3])


def local_components(dofs: DofMap, at: float, m: np.ndarray) -> np.ndarray:
    """The components of the moment ``m`` in the reference section frame at the point (round-off: 0)."""
    loc = _frame(dofs, at).T @ m
    loc[np.abs(loc) <= 1e-14 * max(float(np.abs(m).max()), 1e-300)] = 0.0
    return loc


def local_rotation_work(dofs: DofMap, q, at: float, m: list, triples, active) -> ca.MX:
    """``M . theta`` on a turned or curved spatial reference: the ``rotation`` formulation in the section
    frame ``D0 = [t, d2, d3]`` of the reference at the point (the moment's components and the gradients'
    in that frame), so a turned straight beam is the beam along X turned.  The angles unwrap from the
    member's root on a straight reference, from the element's first node on a curved one."""
    beam = dofs.beam
    D0 = _frame(dofs, at)
    m_loc = ca.mtimes(ca.DM(D0.T), ca.vertcat(*m))
    work = ca.MX(0)
    for k, g, t in triples:
        if not active[k]:
            continue
        ops = gradient_operators(dofs, at, g)
        if beam.reference_geometry.curved:
            ops = ops[-2:]
        vectors = [ca.DM(D0.T @ B) @ (q[idx] if isinstance(q, np.ndarray) else q[idx.tolist()]) for idx, B in ops]
        work = work + m_loc[k] * unwrapped_angle(vectors, g, t)
    return work
