"""A fixed-step run that splits a step whose Newton iteration fails: two half steps landing at the same
time, recursively, at most ``halvings`` times (``simulate(..., halvings=k)``: the step shrinks to at most
``dt / 2**k``).  The stored grid stays the run's own; the split steps are counted.  Off by default, so a
fixed-step run that fails says so (the stability study's point); an adaptive run halves its step itself.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ancf_casadi.solvers.dynamics.base import Newton, State, Step
from ancf_casadi.solvers.dynamics.protocols import Stepper
from ancf_casadi.status import Status

MAX_HALVINGS = 10


def check_halvings(halvings) -> int:
    if isinstance(halvings, bool) or not isinstance(halvings, int) or not 0 <= halvings <= MAX_HALVINGS:
        raise ValueError(f"halvings: must be an integer in [0, {MAX_HALVINGS}], got {halvings!r}")
    return halvings


def split_step(
    stepper: Stepper, state: State, h: float, newton: Newton, halvings: int, p: np.ndarray | None = None
) -> tuple[Step, int]:
    """One step of ``h`` from ``state`` with the parameters ``p``; where Newton fails, two of ``h / 2`` (each
    split again while ``halvings`` allows, the parameters held).  Returns the step (the last state, the
    iterations of every attempt) and the number of splits made."""
    step = stepper.step(state, h, newton, p)
    if step.state is not None or step.status is not Status.NEWTON_FAILED or halvings <= 0:
        return step, 0
    spent, splits, st = step.iterations, 1, state
    for _ in range(2):
        half, more = split_step(stepper, st, h / 2, newton, halvings - 1, p)
        spent += half.iterations
        splits += more
        if half.state is None:
            detail = f"{half.detail} (after halving the step {halvings} times)" if more == 0 else half.detail
            return replace(half, iterations=spent, detail=detail), splits
        st = half.state
    return Step(st, Status.CONVERGED, spent, None, ""), splits
