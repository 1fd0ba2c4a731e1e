"""Global numbering of the nodal coordinates; selection by name, never by position.

Global index of component ``k`` of coordinate ``c`` at node ``n``: ``(n * coords_per_node + c) * dim + k``.
Element ``e`` owns nodes ``e`` and ``e + 1``, so its coordinates are one contiguous block.  A structure of
several members (:mod:`ancf_casadi.model.structure`, one element type) numbers the nodes member after member, so
the same formula holds with the global node number; :meth:`DofMap.member` is the view of one member
(its nodes, elements and stations, indices in the global numbering).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ancf_casadi.kernels.coordinates import AXES, split_component
from ancf_casadi.model.mesh import Beam


@dataclass(frozen=True)
class DofMap:
    """The numbering of ``beam`` (a :class:`~ancf_casadi.model.mesh.Beam` or a
    :class:`~ancf_casadi.model.structure.Structure`).  A member view (``member_of`` set) has the member's beam,
    its node offset in the structure and the structure's numbering for everything global (``n_dofs``,
    :meth:`reference`, :meth:`scales`)."""

    beam: Beam  # or a Structure, which offers the same numbering interface (typed as Beam)
    node_offset: int = 0
    member_of: DofMap | None = field(default=None, repr=False, compare=False)
    name: str | None = None

    @property
    def n_dofs(self) -> int:
        if self.member_of is not None:
            return self.member_of.n_dofs
        return self.beam.n_nodes * self.beam.element.dofs_per_node

    def member(self, name: str | None) -> DofMap:
        """The view of the member ``name`` (``None``: the beam itself, or a structure's only member)."""
        members = getattr(self.beam, "members", None)
        if self.member_of is not None:
            if name is None or name == self.name:
                return self
            return self.member_of.member(name)
        if members is None:
            if name is not None and name != getattr(self.beam, "name", None):
                raise ValueError(f"member: {name!r}: the model is a single beam, it has no members")
            return self
        if name is None:
            if len(members) == 1:
                name = members[0].name
            else:
                raise ValueError(f"member: the structure has {len(members)} members; name one of them")
        structure: Any = self.beam
        k = structure.member_index(name)
        return DofMap(members[k].beam, int(structure.node_offsets[k]), self, name)

    def views(self) -> list[DofMap]:
        """The member views of a structure (``[self]`` for a single beam or a member view)."""
        members = getattr(self.beam, "members", None)
        return [self] if members is None else [self.member(m.name) for m in members]

    def index(self, node: int, coordinate: str, axis: int) -> int:
        el = self.beam.element
        if coordinate not in el.coordinates:
            raise ValueError(
                f"coordinate: {coordinate!r} is not a coordinate of element {el.name!r} ({', '.join(el.coordinates)})"
            )
        if not 0 <= axis < el.dim:
            raise ValueError(f"component: axis {AXES[axis] if axis < 3 else axis} does not exist in {el.dim}D")
        return ((node + self.node_offset) * el.coords_per_node + el.coordinates.index(coordinate)) * el.dim + axis

    def component(self, node: int, spec: str) -> int:
        """Index of ``"r_Y-.y"`` at ``node``."""
        name, axis = split_component(spec)
        return self.index(node, name, axis)

    def node_dofs(self, node: int, coordinates: tuple[str, ...] | None = None) -> list[int]:
        el = self.beam.element
        names = el.coordinates if coordinates is None else coordinates
        return [self.index(node, c, k) for c in names for k in range(el.dim)]

    def element_dofs(self) -> np.ndarray:
        """(n_elements, n_dofs per element) global indices."""
        dpn = self.beam.element.dofs_per_node
        first = getattr(self.beam, "first_nodes", None)
        nodes = np.arange(self.beam.n_elements) if first is None else first()
        start = (nodes[:, None] + self.node_offset) * dpn
        return start + np.arange(2 * dpn)[None, :]

    def reference(self) -> np.ndarray:
        """Nodal coordinates of the unstressed beam: r = (X, Y, Z) for the straight beam along X, else read
        from the beam's geometry (:meth:`~ancf_casadi.model.mesh.Beam.reference_coordinates`); a member view:
        the structure's."""
        if self.member_of is not None:
            return self.member_of.reference()
        el, beam = self.beam.element, self.beam
        if not beam.plain:
            return beam.reference_coordinates().ravel()
        q = np.zeros((beam.n_nodes, el.coords_per_node, el.dim))
        for c, coord in enumerate(el.parsed):
            q[:, c, :] = coord.reference_value(0.0, beam.height, beam.width, el.dim)
            if coord.order == 0:
                q[:, c, 0] += beam.node_x  # r = (X, Y, Z): only the position varies along the beam
        return q.ravel()

    def scales(self) -> np.ndarray:
        """A characteristic magnitude per coordinate: the beam length for positions, 1 for gradients,
        1/length for second gradients (used to scale the unknowns of the solvers)."""
        if self.member_of is not None:
            return self.member_of.scales()
        el = self.beam.element
        per_coord = [self.beam.length ** (1 - c.order) for c in el.parsed]
        per_node = np.repeat(per_coord, el.dim)
        return np.tile(per_node, self.beam.n_nodes)
