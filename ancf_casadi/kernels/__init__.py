"""Kernels: everything about one element, independent of any mesh.

This layer owns the element as data (its named nodal coordinates and shape functions,
:mod:`~ancf_casadi.kernels.element`, :mod:`~ancf_casadi.kernels.shapes`, :mod:`~ancf_casadi.kernels.coordinates`),
the quadrature over the reference element, the displacement fields a quadrature point offers, the material laws
and strain energy densities, and the element kernel built from them: the strain energy of one element with its
gradient and Hessian as casadi Functions of ``(u_e, geom, mat)``, integrated at Gauss points or pre-integrated
(:mod:`~ancf_casadi.kernels.kernel`, :mod:`~ancf_casadi.kernels.preintegration`), optionally compiled to C
(:mod:`~ancf_casadi.kernels.compiled`); plus the small dense linear algebra helpers (:mod:`~ancf_casadi.kernels.blas`).
It imports no other layer of the package: the elements (:mod:`ancf_casadi.elements`) declare themselves with it,
and the model and the assembly map its kernels over a mesh.
"""
