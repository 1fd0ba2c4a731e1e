"""Supports: clamps (full, the paper's per-element preset, or any set of free components) and pins.

A support fixes nodal coordinate components; the solvers eliminate them.  A support kind is one class
with ``fixed_dofs(dofs)`` and ``motion(dofs, t)`` (the prescribed displacement, velocity and acceleration
of the coordinates it fixes; those it leaves out stay at their reference), plus one line in
:data:`SUPPORTS` (the scene reads that registry).

A clamp fixes position and orientation, never a curvature: which coordinates a ``full`` clamp fixes is
the element's declaration :attr:`~ancf_casadi.kernels.element.Element.clamp_fixes` (every coordinate of the
shear-deformable and continuum elements, whose gradients are the section; r and r_X of ``cable5``, whose
r_XX is the curvature).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from ancf_casadi.kernels.coordinates import split_component
from ancf_casadi.model.dofs import DofMap

Motion = dict[int, tuple[float, float, float]]


@runtime_checkable
class Support(Protocol):
    """The support protocol.  ``kind`` is the scene name; ``moving`` says whether ``motion`` depends on t."""

    kind: ClassVar[str]
    moving: ClassVar[bool]

    def fixed_dofs(self, dofs: DofMap) -> set[int]: ...

    def motion(self, dofs: DofMap, t: float) -> Motion: ...


class _Still:
    """A support that holds its coordinates at their reference values."""

    moving: ClassVar[bool] = False

    def motion(self, dofs: DofMap, t: float) -> Motion:
        return {}


class ClampPreset(enum.Enum):
    FULL = "full"  # the element's ``clamp_fixes`` coordinates of the node fixed (position and orientation)
    PAPER = "paper"  # the paper's clamp: the element's ``paper_clamp_free`` components left free


@dataclass(frozen=True)
class Clamp(_Still):
    """Clamp the node at X = ``at`` (the arclength along ``member`` in a structure).

    ``preset = "full"`` fixes the element's ``clamp_fixes`` coordinates; ``"paper"`` leaves the element's
    ``paper_clamp_free`` components free (the root section may contract laterally, studies/data/REPRODUCTION.md);
    ``free`` adds components to leave free (``"r_Y-.y"``).
    """

    kind: ClassVar[str] = "clamp"
    at: float = 0.0
    preset: ClampPreset = ClampPreset.FULL
    free: tuple[str, ...] = ()
    member: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.preset, ClampPreset):
            try:
                object.__setattr__(self, "preset", ClampPreset(self.preset))
            except ValueError:
                raise ValueError(f"preset: unknown clamp preset {self.preset!r}; known: full, paper") from None
        if isinstance(self.free, str):
            object.__setattr__(self, "free", (self.free,))
        if not isinstance(self.free, (list, tuple)) or not all(isinstance(f, str) for f in self.free):
            raise ValueError(f"free: must be a list of strings like 'r_Y-.y', got {self.free!r}")
        object.__setattr__(self, "free", tuple(self.free))
        for spec in self.free:
            split_component(spec)

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        dofs = dofs.member(self.member)
        node = dofs.beam.node_at(self.at)
        el = dofs.beam.element
        fixed = set(dofs.node_dofs(node, el.clamped_coordinates))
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
class Pin(_Still):
    """Fix the position of the node at X = ``at`` and leave it free to rotate (revolute in 2D,
    spherical in 3D)."""

    kind: ClassVar[str] = "pin"
    at: float = 0.0
    member: str | None = None

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        dofs = dofs.member(self.member)
        node = dofs.beam.node_at(self.at)
        return set(dofs.node_dofs(node, ("r",)))


@dataclass(frozen=True)
class Symmetry(_Still):
    """Mirror symmetry of a spatial beam about the X–Y plane (Z = 0).

    Fixes, at every node, the coordinate components that change sign under the reflection Z -> -Z
    (those with an odd count of Z-derivatives plus z-axis), at their reference value 0.  A scene loaded
    in the X–Y plane then solves only for the symmetric deformation: half the unknowns, and no sideways
    (lateral–torsional) buckling mode.
    """

    kind: ClassVar[str] = "symmetry"

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        el = dofs.beam.element
        if el.dim != 3:
            raise ValueError(f"kind: symmetry about Z = 0 needs a spatial element, {el.name!r} is planar")
        fixed = set()
        for node in range(dofs.beam.n_nodes):
            for coord in el.parsed:
                for axis in range(3):
                    if (coord.derivative[2] + (axis == 2)) % 2:
                        fixed.add(dofs.index(node, coord.name, axis))
        if not dofs.beam.plain and np.any(dofs.reference()[sorted(fixed)] != 0.0):
            raise ValueError("kind: symmetry about Z = 0 needs a reference symmetric about the X–Y plane")
        return fixed


@dataclass(frozen=True)
class Prescribed:
    """Prescribe the displacement ``value`` of one coordinate component (``"r.x"``) at the node X = ``at``
    (the coordinate's value becomes its reference value + ``value``); it overrides a clamp there."""

    kind: ClassVar[str] = "prescribed"
    moving: ClassVar[bool] = False
    at: float
    component: str
    value: float
    member: str | None = None

    def __post_init__(self) -> None:
        split_component(self.component)
        if isinstance(self.value, (bool, str, bytes)):
            raise ValueError(f"value: must be a number (a displacement), got {self.value!r}")
        try:
            v = float(self.value)
        except (TypeError, ValueError):
            raise ValueError(f"value: must be a number (a displacement), got {self.value!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"value: must be finite, got {self.value!r}")

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        dofs = dofs.member(self.member)
        return {dofs.component(dofs.beam.node_at(self.at), self.component)}

    def motion(self, dofs: DofMap, t: float) -> Motion:
        dofs = dofs.member(self.member)
        return {dofs.component(dofs.beam.node_at(self.at), self.component): (float(self.value), 0.0, 0.0)}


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
    (a hub): the position stays, the element's ``clamp_fixes`` gradient coordinates of the node are
    rotated rigidly (a curvature such as cable5's r_XX stays free, as in :class:`Clamp`)."""

    kind: ClassVar[str] = "rotating_clamp"
    moving: ClassVar[bool] = True
    at: float
    history: SpinUpHistory = SpinUpHistory()

    def fixed_dofs(self, dofs: DofMap) -> set[int]:
        if dofs.beam.dim != 2:
            raise ValueError("constraints: a rotating clamp is planar")
        return set(dofs.node_dofs(dofs.beam.node_at(self.at), dofs.beam.element.clamped_coordinates))

    def motion(self, dofs: DofMap, t: float) -> Motion:
        """Displacement, velocity and acceleration of each fixed coordinate at time t."""
        node = dofs.beam.node_at(self.at)
        theta, omega, alpha = self.history(t)
        c, s = math.cos(theta), math.sin(theta)
        out = {}
        q_ref = dofs.reference()
        clamped = dofs.beam.element.clamped_coordinates
        for coord in dofs.beam.element.parsed:
            if coord.name not in clamped:
                continue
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


Constraint = Clamp | Pin | Symmetry | Prescribed | RotatingClamp

# the scene kinds: adding a support kind is one class above and one line here (``RotatingClamp`` takes a
# history object, which a scene file does not describe)
SUPPORTS: dict[str, type] = {cls.kind: cls for cls in (Clamp, Pin, Symmetry, Prescribed)}
