"""The one place where the dynamics calls the model's Functions.

Every step Function carries the time ``t`` (the step-end time, or the stage time) and the parameter
vector ``p`` (size ``model.n_params``) as symbolic inputs and hands them to the model's Functions
``(x, up, lam, mat, t, p)`` and ``(x, lam, mat, t, p)``, so loads with a time history and loads scaled by
named parameters (controls) enter every integrator's step.  The dynamics evaluates the loads at load
factor 1.
"""

from __future__ import annotations

import numpy as np


def n_params(model) -> int:
    return int(model.n_params)


def default_params(model) -> np.ndarray:
    """The parameter vector used when a run gives none (``model.p_default``)."""
    return np.asarray(model.p_default, dtype=float).ravel()


def residual(model, x, up, mat, t, p):
    """R(x; up, t, p): internal minus external forces over the free coordinates."""
    return model.functions.residual_up(x, up, 1.0, mat, t, p)


def tangent(model, x, up, mat, t, p):
    """dR/dx, sparse."""
    return model.functions.tangent_up(x, up, 1.0, mat, t, p)


def energy(model, x, up, mat, t, p):
    """(U, W): strain energy and the work of the conservative loads."""
    return model.functions.energy_up(x, up, 1.0, mat, t, p)


def static_tangent(model, x, lam, mat, t, p):
    """dR/dx with the model's own supports, at load factor ``lam``."""
    return model.functions.tangent(x, lam, mat, t, p)
