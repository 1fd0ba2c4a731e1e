"""Model: the definition of a problem, without graphs or solver state.

This layer owns the meshed beam and its reference geometry (:mod:`~ancf_casadi.model.mesh`,
:mod:`~ancf_casadi.model.geometry`), structures of members and joints (:mod:`~ancf_casadi.model.structure`), the
numbering of the nodal coordinates (:mod:`~ancf_casadi.model.dofs`), supports, loads and their histories, rigid
hubs, the context through which loads and supports contribute to the graphs (:mod:`~ancf_casadi.model.context`),
and the centreline interpolation of a state: points, rotations, section frames (:mod:`~ancf_casadi.model.points`,
:mod:`~ancf_casadi.model.rotation`, :mod:`~ancf_casadi.model.frames`).  :class:`~ancf_casadi.model.model.Model`
gathers them, validates all input on construction and partitions the coordinates into free and supported ones.
Its modules import only the kernels and the elements, except :mod:`~ancf_casadi.model.model`, whose
``functions``, ``scatter`` and ``mass`` are built by the assembly.
"""
