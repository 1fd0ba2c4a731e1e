"""Solvers: from a model's Functions to solutions.

This layer owns the static solvers (:mod:`~ancf_casadi.solvers.statics`: Newton with load stepping and
:mod:`~ancf_casadi.solvers.ipopt`: energy minimisation with IPOPT, both on the assembled residual and sparse
tangent; the shared Newton step in :mod:`~ancf_casadi.solvers.newton_step` and the refined step of long cable
meshes in :mod:`~ancf_casadi.solvers.refine`), load-path continuation through limit points
(:mod:`~ancf_casadi.solvers.continuation`) and the implicit dynamics (:mod:`ancf_casadi.solvers.dynamics`: the
integrators, each a class in its registry, and ``simulate``).  Solvers import the assembly, the diagnostics
and the results they build; nothing below imports a solver.
"""
