"""Integrators by name, and their construction from plain options (a scene's analysis table)."""

from __future__ import annotations

import math
from typing import Any

from ancf_casadi.solvers.dynamics.alpha import HHT, GeneralizedAlpha, Newmark
from ancf_casadi.solvers.dynamics.bdf2 import BDF2
from ancf_casadi.solvers.dynamics.radau import RadauIIA
from ancf_casadi.solvers.dynamics.rk4 import RK4

INTEGRATORS: dict[str, Any] = {
    "generalized_alpha": GeneralizedAlpha,
    "hht": HHT,
    "newmark": Newmark,
    "bdf2": BDF2,
    "radau_iia": RadauIIA,
    "rk4": RK4,
}


def integrator_options() -> set[str]:
    """Every option key of every registered integrator."""
    return {key for cls in INTEGRATORS.values() for key in cls.options}


def integrator_from_options(name: str, options: dict | None = None):
    """The integrator ``name`` with the given options (a subset of its class's ``options``).

    Raises ValueError starting with the offending key: ``integrator`` for an unknown name, the option's
    name for an option the integrator does not take or a value it rejects."""
    options = {} if options is None else dict(options)
    if name not in INTEGRATORS:
        raise ValueError(f"integrator: unknown integrator {name!r}; known: {', '.join(INTEGRATORS)}")
    cls = INTEGRATORS[name]
    for key, value in options.items():
        if key not in cls.options:
            raise ValueError(f"{key}: not an option of integrator {name!r}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{key}: must be a finite number, got {value!r}")
    return cls(**{key: float(value) for key, value in options.items()})
