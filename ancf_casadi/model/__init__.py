"""Model: the definition of a problem, without graphs or solver state.

This layer owns the meshed beam and its reference geometry (:mod:`~ancf_casadi.model.mesh`,
:mod:`~ancf_casadi.model.geometry`), structures of members and joints (:mod:`~ancf_casadi.model.structure`), the
numbering of the nodal coordinates (:mod:`~ancf_casadi.model.dofs`), supports, loads and their histories, rigid
hubs, the context through which loads and supports contribute to the graphs (:mod:`~ancf_casadi.model.context`),
and the centreline interpolation of a state: points, rotations, section frames (:mod:`~ancf_casadi.model.points`,
:mod:`~ancf_casadi.model.rotation`, :mod:`~ancf_casadi.model.frames`).  Its modules import only the kernels
and the elements.  :class:`~ancf_casadi.assembly.model.Model`, one layer up, gathers these pieces with the
Functions the assembly builds of them.
"""
