"""Model selection: the element, mesh, integrator and step that meet a tolerance on a quantity of interest.

This layer owns the a posteriori estimates (:mod:`~ancf_casadi.selection.estimate`: Richardson over meshes,
step doubling), the physics a candidate is rated against (:mod:`~ancf_casadi.selection.model_error`), the
candidates as the user's model with element and mesh changed (:mod:`~ancf_casadi.selection.remesh`), the records
of a choice (:mod:`~ancf_casadi.selection.records`), and the static and dynamic choices themselves
(:mod:`~ancf_casadi.selection.models`: ``choose_model``; :mod:`~ancf_casadi.selection.steps`).  It runs the
solvers and imports nothing above them.
"""
