"""Run-level model parameters of :func:`~.simulate.simulate`: a constant vector or a function of time.

The steppers read the system's parameter vector (``System.p_default``; the alpha family keeps it in its
step Function's input buffer, set once).  :class:`RunParams` sets both to ``p(t)`` before each step and
puts the defaults back when the run ends, so a :class:`~.system.System` shared between runs keeps no
parameters of a run.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ancf_casadi.solvers.dynamics.base import NewtonFunctions


class RunParams:
    """The parameters of one run: ``at(t)`` makes them current for the step that ends at ``t``."""

    def __init__(self, system, fn: Callable[[float], np.ndarray] | None):
        self.system, self.fn = system, fn
        self.default = system.p_default
        fns = getattr(system.stepper, "functions", None)
        self._buffer = None
        if isinstance(fns, NewtonFunctions) and "p" in fns.function.name_in():
            self._buffer = fns.full.args[fns.function.index_in("p")]
        self._saved = None if self._buffer is None else self._buffer.copy()

    @classmethod
    def of(cls, params, system) -> RunParams:
        """Validate ``params`` (None, a vector of ``system.n_params`` values, or a callable of t)."""
        n = system.n_params
        if params is None:
            return cls(system, None)
        if callable(params):
            return cls(system, lambda t: _vector(params(t), n))
        p = _vector(params, n)
        return cls(system, lambda t: p)

    def at(self, t: float) -> None:
        if self.fn is None:
            return
        p = self.fn(t)
        self.system.p_default = p
        if self._buffer is not None:
            self._buffer[...] = p

    def restore(self) -> None:
        if self.fn is None:
            return
        self.system.p_default = self.default
        if self._buffer is not None:
            self._buffer[...] = self._saved


def _vector(value, n: int) -> np.ndarray:
    p = np.asarray(value, dtype=float).ravel()
    if p.shape != (n,) or not np.all(np.isfinite(p)):
        raise ValueError(f"params: expected {n} finite values (model.parameters), got {value!r}")
    return p
