"""Assembly: from a model to its global casadi Functions.

This layer owns the mapping of the element kernels over the mesh, the scatter of the element gradients and
Hessians into the free coordinates (:mod:`~ancf_casadi.assembly.scatter`), the loads' work and generalised forces,
the coordinate maps ``u = P x + P_f up``, the consistent mass matrix, and the model's Functions of
``(x, lam, mat, t, p)``: potential, residual, tangent, strain energy and their forms with the supports'
displacements as an input (:mod:`~ancf_casadi.assembly.functions`).  It reads a model through the protocol
:class:`~ancf_casadi.assembly.source.AssemblySource` and imports the kernels and the model's pieces (numbering,
context, mesh), never the model class; the solvers, results and above build on its Functions.
"""
