"""How the studies' models are evaluated: compiled libraries where the disk cache holds them, interpreted
otherwise; compiling itself is asked for, since it costs about 1060 s of CPU once per machine.

``ANCF_CASADI_STUDIES_COMPILE`` chooses: ``cached`` (default) load what the cache holds and compile nothing
(a first run on a fresh machine is not slowed down by compiles), ``1`` compile what is missing (once; later
runs load it), ``0`` interpreted.  ``shen``
(5 x 5 x 5 Gauss points in 3D) stays interpreted: its Gauss-point energy compiles for more than 300 s at
-O1 (its -O2 compile did not finish in 600 s), and its tangent is pre-integrated
(:mod:`ancf_casadi.kernels.preintegration`), which interpreted already runs 12x faster than the Gauss-point Hessian.
"""

from __future__ import annotations

import os

from ancf_casadi.kernels.compiled import CompileOptions

ENV = "ANCF_CASADI_STUDIES_COMPILE"
INTERPRETED_ELEMENTS = frozenset({"shen"})


def options(element: str) -> CompileOptions | None:
    """The ``Model.compiled`` of a study model of ``element``."""
    mode = os.environ.get(ENV, "cached").strip().lower()
    if mode not in ("1", "0", "cached"):
        raise ValueError(f"{ENV}: must be 1, 0 or cached, got {mode!r}")
    if mode == "0" or element in INTERPRETED_ELEMENTS:
        return None
    return CompileOptions(cached_only=mode == "cached")
