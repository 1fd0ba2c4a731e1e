"""Diagnostics: pure functions on a model or a solution, used before any graph is built or after a solve.

* :mod:`.supports` — rigid-body motions that the supports leave free (a static solve would be singular);
* :mod:`.size` — estimated memory and time against this machine, with a refusal and a warning limit;
* :mod:`.precision` — the round-off floor of the scaled residual against the mesh (double precision);
* :mod:`.sanity` — a result's largest strain, its stability and plain-word warnings;
* :mod:`.scaling` — the scaled units of a static problem, which the solvers share;
* :mod:`.extended` — the planar cable's element energy in extended precision, and which models it covers.

They import the model, the kernels and the assembly, never a solver or a result.
"""

from ancf_casadi.diagnostics.precision import (
    MAX_FLOOR,
    MAX_FLOOR_REFINED,
    WARN_FLOOR,
    check_precision,
    roundoff_estimate,
)
from ancf_casadi.diagnostics.sanity import (
    DENSE_LIMIT,
    STRAIN_LIMIT,
    STRETCH_LIMIT,
    Sanity,
    assess,
    assess_state,
    max_strain,
    stability,
)
from ancf_casadi.diagnostics.size import SizeEstimate, SizeWarning, check_size, estimate, machine_memory
from ancf_casadi.diagnostics.supports import SupportWarning, check_supports, free_rigid_motions, rigid_modes

__all__ = [
    "DENSE_LIMIT",
    "MAX_FLOOR",
    "MAX_FLOOR_REFINED",
    "WARN_FLOOR",
    "STRAIN_LIMIT",
    "STRETCH_LIMIT",
    "Sanity",
    "SizeEstimate",
    "SizeWarning",
    "SupportWarning",
    "assess",
    "assess_state",
    "check_precision",
    "check_size",
    "check_supports",
    "estimate",
    "free_rigid_motions",
    "machine_memory",
    "max_strain",
    "rigid_modes",
    "roundoff_estimate",
    "stability",
]
