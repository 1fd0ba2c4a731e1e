"""The planar form of a spatial load (its ``planar()``, :mod:`ancf_casadi.model.loads`): the X–Y components
of a force or an acceleration, M_z of a moment, of its value or of every row of its history.  A load whose
other components are not all zero has no planar form: a ValueError naming its kind."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ancf_casadi.model.history import History

# (the components kept, those that must be zero) of a spatial vector
FORCE = (slice(0, 2), slice(2, 3))
MOMENT = (slice(2, 3), slice(0, 2))


def planar_rows(kind: str, rows, part: tuple[slice, slice]) -> np.ndarray:
    """``rows`` (one per value) cut to the planar components of ``part``; rows that have only those
    already come back as they are."""
    keep, zero = part
    r = np.atleast_2d(np.asarray(rows, dtype=float))
    if r.shape[1] == len(range(3)[keep]):
        return r
    if r.shape[1] != 3 or np.any(r[:, zero] != 0.0):
        shown = r[0].tolist() if len(r) == 1 else r.tolist()
        raise ValueError(f"loads: the {kind!r} load {shown} leaves the X–Y plane; it has no planar form")
    return r[:, keep]


def planar_form(load, part: tuple[slice, slice], scalar: bool = False):
    """``load`` with its ``value`` (a number if ``scalar``) or its ``history`` cut to the planar components."""
    history = getattr(load, "history", None)
    if history is not None:
        rows = planar_rows(load.kind, history.values, part)
        return replace(load, history=History(history.times, tuple(tuple(r) for r in rows.tolist())))
    rows = planar_rows(load.kind, load.value, part)
    return replace(load, value=float(rows[0, 0]) if scalar else tuple(rows[0].tolist()))
