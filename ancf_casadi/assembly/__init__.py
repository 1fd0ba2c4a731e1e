"""Assembly: from a model to its global casadi Functions.

This layer owns the mapping of the element kernels over the mesh, the scatter of the element gradients and
Hessians into the free coordinates (:mod:`~ancf_casadi.assembly.scatter`), the loads' work and generalised forces,
the coordinate maps ``u = P x + P_f up``, the consistent mass matrix, and the model's Functions of
``(x, lam, mat, t, p)``: potential, residual, tangent, strain energy and their forms with the supports'
displacements as an input (:mod:`~ancf_casadi.assembly.functions`).  Its top is
:class:`~ancf_casadi.assembly.model.Model`: the user's definition — beam, material, supports, loads — validated on
construction, its coordinates partitioned into free and supported ones, and its ``functions``, ``scatter`` and
``mass`` built here.  The builders read a model through the protocol
:class:`~ancf_casadi.assembly.source.AssemblySource` and never import the model class, so the layer has no
cycle; it imports the kernels and the model's pieces (numbering, context, mesh), and the solvers, results and
above build on its Functions.
"""
