"""Options of a dynamic run that are not the integrator: damping and step-size control."""

from __future__ import annotations

import math
from dataclasses import dataclass


def _finite(name: str, value, *, positive: bool) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name}: must be positive, got {value!r}")
    if not positive and value < 0:
        raise ValueError(f"{name}: must not be negative, got {value!r}")


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh damping C = mass M + stiffness K_0 (K_0: the tangent in the reference configuration)."""

    mass: float = 0.0
    stiffness: float = 0.0

    def __post_init__(self) -> None:
        _finite("mass", self.mass, positive=False)
        _finite("stiffness", self.stiffness, positive=False)

    @property
    def active(self) -> bool:
        return bool(self.mass or self.stiffness)


@dataclass(frozen=True)
class Adaptive:
    """Step-size control: keep the integrator's scaled local error estimate below ``tol``, with steps in
    [dt_min, dt_max]; a step whose Newton iteration fails is halved down to ``dt_min``."""

    tol: float = 1e-5
    dt_min: float = 1e-7
    dt_max: float = 1e-1

    def __post_init__(self) -> None:
        _finite("tol", self.tol, positive=True)
        _finite("dt_min", self.dt_min, positive=True)
        _finite("dt_max", self.dt_max, positive=True)
        if self.dt_min > self.dt_max:
            raise ValueError(f"dt_min: must not exceed dt_max = {self.dt_max}, got {self.dt_min}")
