"""Gauss–Legendre rules over the reference element: xi in [0, 1], Y in [-h/2, h/2], Z in [-w/2, w/2]."""

from __future__ import annotations

import itertools
import math

import numpy as np


def points_for_degree(degree: int) -> int:
    """The fewest Gauss points that integrate a polynomial of ``degree`` exactly."""
    if degree < 0:
        raise ValueError(f"degree: must be >= 0, got {degree}")
    return max(1, math.ceil((degree + 1) / 2))


def gauss_1d(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and weights of the n-point rule on [-1/2, 1/2] (weights sum to 1)."""
    if n < 1:
        raise ValueError(f"n: a Gauss rule needs at least one point, got {n}")
    x, w = np.polynomial.legendre.leggauss(n)
    return x / 2, w / 2


def tensor_rule(orders: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) as (xi, eta, zeta) with xi in [0, 1] and eta, zeta in [-1/2, 1/2]; weights sum to 1.

    A planar rule (two orders) returns zeta = 0.
    """
    rules = [gauss_1d(n) for n in orders]
    pts, wts = [], []
    for combo in itertools.product(*[range(len(r[0])) for r in rules]):
        p = [rules[k][0][i] for k, i in enumerate(combo)]
        p[0] += 0.5
        while len(p) < 3:
            p.append(0.0)
        pts.append(p)
        wts.append(math.prod(rules[k][1][i] for k, i in enumerate(combo)))
    return np.array(pts), np.array(wts)
