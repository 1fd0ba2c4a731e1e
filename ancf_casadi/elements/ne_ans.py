"""NE with assumed natural strains: the paper's kinematics without its large-rotation locking.

Same 16 coordinates and shape functions as ``ne``; in the energy, the transverse normal strain eps_y is
sampled at the two nodes and interpolated linearly along the element (the other strains are integrated
fully; sampling gamma_xy at one or two stations as well leaves spurious zero-energy modes and did not
improve the elastica).  At a node r_Y is a nodal value, so eps_y there is exact however far the
section has rotated, whereas inside the element the linear interpolation of two rotated r_Y vectors
shortens them (|r_Y| ~ cos(dtheta / 2)) and the full-integration element pays transverse strain energy
for pure bending.  Poisson's coupling through the height (eps_y linear in Y at each node) is kept, so the
element keeps NE's behaviour in thick beams (Tables 2, 3, 5).
"""

from dataclasses import replace

from ancf_casadi.elements.ne import NE
from ancf_casadi.kernels.energies import AssumedStrain, assumed_strain

NE_ANS = replace(
    NE,
    name="ne_ans",
    label="NE-ANS",
    description="NE with an assumed eps_y sampled at the nodes: far less thickness locking when sections rotate",
    energy_density=assumed_strain(AssumedStrain("eps_y", (0.0, 1.0))),
)
