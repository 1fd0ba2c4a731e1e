"""Load histories: piecewise linear functions of the (symbolic) time."""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class History:
    """A piecewise linear function of time from rows ``(t_k, v_k)`` (``t_k`` increasing), held at its first
    and last value outside the table.  ``values`` has one row of ``size`` numbers per time."""

    times: tuple[float, ...]
    values: tuple[tuple[float, ...], ...]

    @classmethod
    def parse(cls, rows, size: int | None = None, name: str = "history") -> History:
        """Rows ``[[t0, v0], [t1, v1], ...]`` with ``v`` a number (size 1) or a vector of ``size`` numbers
        (default: the size of the first row's value)."""
        if isinstance(rows, History):
            rows = [(t, v) for t, v in zip(rows.times, rows.values, strict=True)]
        try:
            rows = list(rows)
        except TypeError:
            raise ValueError(f"{name}: must be a list of rows [t, value], got {rows!r}") from None
        if not rows:
            raise ValueError(f"{name}: needs at least one row [t, value]")
        times: list[float] = []
        values: list[tuple[float, ...]] = []
        for k, row in enumerate(rows):
            try:
                t, v = row
                t = float(t)
                v = np.asarray(v, dtype=float).ravel()
            except (TypeError, ValueError):
                raise ValueError(f"{name}: row {k} must be [t, value], got {row!r}") from None
            size = v.size if size is None else size
            if v.size != size:
                raise ValueError(f"{name}: row {k} needs a value of {size} component(s), got {v.size}")
            if not (math.isfinite(t) and np.all(np.isfinite(v))):
                raise ValueError(f"{name}: row {k} must be finite, got {row!r}")
            if times and t <= times[-1]:
                raise ValueError(f"{name}: times must increase, row {k} has t = {t} after {times[-1]}")
            times.append(t)
            values.append(tuple(float(a) for a in v))
        return cls(tuple(times), tuple(values))

    def __call__(self, t):
        """The value at ``t`` (a column; symbolic if ``t`` is): v_0 + sum_k slope_k (clip(t, t_k, t_k+1) - t_k)."""
        v = np.asarray(self.values, dtype=float)
        out = ca.DM(v[0])
        for k in range(len(self.times) - 1):
            t0, t1 = self.times[k], self.times[k + 1]
            out = out + ca.DM((v[k + 1] - v[k]) / (t1 - t0)) * (ca.fmin(ca.fmax(t, t0), t1) - t0)
        return out

    def nonzero(self) -> np.ndarray:
        """Which components are not zero at every row."""
        return np.any(np.asarray(self.values) != 0.0, axis=0)
