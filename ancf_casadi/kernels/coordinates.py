"""Nodal coordinates of ANCF elements, named as in the literature.

A nodal coordinate is a vector (length ``dim``) obtained from the position field ``r(X, Y, Z)`` by a
derivative at a point of the node's cross-section. Its name says which:

``"r"``                position at the centreline point of the node
``"r_X"``, ``"r_Y"``   first gradients (at the centreline)
``"r_YY"``, ``"r_YZ"`` second gradients (at the centreline)
``"r_Y-"``, ``"r_Y+"`` the gradient r_Y at the corner Y = -h/2 (resp. +h/2) of the section
``"r_Z-"``, ``"r_Z+"`` the gradient r_Z at Z = -w/2 (resp. +w/2)

A *component* of a coordinate is written ``"<coordinate>.<x|y|z>"`` (``"r_Y-.y"``).
Everything that needs to know what a coordinate means (reference values, nodal interpolation tests,
clamps) derives it from :class:`Coordinate`, never from its position in a list.
"""

from __future__ import annotations

from dataclasses import dataclass

AXES = ("x", "y", "z")
_MATERIAL_AXES = "XYZ"


@dataclass(frozen=True)
class Coordinate:
    """A nodal coordinate: a derivative of the position field at a point of the node's section.

    ``derivative`` counts the derivatives along X, Y, Z; ``at`` is the point of the section as fractions
    of the height (Y) and the width (Z): ``(-0.5, 0.0)`` is the corner Y = -h/2.
    """

    name: str
    derivative: tuple[int, int, int]
    at: tuple[float, float]

    @classmethod
    def parse(cls, name: str) -> Coordinate:
        """Build a coordinate from its name (see the module documentation)."""
        if name == "r":
            return cls(name, (0, 0, 0), (0.0, 0.0))
        if not name.startswith("r_") or len(name) < 3:
            raise ValueError(f"coordinate: cannot parse {name!r}; expected 'r', 'r_X', 'r_YY', 'r_Y-', ...")
        body = name[2:]
        sign = 0.0
        if body[-1] in "+-":
            sign = 0.5 if body[-1] == "+" else -0.5
            body = body[:-1]
        if not body or any(c not in _MATERIAL_AXES for c in body):
            raise ValueError(f"coordinate: cannot parse {name!r}; derivatives must be among X, Y, Z")
        derivative = tuple(body.count(c) for c in _MATERIAL_AXES)
        at = (0.0, 0.0)
        if sign:
            if body not in ("Y", "Z"):
                raise ValueError(f"coordinate: corner gradient {name!r} must be r_Y± or r_Z±")
            at = (sign, 0.0) if body == "Y" else (0.0, sign)
        return cls(name, derivative, at)  # type: ignore[arg-type]

    @property
    def order(self) -> int:
        return sum(self.derivative)

    def reference_value(self, x_node: float, height: float, width: float, dim: int) -> tuple[float, ...]:
        """Value in the straight reference configuration r = (X, Y, Z)."""
        if self.order == 0:
            pos = (x_node, self.at[0] * height, self.at[1] * width)
            return pos[:dim]
        if self.order == 1:
            return tuple(1.0 if self.derivative[k] == 1 else 0.0 for k in range(dim))
        return (0.0,) * dim


def split_component(spec: str) -> tuple[str, int]:
    """Split ``"r_Y-.y"`` into ``("r_Y-", 1)``."""
    name, dot, axis = spec.rpartition(".")
    if not dot or axis not in AXES:
        raise ValueError(f"component: {spec!r} must look like '<coordinate>.<x|y|z>', e.g. 'r_Y-.y'")
    return name, AXES.index(axis)
