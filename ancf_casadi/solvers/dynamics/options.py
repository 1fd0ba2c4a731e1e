"""Options of a dynamic run that are not the integrator: damping, step-size control and the solver knobs
of :func:`~.simulate.simulate` (:class:`SimulateOptions`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ancf_casadi.solvers.dynamics.substeps import check_halvings

CHUNKED, PER_STEP = "chunked", "per_step"
TIME_LOOPS = ("auto", CHUNKED, PER_STEP)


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


@dataclass(frozen=True)
class SimulateOptions:
    """The solver knobs of a run (:func:`~.simulate.simulate` takes them as ``options=`` or one by one as
    keywords of the same names).

    ``adaptive``: step-size control (None: the fixed step ``dt``); ``newton_tol``: max |dx / scale| that ends
    a Newton iteration; ``max_iter``: its iterations at most; ``modified_newton``: keep the Jacobian across
    iterations and steps while Newton contracts fast; ``store_every``: store every k-th step (and the
    last); ``time_loop``: ``"auto"``, ``"chunked"`` or ``"per_step"`` (:mod:`.chunked`); ``halvings``: a
    fixed step whose Newton iteration fails is split in two at most this many times (:mod:`.substeps`)."""

    adaptive: Adaptive | None = None
    newton_tol: float = 1e-10
    max_iter: int = 25
    modified_newton: bool = False
    store_every: int = 1
    time_loop: str = "auto"
    halvings: int = 0

    def __post_init__(self) -> None:
        v = self.newton_tol
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"newton_tol: must be a positive number, got {v!r}")
        for name, k in (("max_iter", self.max_iter), ("store_every", self.store_every)):
            if isinstance(k, bool) or not isinstance(k, int) or k < 1:
                raise ValueError(f"{name}: must be a positive integer, got {k!r}")
        if self.adaptive is not None and not isinstance(self.adaptive, Adaptive):
            raise ValueError(f"adaptive: expected Adaptive or None, got {self.adaptive!r}")
        if self.time_loop not in TIME_LOOPS:
            raise ValueError(f"time_loop: must be one of {TIME_LOOPS}, got {self.time_loop!r}")
        check_halvings(self.halvings)
        object.__setattr__(self, "modified_newton", bool(self.modified_newton))

    @classmethod
    def names(cls) -> frozenset[str]:
        """The knobs' names (the keywords :func:`~.simulate.simulate` takes for them)."""
        return frozenset(f.name for f in fields(cls))
