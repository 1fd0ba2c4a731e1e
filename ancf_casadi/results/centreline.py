"""The centreline of a model sampled for pictures: :class:`Centreline` finds the elements and shape values of the
samples once (as :func:`ancf_casadi.model.points.point` does for each call), then positions every state by one
product.  The tables (:mod:`ancf_casadi.results.pictures`) and the figures (:mod:`ancf_casadi.results.figures`)
draw from it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.model.points import shape_rows, stations

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


class Centreline:
    """The centreline samples of one model: their elements and shape values found once (as
    :func:`ancf_casadi.model.points.point` does for each call), then one product per state.  A structure's
    members follow one another (``member`` the member of each sample, ``parts`` the slices)."""

    def __init__(self, model: Model, per_element: int = 8):
        el = model.beam.element
        xs, rows, idx, members, self.parts, self.names = [], [], [], [], [], []
        start = 0
        for k, view in enumerate(model.dofs.views()):
            beam = view.beam
            x = np.linspace(0.0, beam.length, beam.n_elements * per_element + 1)
            e, xi = stations(view, x)
            xs.append(x)
            rows.append(shape_rows(view, xi, 0))
            idx.append(view.element_dofs()[e])
            members.append(np.full(x.size, k))
            self.parts.append(slice(start, start + x.size))
            self.names.append(view.name)
            start += x.size
        self.x = np.concatenate(xs)
        self.member = np.concatenate(members)
        self._rows = np.vstack(rows)
        self._idx = np.vstack(idx)
        self._shape = (self.x.size, el.n_shape, el.dim)

    def __call__(self, q) -> np.ndarray:
        """Positions (n, 3) of the samples for the nodal coordinates ``q`` (z = 0 in the plane)."""
        pos = np.einsum("ka,kad->kd", self._rows, np.asarray(q, dtype=float)[self._idx].reshape(self._shape))
        return np.hstack([pos, np.zeros((pos.shape[0], 3 - pos.shape[1]))])

    def label(self, k: int) -> str:
        """The ``member`` column of sample ``k``: 0 for a single beam, else the member's name."""
        name = self.names[int(self.member[k])]
        return "0" if name is None else name


def centreline(model: Model, q, per_element: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """(X (n,), positions (n, 3)) of the centreline for the nodal coordinates ``q`` (z = 0 in the plane)."""
    line = Centreline(model, per_element)
    return line.x, line(q)
