"""Uniform beams: section, mesh, nodes and the reference nodal coordinates, on a straight or curved
reference centreline (:mod:`ancf_casadi.model.geometry`; nodes equally spaced in arclength)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ancf_casadi.elements import Element, get_element
from ancf_casadi.model.geometry import (
    Curve,
    Geometry,
    Straight,
    check_geometry,
    check_planar,
    check_section,
    planar_station,
    positive,
    reference_value,
)

# section dimensions relative to the length: beyond these the section's second moment (h^4 against L^4)
# leaves double precision and the scaled problem is meaningless
MIN_ASPECT = 1e-6
MAX_ASPECT = 1e3


def _coordinate(what: str, x) -> float:
    """X of a point on the centreline: a real number (a ValueError naming ``what`` otherwise)."""
    if isinstance(x, (bool, str, bytes)):
        raise ValueError(f"{what}: must be a number (X on the centreline), got {x!r}")
    try:
        return float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: must be a number (X on the centreline), got {x!r}") from None


@dataclass(frozen=True)
class Beam:
    """A beam meshed uniformly in arclength: by default straight along X.

    Args:
        element: an element name (``"ne"``) or an :class:`Element`.
        length: the arclength of the centreline (m); for an :class:`~ancf_casadi.model.geometry.Arc` or a
            :class:`~ancf_casadi.model.geometry.Curve` it must equal the geometry's length (``None``: take it).
        height: along the section direction d2 (m; Y of the straight beam), in the plane of a planar beam.
        width: along d3 (m; Z); for a planar beam the out-of-plane thickness that scales its energy.
        n_elements: number of elements (>= 1; a Curve's: its points less one).
        geometry: the reference centreline and section frame (``None``: ``Straight()``, along X).

    Positions along the beam (``at`` of supports and loads, ``X`` of results) are reference arclengths.
    """

    element: Element
    length: float
    height: float
    width: float
    n_elements: int
    geometry: Geometry | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "element", get_element(self.element))
        if self.geometry is not None:
            check_geometry(self.geometry)
            self._check_geometry()
        for name in ("length", "height", "width"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("height", "width"):
            ratio = getattr(self, name) / self.length
            if not MIN_ASPECT <= ratio <= MAX_ASPECT:
                raise ValueError(
                    f"{name}: {getattr(self, name):g} m against a length of {self.length:g} m is outside the "
                    f"range of a beam ({MIN_ASPECT:g} to {MAX_ASPECT:g} of the length)"
                )
        if self.geometry is not None:
            try:
                check_section(self.geometry, self.height, self.width)
            except ValueError as exc:  # the geometry's parameter, said as the Beam's
                raise ValueError(f"geometry: {str(exc).partition(': ')[2]}") from None
        n = self.n_elements
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n_elements: must be a positive integer, got {n!r}")
        object.__setattr__(self, "n_elements", int(n))

    def _check_geometry(self) -> None:
        g = self.geometry
        assert g is not None
        if g.length is not None:
            if self.length is None:
                object.__setattr__(self, "length", g.length)
            elif not isinstance(self.length, (int, float)) or abs(float(self.length) - g.length) > 1e-9 * g.length:
                raise ValueError(f"length: must equal the geometry's length {g.length:g}, got {self.length!r}")
        if isinstance(g, Curve) and self.n_elements != g.n_elements:
            raise ValueError(f"n_elements: a Curve of {len(g.points)} points has {g.n_elements} elements")
        el = get_element(self.element)
        if el.dim == 2:
            try:
                check_planar(g)
            except ValueError as exc:  # the geometry's parameter, said as the Beam's
                raise ValueError(f"geometry: {str(exc).partition(': ')[2]}") from None

    @property
    def plain(self) -> bool:
        """Whether the reference is the straight beam along X from the origin (today's kernels, no data)."""
        return self.geometry is None or (isinstance(self.geometry, Straight) and self.geometry.is_default)

    @property
    def reference_geometry(self) -> Geometry:
        return Straight() if self.geometry is None else self.geometry

    def node_reference(self, node: int) -> np.ndarray:
        """(coordinates per node, dim) reference nodal coordinates of one node."""
        el = self.element
        st = self.reference_geometry.station(node * self.element_length)
        if el.dim == 2:
            st = planar_station(st)
        return np.array([reference_value(st, c.derivative, c.at, self.height, self.width)[: el.dim] for c in el.parsed])

    def reference_coordinates(self) -> np.ndarray:
        """(n_nodes, coordinates per node, dim) nodal coordinates of the unstressed reference."""
        el = self.element
        q = np.zeros((self.n_nodes, el.coords_per_node, el.dim))  # a mesh beyond memory fails here, at once
        for n in range(self.n_nodes):
            q[n] = self.node_reference(n)
        return q

    @property
    def dim(self) -> int:
        return self.element.dim

    @property
    def element_length(self) -> float:
        return self.length / self.n_elements

    @property
    def geom(self) -> list[float]:
        """The element geometry vector ``[L_e, h, w]`` fed to the element graphs."""
        return [self.element_length, self.height, self.width]

    @property
    def n_nodes(self) -> int:
        return self.n_elements + 1

    @property
    def node_x(self) -> np.ndarray:
        return np.linspace(0.0, self.length, self.n_nodes)

    @property
    def area(self) -> float:
        return self.height * self.width

    @property
    def second_moment(self) -> float:
        """I_z = w h^3 / 12 (bending in the X–Y plane)."""
        return self.width * self.height**3 / 12.0

    @property
    def volume(self) -> float:
        return self.length * self.area

    def node_at(self, x: float, what: str = "at") -> int:
        """The node at X = ``x``; a ValueError naming ``what`` if there is none."""
        x = _coordinate(what, x)
        if not math.isfinite(x):
            raise ValueError(f"{what}: must be finite, got {x}")
        pos = x / self.element_length
        k = round(pos)
        if abs(pos - k) > 1e-9 * max(1.0, abs(pos)) or not 0 <= k <= self.n_elements:
            raise ValueError(
                f"{what}: no node at X = {x} (nodes at multiples of {self.element_length:g} in [0, {self.length:g}])"
            )
        return int(k)

    def locate(self, x: float, what: str = "at") -> tuple[int, float]:
        """The element containing X = ``x`` and the local coordinate xi in [0, 1]."""
        x = _coordinate(what, x)
        tol = 1e-12 * self.length
        if not math.isfinite(x) or x < -tol or x > self.length + tol:
            raise ValueError(f"{what}: X = {x} lies outside the beam [0, {self.length:g}]")
        pos = min(max(x / self.element_length, 0.0), float(self.n_elements))
        e = min(int(math.floor(pos)), self.n_elements - 1)
        return e, pos - e

    def with_elements(self, n_elements: int) -> Beam:
        if isinstance(self.geometry, Curve) and n_elements != self.n_elements:
            raise ValueError("n_elements: the mesh of a Curve is its points; give another Curve")
        return Beam(self.element, self.length, self.height, self.width, n_elements, self.geometry)
