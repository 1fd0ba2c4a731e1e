"""Beam pendulum (paper Table 7, Figs. 15–16): pinned at X = 0, released horizontal under gravity.

L = 1, h = 0.01, w = 0.1 m, rho = 7750, E = 2e6, nu = 0.3: extremely flexible (the gravity sag of the
static cantilever would be many times its length), so the motion is large rotation with large bending.
Generalized-alpha (rho_inf = 0.8), dt = 1e-3, 10 elements, 1 s; energy balance in the summary, and the
step and mesh convergence of NE (how converged the paper's kind of result is).
"""

from __future__ import annotations

from pathlib import Path

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics import GeneralizedAlpha, Newmark

from . import _dynamics as dyn
from ._cli import study_main

NAME = "pendulum"
TITLE = "Beam pendulum released horizontal (Table 7, Figs. 15-16)"
COLUMNS = dyn.COLUMNS
ARGS = (2e6, 0.3, 7750.0)


def build(element: str, n: int = 10) -> ac.Model:
    return dyn.model(element, n, 1.0, 0.01, 0.1, ARGS, [ac.Pin(0.0)], [ac.Gravity((0.0, -9.81))])


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_end = 0.1 if fast else 1.0
    elements = ("omsh", "ne") if fast else (*dyn.PLANAR, "cable5")
    integ = GeneralizedAlpha(0.8)
    models = dyn.Reuse(build)
    trajs = dyn.run_elements(models, elements, integ, t_end, 1e-3, progress, "pendulum")
    summary = {"elements": dyn.summary_of(trajs)}
    if not fast:
        ref = models.simulate("ne", Newmark(), t_end=t_end, dt=1e-4, store_every=10)
        summary.update(dyn.convergence(models, integ, t_end, ref))
    return {"trajectories": trajs, "summary": summary}


def save(results: dict, out_dir: Path) -> list[Path]:
    trajs = results["trajectories"]

    def energy(ax):
        tr = trajs["ne"]
        for key in ("kinetic", "strain", "potential", "total"):
            ax.plot(tr.t, tr.energies[key], label=key)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("energy (J)")
        ax.set_title("NE energies (generalized-alpha)")
        ax.legend(fontsize=7)

    return dyn.save_trajectories(NAME, out_dir, trajs, results["summary"], "pendulum", energy)


def headline(results: dict) -> str:
    return dyn.headline(results)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
