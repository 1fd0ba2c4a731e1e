"""An ANCF element is data: its nodal coordinates by name and its shape functions.

Strain, energy, forces, tangent, mass, clamps and the tests are all derived from this data in shared code
(:mod:`ancf_casadi.kernels.kernel`, :mod:`ancf_casadi.assembly.functions`), so a new element is one small declaration.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ancf_casadi.kernels.coordinates import Coordinate, split_component

# shape(xi, Y, Z, L, h, w) -> one scalar per (node, coordinate), node-major.  xi = X/L in [0, 1];
# Y in [-h/2, h/2] and Z in [-w/2, w/2] are physical section coordinates.  Works on casadi SX/MX and floats.
ShapeFn = Callable[..., Sequence]


@dataclass(frozen=True)
class Element:
    """A two-node ANCF beam element.

    Attributes:
        name: registry name used by scenes and the command line (``"ne"``).
        dim: 2 (planar, X–Y plane) or 3 (spatial).
        coordinates: the nodal coordinate names of one node (each a vector of length ``dim``).
        shape: the shape functions, one per (node, coordinate) in node-major order.
        quadrature: Gauss points along X, Y (and Z) used for the strain energy.
        clamp_fixes: the coordinates a ``full`` clamp fixes (``None``: all of them).  A clamp fixes position
            and orientation (and, for the elements with a section, the section), never a curvature, so
            ``cable5`` declares ``("r", "r_X")``.
        paper_clamp_free: components left free by the paper's clamp (studies/data/REPRODUCTION.md).
        label: the name used in the paper's tables.
        description: what the element is for.
        energy_density: its strain energy density ``(field, law, mat) -> psi``; ``None`` is the continuum
            St. Venant–Kirchhoff density of the paper (:mod:`ancf_casadi.kernels.energies`).
        element_energy: an element-level energy ``(element, law, u, geom, mat, points, weights) -> U``
            that replaces the quadrature of ``energy_density`` (enhanced strains condensed per element).

    Every field takes part in equality and hashing, the functions by identity: a variant made with
    ``dataclasses.replace`` that changes only the energy is another element (and gets its own kernels).
    """

    name: str
    dim: int
    coordinates: tuple[str, ...]
    shape: ShapeFn = field(repr=False)
    quadrature: tuple[int, ...]
    paper_clamp_free: tuple[str, ...] = ()
    label: str = ""
    description: str = ""
    energy_density: Callable | None = field(default=None, repr=False)
    element_energy: Callable | None = field(default=None, repr=False)
    clamp_fixes: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.dim not in (2, 3):
            raise ValueError(f"dim: must be 2 or 3, got {self.dim}")
        if len(self.quadrature) != self.dim:
            raise ValueError(f"quadrature: needs {self.dim} orders, got {self.quadrature}")
        for c in self.coordinates:
            Coordinate.parse(c)
        for spec in self.paper_clamp_free:
            name, axis = split_component(spec)
            if name not in self.coordinates or axis >= self.dim:
                raise ValueError(f"paper_clamp_free: {spec!r} is not a component of element {self.name!r}")
        if self.clamp_fixes is not None:
            object.__setattr__(self, "clamp_fixes", tuple(self.clamp_fixes))
            for name in self.clamp_fixes:
                if name not in self.coordinates:
                    raise ValueError(f"clamp_fixes: {name!r} is not a coordinate of element {self.name!r}")

    @property
    def nodes(self) -> int:
        """Nodes per element: every element here has two."""
        return 2

    @property
    def clamped_coordinates(self) -> tuple[str, ...]:
        """The coordinates a ``full`` clamp fixes."""
        return self.coordinates if self.clamp_fixes is None else self.clamp_fixes

    @property
    def parsed(self) -> tuple[Coordinate, ...]:
        return tuple(Coordinate.parse(c) for c in self.coordinates)

    @property
    def has_section(self) -> bool:
        """Whether the coordinates describe the cross-section (a gradient along Y or Z); a cable's do not."""
        return any(c.derivative[1] or c.derivative[2] for c in self.parsed)

    @property
    def coords_per_node(self) -> int:
        return len(self.coordinates)

    @property
    def dofs_per_node(self) -> int:
        return self.coords_per_node * self.dim

    @property
    def n_shape(self) -> int:
        return self.nodes * self.coords_per_node

    @property
    def n_dofs(self) -> int:
        return self.nodes * self.dofs_per_node

    def summary(self) -> dict:
        return {
            "name": self.name,
            "dim": self.dim,
            "coordinates_per_node": list(self.coordinates),
            "n_coordinates": self.n_dofs,
            "label": self.label or self.name,
            "description": self.description,
        }
