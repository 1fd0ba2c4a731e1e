"""The checks of a reference that a Curve's points and tangents must pass: their spacing (the nodes count as
equally spaced in arclength) and their turns (a tangent that turns back against its chord folds the curve),
with :class:`GeometryWarning` for what is legal but suspicious."""

from __future__ import annotations

import math
import warnings

import numpy as np


class GeometryWarning(UserWarning):
    """A reference that is legal but suspicious (points unevenly spaced, tangents far from the chords)."""


# A Curve counts its nodes as equally spaced in arclength.  Largest / smallest chord of a straight
# 4-element cable cantilever under a tip force: 1.1 -> tip deflection 0.2 % low, 1.25 -> 1.3 %,
# 1.5 -> 5 %, 2 -> 17 %, 4 -> 70 %.  Beyond SPACING_WARN a warning, beyond SPACING_LIMIT a refusal.
SPACING_WARN = 1.1
SPACING_LIMIT = 1.5
# The angle between a tangent and the chord of its segment: a cubic segment of an arc turning by phi has
# phi / 2.  Beyond TANGENT_WARN_DEG (a segment turning by more than 90 degrees) a warning; at 90 degrees
# or more the tangent turns back against the chord (a fold) and is refused.
TANGENT_WARN_DEG = 45.0
TANGENT_LIMIT_DEG = 90.0
# Without tangents, points whose chords turn by this much or more at a point fold the curve back.
CHORD_TURN_LIMIT_DEG = 135.0


def check_spacing(lengths: np.ndarray) -> None:
    """Refuse (``points``) or warn when the chords are far from equal (the nodes count as equally spaced)."""
    ratio = float(lengths.max() / lengths.min())
    what = (
        f"the longest chord (points {int(np.argmax(lengths))} to {int(np.argmax(lengths)) + 1}) is "
        f"{ratio:.3g} times the shortest (points {int(np.argmin(lengths))} to {int(np.argmin(lengths)) + 1}); "
        "a Curve counts its points as equally spaced in arclength"
    )
    if ratio > SPACING_LIMIT:
        raise ValueError(f"points: {what} (at most {SPACING_LIMIT:g}); respace the points")
    if ratio > SPACING_WARN:
        warnings.warn(f"points: {what}; the reference is distorted", GeometryWarning, stacklevel=4)


def check_turns(chords: np.ndarray, T: np.ndarray, key: str) -> None:
    """Refuse a tangent that turns back against the unit chord of its segment (``key``), warn one far from it."""
    worst, where = 0.0, (0, 0)
    for k, c in enumerate(chords):
        for i in (k, k + 1):
            angle = math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(T[i], c))))))
            if angle >= TANGENT_LIMIT_DEG:
                name = f"{key}[{i}]" if key == "tangents" else key
                raise ValueError(
                    f"{name}: the tangent at point {i} turns back against the chord from point {k} to {k + 1} "
                    f"({angle:.3g} degrees from it; a fold)"
                )
            if angle > worst:
                worst, where = angle, (i, k)
    if worst > TANGENT_WARN_DEG:
        i, k = where
        warnings.warn(
            f"{key}: the tangent at point {i} is {worst:.3g} degrees from the chord from point {k} to {k + 1} "
            f"(more than {TANGENT_WARN_DEG:g}); add points",
            GeometryWarning,
            stacklevel=4,
        )
