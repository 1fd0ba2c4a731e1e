"""Cantilever under gravity (paper Table 6, Figs. 12–13): tip x and y against time for every element.

L = 1, h = w = 0.1 m, rho = 5000, E = 5e7, nu = 0.3; clamped (paper clamp), released from the straight
position under gravity.  Generalized-alpha (rho_inf = 0.8), dt = 1e-3, 10 elements, 1 s.  Independent
reference: NE with the trapezoidal rule (Newmark) at dt = 1e-4; the summary has NE's mesh and step
convergence, and Radau IIA (order 5) at dt = 1e-3 against the same reference: the second-order schemes'
phase error on the third and fourth bending modes (omega h ~ 0.2-0.4) keeps them about 1.3e-4 m off after
1 s at dt = 1e-3, where Radau IIA stays within 1e-5 m at four times the cost.

``shen`` runs interpreted (its 5 x 5 x 5 Gauss-point Hessian costs about 20 ms a call) with modified Newton: the
Jacobian is reused while the iteration contracts fast, 2.3x less CPU; over the second its trajectory agrees
with full Newton's to 5e-10 m at the tip and 2e-10 in relative energy (the summary's Newton iterations count
the cheap iterations: 5309 against 2000).
"""

from __future__ import annotations

from pathlib import Path

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, Newmark, RadauIIA

from . import _dynamics as dyn
from ._cli import study_main

NAME = "cantilever_gravity"
TITLE = "Cantilever under gravity (Table 6, Figs. 12-13)"
COLUMNS = dyn.COLUMNS
ARGS = (5e7, 0.3, 5000.0)
MODIFIED_NEWTON = ("shen",)  # the elements whose Jacobian is dear (see the module documentation)


def build(element: str, n: int = 10) -> ac.Model:
    return dyn.model(element, n, 1.0, 0.1, 0.1, ARGS, [ac.Clamp(0.0, "paper")], [ac.Gravity((0.0, -9.81))])


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_end = 0.1 if fast else 1.0
    elements = ("omsh", "ne") if fast else (*dyn.PLANAR, "shen")
    integ = GeneralizedAlpha(0.8)
    models = dyn.Reuse(build)
    trajs = dyn.run_elements(models, elements, integ, t_end, 1e-3, progress, "cantilever", 1, MODIFIED_NEWTON)
    summary = {"elements": dyn.summary_of(trajs)}
    ref = models.simulate("ne", Newmark(), t_end=t_end, dt=1e-4, store_every=10)
    summary["reference"] = "NE, 10 elements, Newmark trapezoidal, dt = 1e-4"
    summary["ne_vs_reference_max_tip_m"] = dyn.tip_difference(trajs["ne"], ref)
    radau = models.simulate("ne", RadauIIA(), t_end=t_end, dt=1e-3)
    summary["ne_radau_iia_dt_1e-3_vs_reference_max_tip_m"] = dyn.tip_difference(radau, ref)
    summary["wall_s_generalized_alpha_vs_radau_iia"] = [trajs["ne"].wall_s, radau.wall_s]
    if not fast:
        summary.update(dyn.convergence(models, integ, t_end, ref, dts=(4e-3, 2e-3, 1e-3, 5e-4)))
    return {"trajectories": trajs, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    return dyn.save_trajectories(NAME, out_dir, results["trajectories"], results["summary"], "cantilever")


def headline(results: dict) -> str:
    return dyn.headline(results)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
