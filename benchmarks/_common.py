"""Shared helpers of the benchmarks: interleaved timing with medians, and the compiled model path.

The machine these run on may be shared: every comparison interleaves its candidates inside each
repetition and reports medians, so that a burst of load hits both sides and the ratios stay meaningful.
"""

from __future__ import annotations

import dataclasses
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
# the benchmarks choose the path of every model themselves: the studies' builders start interpreted here
os.environ.setdefault("ANCF_CASADI_STUDIES_COMPILE", "0")

import ancf_casadi as ac
from ancf_casadi.kernels.compiled import CompiledKernel, CompileOptions, compile_kernel
from ancf_casadi.kernels.kernel import element_kernel
from ancf_casadi.solvers.dynamics import GeneralizedAlpha


def per_call(fn: Callable[[], object], min_s: float = 0.1, max_calls: int = 100000) -> float:
    """Seconds per call of ``fn``: called repeatedly for at least ``min_s`` (one call if it is slower)."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    n = max(1, min(max_calls, int(min_s / max(first, 1e-9))))
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def interleaved(candidates: dict[str, Callable[[], float]], repeats: int) -> dict[str, float]:
    """Median over ``repeats`` of each candidate's measurement, the candidates taking turns each repetition."""
    samples: dict[str, list[float]] = {k: [] for k in candidates}
    for _ in range(repeats):
        for k, fn in candidates.items():
            samples[k].append(fn())
    return {k: statistics.median(v) for k, v in samples.items()}


def law_of(element: str) -> ac.Law:
    return ac.Law.ISOTROPIC if ac.get_element(element).dim == 3 else ac.Law.PLANE_STRESS


def compiled_kernel_of(element: str, options: CompileOptions | None = None) -> CompiledKernel:
    el = ac.get_element(element)
    return compile_kernel(element_kernel(el, law_of(element)), options)


def compiled(model: ac.Model, options: CompileOptions) -> ac.Model:
    """``model`` on the compiled path (``Model(compiled=options)``): its element kernels compiled and mapped,
    and the alpha-family / BDF2 dynamic step compiled as a whole (:class:`ancf_casadi.solvers.dynamics.System`)."""
    return dataclasses.replace(model, compiled=options)


class KernelOnlyAlpha(GeneralizedAlpha):
    """Generalized-alpha whose step is not compiled as a whole: on a compiled model the step graph calls the
    compiled kernels and solves with the sparse LU outside them (the "kernel compiled" variant)."""

    compiles_step = False
