"""Spin-up beam (paper Table 8, Figs. 18–19): a constant moment of 50 N m at the pinned end.

L = 1, h = 0.01, w = 0.1 m, rho = 7800, E = 2e8, nu = 0.3.  Read literally, the moment acts on the root
section of a pinned beam (the rotation potential of r_X at X = 0): it bends the root hard (radius of a few
centimetres, strains of about 15 %), and the trajectory is hard to converge in time step.  Reproduced as
stated for Pat–Sh and NE (and the others), 0.5 s, generalized-alpha rho_inf = 0.8, dt = 1e-3; the summary
gives NE's step and mesh convergence.  The well-posed classic is ``spinup_prescribed``.

NE-ANS (the assumed transverse strain) fails its Newton solve at t = 17 ms at this step (at 6 ms in the
per-step loop, whose full Newton iteration gives up earlier than the chunks' refreshed one): its assumed eps_y,
sampled at the nodes, does not follow a root bent to a radius of a few centimetres.  That failure is part of
the result: the figure marks where the run stopped, the summary gives its status, and the command line
reports it without failing the study.
"""

from __future__ import annotations

from pathlib import Path

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import GeneralizedAlpha

from . import _dynamics as dyn
from ._cli import study_main

NAME = "spinup"
EXPECTED_FAILURES = "NE-ANS cannot follow the root bent by the literal moment (see the module documentation)"
TITLE = "Spin-up beam under a 50 N m moment at the pinned end (Table 8, Figs. 18-19)"
COLUMNS = dyn.COLUMNS
ARGS = (2e8, 0.3, 7800.0)


def build(element: str, n: int = 10) -> ac.Model:
    return dyn.model(element, n, 1.0, 0.01, 0.1, ARGS, [ac.Pin(0.0)], [ac.PointMoment(0.0, 50.0)])


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_end = 0.05 if fast else 0.5
    elements = ("patsh", "ne") if fast else dyn.PLANAR
    integ = GeneralizedAlpha(0.8)
    models = dyn.Reuse(build)
    trajs = dyn.run_elements(models, elements, integ, t_end, 1e-3, progress, "spin-up")
    summary = {"elements": dyn.summary_of(trajs)}
    if not fast:
        ref = models.simulate("ne", integ, t_end=t_end, dt=1.25e-4, store_every=8)
        summary.update(dyn.convergence(models, integ, t_end, ref, dts=(2e-3, 1e-3, 5e-4, 2.5e-4)))
        summary["step_reference"] = "NE, 10 elements, generalized-alpha, dt = 1.25e-4"
    return {"trajectories": trajs, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    return dyn.save_trajectories(NAME, out_dir, results["trajectories"], results["summary"], "spin-up")


def headline(results: dict) -> str:
    return dyn.headline(results)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
