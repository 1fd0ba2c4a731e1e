"""Run-level model parameters of :func:`~.simulate.simulate`: a constant vector or a function of time.

A :class:`RunParams` is immutable and belongs to one run: ``at(t)`` gives the parameter vector of the step
that ends at ``t``, and the time loop hands it to the stepper and the energies as an argument.  The
:class:`~.system.System` is never written: a system shared between runs holds no parameters of a run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RunParams:
    """The parameters of one run: the model's ``default`` vector, or ``fn(t)`` where the run gives one."""

    default: np.ndarray
    fn: Callable[[float], np.ndarray] | None = None

    @classmethod
    def of(cls, params, default: np.ndarray) -> RunParams:
        """Validate ``params`` (None, a vector of ``default.size`` values, or a callable of t)."""
        n = int(default.size)
        if params is None:
            return cls(default)
        if callable(params):
            return cls(default, lambda t: _vector(params(t), n))
        p = _vector(params, n)
        p.flags.writeable = False
        return cls(default, lambda t: p)

    @property
    def given(self) -> bool:
        """Whether the run sets parameters of its own (not the model's defaults)."""
        return self.fn is not None

    def at(self, t: float) -> np.ndarray:
        """The parameter vector for the step that ends at ``t``."""
        return self.default if self.fn is None else self.fn(t)


def _vector(value, n: int) -> np.ndarray:
    p = np.asarray(value, dtype=float).ravel()
    if p.shape != (n,) or not np.all(np.isfinite(p)):
        raise ValueError(f"params: expected {n} finite values (model.parameters), got {value!r}")
    return p
