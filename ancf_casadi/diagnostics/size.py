"""Size checks against this machine, before any graph is built.

The estimates are linear models fitted to measured runs (interpreted casadi path, one static solve; the
runs are in ``benchmarks/README.md``, ``bench_static_scaling.py``); they are meant to be right within a
factor of a few, enough to refuse a run that cannot fit and to warn about a long one.  ``MEMORY_PER_ENTRY``
is the peak resident memory per Hessian entry of the largest run (memory grows faster than linearly with the
mesh, so the largest run bounds the smaller ones), ``TIME_PER_ENTRY`` the time of a Newton iteration per
Hessian entry and Gauss point:

* memory: ``BASE_MEMORY + n_elements * MEMORY_PER_ENTRY * n_e**2`` bytes, ``n_e`` the element's
  coordinates (its Hessian block has ``n_e**2`` entries; graphs, maps and factorisations scale with it);
* time: ``n_elements * TIME_PER_ENTRY * n_e**2 * n_gauss`` seconds per Newton iteration, times about
  ``ITERATIONS_PER_STEP`` iterations per load or time step.

Limits: above ``HARD_MEMORY_FRACTION`` of the physical memory the run is refused (``ValueError`` naming
``n_elements``), above ``SOFT_MEMORY_FRACTION`` or an estimated ``SOFT_TIME`` seconds it warns
(:class:`SizeWarning`); more than ``MAX_STEPS`` load steps or ``MAX_TIME_STEPS`` time steps are refused.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass

BASE_MEMORY = 250e6
MEMORY_PER_ENTRY = 1100.0
TIME_PER_ENTRY = 4e-8
ITERATIONS_PER_STEP = 6
HARD_MEMORY_FRACTION = 0.8
SOFT_MEMORY_FRACTION = 0.3
SOFT_TIME = 60.0
MAX_STEPS = 1_000_000
MAX_TIME_STEPS = 10_000_000
FALLBACK_MEMORY = 8e9


class SizeWarning(UserWarning):
    """A run that fits this machine but will be slow or large."""


@dataclass(frozen=True)
class SizeEstimate:
    n_elements: int
    n_coordinates: int
    memory_bytes: float
    seconds: float
    machine_memory_bytes: float

    def summary(self) -> str:
        return (
            f"{self.n_elements} elements, {self.n_coordinates} coordinates: about "
            f"{self.memory_bytes / 1e9:.2g} GB of {self.machine_memory_bytes / 1e9:.3g} GB and "
            f"{self.seconds:.2g} s"
        )


def machine_memory() -> float:
    """Physical memory of this machine in bytes (``FALLBACK_MEMORY`` where it cannot be read)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return FALLBACK_MEMORY


def estimate(model, load_steps: int = 1, time_steps: int = 0) -> SizeEstimate:
    """Estimated peak memory and time of a static solve in ``load_steps`` steps, or of ``time_steps``
    implicit time steps, from the mesh alone (nothing is built)."""
    el = model.beam.element
    n_el = model.beam.n_elements
    entries = el.n_dofs**2
    n_gauss = math.prod(el.quadrature)
    memory = BASE_MEMORY + n_el * MEMORY_PER_ENTRY * entries
    per_iteration = n_el * TIME_PER_ENTRY * entries * n_gauss
    steps = max(int(load_steps), 0) + max(int(time_steps), 0)
    seconds = per_iteration * ITERATIONS_PER_STEP * max(steps, 1)
    return SizeEstimate(n_el, model.dofs.n_dofs, memory, seconds, machine_memory())


def check_size(model, load_steps: int = 1, time_steps: int = 0) -> SizeEstimate:
    """Refuse (``ValueError``) a run that cannot fit this machine, warn (:class:`SizeWarning`) about a large or
    long one; returns the estimate."""
    if load_steps > MAX_STEPS:
        raise ValueError(f"steps: {load_steps} load steps is above the limit of {MAX_STEPS}")
    if time_steps > MAX_TIME_STEPS:
        raise ValueError(
            f"dt: {time_steps} time steps is above the limit of {MAX_TIME_STEPS}; use a larger dt or a shorter t_end"
        )
    est = estimate(model, load_steps, time_steps)
    if est.memory_bytes > HARD_MEMORY_FRACTION * est.machine_memory_bytes:
        raise ValueError(
            f"n_elements: {est.summary()}, more than {HARD_MEMORY_FRACTION:.0%} of this machine's memory; "
            "use fewer elements"
        )
    if est.memory_bytes > SOFT_MEMORY_FRACTION * est.machine_memory_bytes or est.seconds > SOFT_TIME:
        warnings.warn(f"n_elements: a large run, {est.summary()}", SizeWarning, stacklevel=3)
    return est
