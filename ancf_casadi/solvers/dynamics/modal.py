"""Modal analysis of the linearised model: the highest natural frequency (for step limits)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ancf_casadi.solvers.dynamics import calls

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


def highest_frequency(model: Model) -> float:
    """omega_max (rad/s) of the model linearised at the reference: generalised eigenvalues of K and M."""
    x0 = np.zeros(model.n_free)
    K = np.array(ca.densify(calls.static_tangent(model, x0, 0.0, model.mat, 0.0, calls.default_params(model))))
    M = np.array(ca.densify(model.mass_blocks[0]))
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    w2 = np.linalg.eigvalsh(Li @ K @ Li.T)
    return float(math.sqrt(max(w2.max(), 0.0)))
