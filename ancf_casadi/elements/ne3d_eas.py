"""NE-3D with enhanced assumed strains (EAS): the paper's 36 coordinates without its 3D Poisson locking.

Eq. 28 cannot represent the anticlastic strains of bending: eps_z linear in Y (bending about Z) and eps_y
linear in Z (bending about Y).  Four internal parameters per element add exactly these modes,
``eps_z += Y (a1 (1 - xi) + a2 xi)`` and ``eps_y += Z (a3 (1 - xi) + a4 xi)``, and are condensed at element
level in closed form (the energy is quadratic in them).  No extra nodal coordinate, rigid-motion
invariant, and the thick-beam behaviour of NE-3D otherwise unchanged.
"""

from dataclasses import replace

from ancf_casadi.elements.ne3d import NE3D
from ancf_casadi.kernels.energies import EnhancedMode, enhanced_strain

NE3D_EAS = replace(
    NE3D,
    name="ne3d_eas",
    label="NE-3D-EAS",
    description="spatial NE with 4 condensed enhanced strains (anticlastic eps_z(Y), eps_y(Z)): no Poisson locking",
    element_energy=enhanced_strain(
        EnhancedMode("eps_z", "Y", 0),
        EnhancedMode("eps_z", "Y", 1),
        EnhancedMode("eps_y", "Z", 0),
        EnhancedMode("eps_y", "Z", 1),
    ),
)
