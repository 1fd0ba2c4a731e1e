"""The Newton step of the statics as one casadi Function: ``(x, lam, mat, t, p) -> (R, dx)`` with ``K dx = -R``.

Used by :class:`ancf_casadi.solvers.statics.Newton` for its iteration and by
:class:`ancf_casadi.solvers.ipopt.Ipopt` to polish IPOPT's result.
"""

from __future__ import annotations

import casadi as ca

from ancf_casadi.assembly.functions import STATIC_INPUTS
from ancf_casadi.assembly.model import Model


def step_function(model: Model, solver: str, linsol: ca.Linsol | None = None) -> ca.Function:
    """``(x, lam, mat, t, p) -> (R, dx)`` with ``K dx = -R`` by ``solver`` (built once per prepared solver), through
    ``linsol`` if it is for the tangent's pattern."""
    f = model.functions
    if solver == "csparse":
        return f.newton_step
    x, lam, mat, t = ca.MX.sym("x", model.n_free), ca.MX.sym("lam"), ca.MX.sym("mat", 3), ca.MX.sym("t")
    p = ca.MX.sym("p", model.n_params)
    # the ``_up`` Functions at the supports' values, as ``residual`` and ``tangent`` call them: one call level
    # less, so one copy of the tangent's nonzeros less in the work vector (8 bytes per nonzero)
    upv = ca.DM(model.u_fixed[model.fixed])
    R = f.residual_up(x, upv, lam, mat, t, p)
    K = f.tangent_up(x, upv, lam, mat, t, p)
    dx = -(linsol.solve(K, R) if linsol is not None and linsol.sparsity() == K.sparsity() else ca.solve(K, R, solver))
    return ca.Function(f"newton_step_{solver}", [x, lam, mat, t, p], [R, dx], list(STATIC_INPUTS), ["R", "dx"])


def early_linsol(model: Model, solver: str) -> ca.Linsol | None:
    """The factorisation's symbolic analysis on the elastic tangent's pattern, before the model's Functions are
    built: its temporaries (about 10 kB per `ne` element) then do not come on top of theirs.  Used where the
    loads add no entries to the pattern (dead loads); ``None`` for the LU, or where the graphs exist already."""
    if solver != "ldl" or "functions" in vars(model):
        return None
    try:
        return ca.Linsol("newton_linsol", solver, model.scatter.sparsity)
    except RuntimeError:  # a pattern the solver refuses (not symmetric): the solve decides
        return None
