"""What the static and the dynamic choice share (:mod:`ancf_casadi.selection.models`,
:mod:`ancf_casadi.selection.steps`): the records of a candidate and of the choice, the safety factor a
candidate's estimate must meet, and the CPU time of a candidate."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TypeVar

from ancf_casadi.assembly.model import Model
from ancf_casadi.selection.estimate import Estimate

T = TypeVar("T")
# a candidate meets the tolerance when its estimate is below SAFETY tol (on the thick Table 5 beam, NE 80,
# the true error was 1.19x the estimate)
SAFETY = 0.7


@dataclass(frozen=True)
class Candidate:
    element: str
    n_elements: int
    integrator: str | None
    dt: float | None
    estimated_error: float
    cpu_s: float
    meets: bool
    model_error: float = 0.0

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Choice:
    """The chosen model and the record of how it was chosen (``as_dict()`` is the ``model`` record)."""

    element: str
    n_elements: int
    integrator: str | None
    dt: float | None
    estimated_error: float
    tol: float
    quantity: str
    model: Model
    estimate: Estimate | None
    candidates: tuple[Candidate, ...] = ()
    reference: dict = field(default_factory=dict)
    met: bool = True
    physics: dict = field(default_factory=dict)

    @property
    def cpu_s(self) -> float:
        return next(c.cpu_s for c in self.candidates if self._is(c))

    def _is(self, c: Candidate) -> bool:
        return (c.element, c.n_elements, c.integrator, c.dt) == (
            self.element,
            self.n_elements,
            self.integrator,
            self.dt,
        )

    def as_dict(self) -> dict:
        return {
            "element": self.element,
            "n_elements": self.n_elements,
            "integrator": self.integrator,
            "dt": self.dt,
            "estimated_error": self.estimated_error,
            "tol": self.tol,
            "met": self.met,
            "quantity": self.quantity,
            "physics": self.physics,
            "estimate": self.estimate.as_dict() if self.estimate else None,
            "cpu_s": self.cpu_s,
            "reference": self.reference,
            "candidates": [c.as_dict() for c in self.candidates],
        }


def requested_tol(tol: float | None, rtol: float | None) -> float:
    """The tolerance a choice reports: ``tol`` (absolute) if given, else ``rtol``."""
    if tol is not None:
        return tol
    assert rtol is not None
    return rtol


def median_cpu(fn: Callable[[], T], repeats: int = 3) -> tuple[float, T]:
    """Median process time of ``fn`` over ``repeats`` runs (one run if the first takes over 0.1 s) and its
    last result."""
    t0 = time.process_time()
    out = fn()
    times = [time.process_time() - t0]
    while len(times) < repeats and times[0] <= 0.1:
        t0 = time.process_time()
        out = fn()
        times.append(time.process_time() - t0)
    return statistics.median(times), out
