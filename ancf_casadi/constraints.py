"""Supports: clamps (full, the paper's per-element preset, or any set of free components) and pins.

A support fixes nodal coordinate components at their reference values; the solvers eliminate them.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from .coordinates import split_component
from .dofs import DofMap


class ClampPreset(enum.Enum):
    FULL = "full"  # every coordinate of the node fixed
    PAPER = "paper"  # the paper's clamp: the element's ``paper_clamp_free`` components left free


@dataclass(frozen=True)
class Clamp:
    """Clamp the node at X = ``at``.

    ``preset = "full"`` fixes every coordinate; ``"paper"`` leaves the element's ``paper_clamp_free``
    components free (the root section may contract laterally, REPRODUCTION.md); ``free`` adds components
    to leave free (``"r_Y-.y"``).
    """

    at: float = 0.0
    preset: ClampPreset = ClampPreset.FULL
    free: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.preset, ClampPreset):
            try:
                object.__setattr__(self, "preset", ClampPreset(self.preset))
            except ValueError:
                raise ValueError(f"preset: unknown clamp preset {self.preset!r}; known: full, paper") from None
        if isinstance(self.free, str):
            object.__setattr__(self, "free", (self.free,))
        object.__setattr__(self, "free", tuple(self.free))
        for spec in self.free:
            split_component(spec)

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        node = dofs.beam.node_at(self.at)
        el = dofs.beam.element
        fixed = set(dofs.node_dofs(node))
        free = list(self.free)
        if self.preset is ClampPreset.PAPER:
            free += list(el.paper_clamp_free)
        for spec in free:
            name, _ = split_component(spec)
            if name not in el.coordinates:
                raise ValueError(f"free: {spec!r} is not a component of element {el.name!r}")
            fixed.discard(dofs.component(node, spec))
        return fixed


@dataclass(frozen=True)
class Pin:
    """Fix the position of the node at X = ``at`` and leave it free to rotate (revolute in 2D,
    spherical in 3D)."""

    at: float = 0.0

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        node = dofs.beam.node_at(self.at)
        return set(dofs.node_dofs(node, ("r",)))


@dataclass(frozen=True)
class Symmetry:
    """Mirror symmetry of a spatial beam about the X–Y plane (Z = 0).

    Fixes, at every node, the coordinate components that change sign under the reflection Z -> -Z
    (those with an odd count of Z-derivatives plus z-axis), at their reference value 0.  A scene loaded
    in the X–Y plane then solves only for the symmetric deformation: half the unknowns, and no sideways
    (lateral–torsional) buckling mode.
    """

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        el = dofs.beam.element
        if el.dim != 3:
            raise ValueError(f"constraints: symmetry about Z = 0 needs a spatial element, {el.name!r} is planar")
        fixed = set()
        for node in range(dofs.beam.n_nodes):
            for coord in el.parsed:
                for axis in range(3):
                    if (coord.derivative[2] + (axis == 2)) % 2:
                        fixed.add(dofs.index(node, coord.name, axis))
        return fixed


@dataclass(frozen=True)
class Prescribed:
    """Prescribe the displacement ``value`` of one coordinate component (``"r.x"``) at the node X = ``at``
    (the coordinate's value becomes its reference value + ``value``); it overrides a clamp there."""

    at: float
    component: str
    value: float

    def __post_init__(self) -> None:
        split_component(self.component)
        v = float(self.value)
        if not math.isfinite(v):
            raise ValueError(f"value: must be finite, got {self.value!r}")

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        return {dofs.component(dofs.beam.node_at(self.at), self.component)}

    def displacements(self, dofs: DofMap) -> dict[int, float]:
        return {dofs.component(dofs.beam.node_at(self.at), self.component): float(self.value)}


Constraint = Clamp | Pin | Symmetry | Prescribed


@dataclass(frozen=True)
class SpinUpHistory:
    """The spin-up angle of Simo & Vu-Quoc (1986): theta = (w/T) [t^2/2 + (T/2pi)^2 (cos(2 pi t/T) - 1)]
    for t <= T, then w (t - T/2): the hub reaches the rate ``rate`` (rad/s) smoothly at ``ramp`` seconds."""

    rate: float = 6.0
    ramp: float = 15.0

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(theta, theta', theta'') at time t."""
        w, T = self.rate, self.ramp
        if t <= T:
            c = (T / (2 * math.pi)) ** 2
            theta = w / T * (t**2 / 2 + c * (math.cos(2 * math.pi * t / T) - 1))
            omega = w / T * (t - T / (2 * math.pi) * math.sin(2 * math.pi * t / T))
            alpha = w / T * (1 - math.cos(2 * math.pi * t / T))
            return theta, omega, alpha
        return w * (t - T / 2), w, 0.0


@dataclass(frozen=True)
class RotatingClamp:
    """A planar clamp at X = ``at`` that turns about the node by the prescribed angle ``history(t)``
    (a hub): the position stays, every gradient coordinate of the node is rotated rigidly."""

    at: float
    history: SpinUpHistory = SpinUpHistory()

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        if dofs.beam.dim != 2:
            raise ValueError("constraints: a rotating clamp is planar")
        return set(dofs.node_dofs(dofs.beam.node_at(self.at)))

    def motion(self, dofs: DofMap, t: float) -> dict[int, tuple[float, float, float]]:
        """Displacement, velocity and acceleration of each fixed coordinate at time t."""
        node = dofs.beam.node_at(self.at)
        theta, omega, alpha = self.history(t)
        c, s = math.cos(theta), math.sin(theta)
        out = {}
        q_ref = dofs.reference()
        for coord in dofs.beam.element.parsed:
            i, j = dofs.index(node, coord.name, 0), dofs.index(node, coord.name, 1)
            if coord.order == 0:
                out[i] = out[j] = (0.0, 0.0, 0.0)
                continue
            gx, gy = q_ref[i], q_ref[j]
            rx, ry = c * gx - s * gy, s * gx + c * gy  # R g
            dx, dy = -ry, rx  # dR/dtheta g
            out[i] = (rx - gx, omega * dx, alpha * dx - omega**2 * rx)
            out[j] = (ry - gy, omega * dy, alpha * dy - omega**2 * ry)
        return out
