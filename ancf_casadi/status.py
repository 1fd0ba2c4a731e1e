"""How a solve ended: the status every layer reports with, the error that carries it, one corrector's result.

A leaf: it imports nothing from the package, so that the solvers, the results and the applications can
all name a status without importing one another.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np


class Status(enum.Enum):
    CONVERGED = "converged"
    MAX_ITERATIONS = "max_iterations"
    DIVERGED = "diverged"
    NEWTON_FAILED = "newton_failed"
    STEP_TOO_SMALL = "step_too_small"
    SOLVER_ERROR = "solver_error"

    @property
    def message(self) -> str:
        return {
            Status.CONVERGED: "converged to the requested tolerance",
            Status.MAX_ITERATIONS: "stopped at the iteration limit before reaching the tolerance",
            Status.DIVERGED: "diverged (non-finite or growing residual)",
            Status.NEWTON_FAILED: "the Newton iteration of a time step did not converge",
            Status.STEP_TOO_SMALL: "the load step was halved to its minimum without a converged solve",
            Status.SOLVER_ERROR: "the solver reported an error",
        }[self]

    @property
    def ok(self) -> bool:
        return self is Status.CONVERGED


class SolveError(RuntimeError):
    """A solve that did not converge; ``solution`` holds what was reached."""

    def __init__(self, status: Status, detail: str, solution=None):
        super().__init__(f"{status.value}: {status.message}{'; ' + detail if detail else ''}")
        self.status = status
        self.solution = solution


@dataclass(frozen=True)
class StepResult:
    """One corrector solve at a fixed load factor."""

    x: np.ndarray
    status: Status
    iterations: int
    detail: str = ""
    history: tuple[np.ndarray, ...] = ()
    criterion: str = ""  # what accepted a converged solve: "residual", "step", "stalled step" ("" otherwise)
    residual: float = float("nan")  # the scaled residual at the end (units of E I / L^2)
