"""The integrator and step of a dynamic model chosen to a tolerance on the tip history (rule 5 of
:mod:`ancf_casadi.selection.models`): each integrator's step is halved until the step-doubling estimate of the
coarser run of a pair meets the tolerance; the cheapest integrator and step win."""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from ancf_casadi.assembly.model import Model
from ancf_casadi.selection.estimate import Estimate, step_doubling
from ancf_casadi.selection.records import SAFETY, Candidate, Choice, median_cpu, requested_tol


def step_candidates(model: Model, integrator, t_end: float, dt: float, tol, rtol, min_dt: float, repeats: int):
    """Halve ``dt`` until the step-doubling estimate of the coarser run of a pair meets the tolerance; yields
    (Candidate, Estimate), the candidate being the coarser run (see
    :func:`ancf_casadi.selection.estimate.step_doubling`: its estimate is the robust one)."""
    from ancf_casadi.solvers.dynamics import simulate

    def run(h):
        return simulate(model, integrator, t_end=t_end, dt=h)

    el, n = model.beam.element.name, model.beam.n_elements
    cpu_c, coarse = median_cpu(lambda: run(dt), repeats)
    h = dt
    while h / 2 >= min_dt * (1 - 1e-9):
        cpu_f, fine = median_cpu(partial(run, h / 2), repeats)
        if not (coarse.ok and fine.ok):
            yield Candidate(el, n, integrator.name, h, math.inf, cpu_c, False), None
        else:
            a, b = coarse.point_history(), fine.point_history()[::2]
            k = min(len(a), len(b))
            scale = float(np.max(np.abs(b - b[0])))
            est = step_doubling(a[:k], b[:k], integrator.order, h, scale=scale, refers_to="coarse")
            limit = tol if tol is not None else rtol * est.scale
            yield Candidate(el, n, integrator.name, h, est.estimated_error, cpu_c,
                            est.estimated_error <= SAFETY * limit), est  # fmt: skip
        coarse, cpu_c, h = fine, cpu_f, h / 2


def choose_dynamic(template: Model, tol, rtol, t_end: float, dt: float, integrators, min_dt: float, repeats: int):
    from ancf_casadi.solvers.dynamics import BDF2, GeneralizedAlpha, RadauIIA, simulate

    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end: must be a positive number, got {t_end!r}")
    if not (isinstance(dt, (int, float)) and 0 < dt <= t_end):
        raise ValueError(f"dt: must lie in (0, t_end], got {dt!r}")
    integrators = integrators or (GeneralizedAlpha(0.8), BDF2(), RadauIIA())
    candidates: list[Candidate] = []
    best: tuple[Candidate, Estimate, object] | None = None
    for integ in integrators:
        for cand, est in step_candidates(template, integ, t_end, dt, tol, rtol, min_dt, repeats):
            candidates.append(cand)
            if cand.meets:
                if best is None or cand.cpu_s < best[0].cpu_s:
                    best = (cand, est, integ)
                break
            if best is not None and cand.cpu_s > best[0].cpu_s:
                break
    ref_cpu, _ = median_cpu(lambda: simulate(template, GeneralizedAlpha(0.8), t_end=t_end, dt=1e-3), 1)
    reference = {"integrator": "generalized_alpha", "dt": 1e-3, "cpu_s": ref_cpu}
    el, n = template.beam.element.name, template.beam.n_elements
    name = "tip history"
    bound = requested_tol(tol, rtol)
    if best is None:
        last = min(candidates, key=lambda c: c.estimated_error)
        return Choice(el, n, last.integrator, last.dt, last.estimated_error, bound, name, template, None,
                      tuple(candidates), reference, met=False)  # fmt: skip
    cand, est, _ = best
    reference["saving"] = ref_cpu / cand.cpu_s if cand.cpu_s > 0 else math.inf
    return Choice(el, n, cand.integrator, cand.dt, cand.estimated_error, bound, name, template, est,
                  tuple(candidates), reference)  # fmt: skip
