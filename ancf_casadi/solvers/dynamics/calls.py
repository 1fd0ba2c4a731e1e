"""The one place where the dynamics calls the model's Functions.

Every step Function carries the time ``t`` (the step-end time, or the stage time) and the parameter
vector ``p`` (size ``model.n_params``) as symbolic inputs and hands them to these calls.  The model's
Functions take ``(x, up, lam, mat)`` and ``(x, lam, mat)`` today, so ``t`` and ``p`` stop here; when the
model's Functions take ``(x, up, lam, mat, t, p)`` and ``(x, lam, mat, t, p)``, only this module changes.
The dynamics evaluates the loads at load factor 1.
"""

from __future__ import annotations

import numpy as np


def n_params(model) -> int:
    return int(getattr(model, "n_params", 0))


def default_params(model) -> np.ndarray:
    """The parameter vector used when a run gives none (``model.p_default``, empty today)."""
    return np.asarray(getattr(model, "p_default", np.zeros(0)), dtype=float).ravel()


def residual(model, x, up, mat, t, p):
    """R(x; up, t, p): internal minus external forces over the free coordinates."""
    del t, p
    return model.functions.residual_up(x, up, 1.0, mat)


def tangent(model, x, up, mat, t, p):
    """dR/dx, sparse."""
    del t, p
    return model.functions.tangent_up(x, up, 1.0, mat)


def energy(model, x, up, mat, t, p):
    """(U, W): strain energy and the work of the conservative loads."""
    del t, p
    return model.functions.energy_up(x, up, 1.0, mat)


def static_tangent(model, x, lam, mat, t, p):
    """dR/dx with the model's own supports, at load factor ``lam``."""
    del t, p
    return model.functions.tangent(x, lam, mat)
