"""Roll-up: a tip moment M = 2 pi k EI / L bends the slender cantilever into a circular arc of radius
L / (2 pi k); at k = 1 the beam closes into a full circle and its tip comes back to the clamp."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ancf_casadi as ac

L, H, W, E, N_ELEMENTS = 1.0, 0.01, 0.01, 2e11, 20
KS = (0.25, 0.5, 0.75, 1.0)


def solve() -> dict:
    """Shapes at each k, and the tip's distance over L from the exact arc's tip."""
    beam = ac.Beam("cable5", length=L, height=H, width=W, n_elements=N_ELEMENTS)
    EI = E * beam.second_moment
    tip_moment = ac.PointMoment(at=L, value=2 * math.pi * EI / L)
    model = ac.Model(beam, ac.plane_stress(E, 0.3), [ac.Clamp(at=0.0)], [tip_moment])
    xs = np.linspace(0.0, L, 161)
    shapes, errors, x = [], [], None
    for k in KS:  # each load factor starts from the last equilibrium
        sol = ac.solve_static(model, ac.Newton(), lam=k, x0=x, steps=5)
        x = sol.x
        shapes.append(np.array([sol.point(s)["position"] for s in xs]))
        ux, uy, _ = ac.analytic.circular_arc_tip(2 * math.pi * k)
        tip = sol.tip()["displacement"]
        errors.append(math.hypot(tip[0] / L - ux, tip[1] / L - uy))
    return {"k": KS, "shapes": shapes, "errors": errors}


def main(out: Path = Path(".")) -> dict:
    result = solve()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    ax.plot([0, L], [0, 0], "k--", lw=0.8, label="reference")
    for k, shape in zip(result["k"], result["shapes"], strict=True):
        ax.plot(shape[:, 0], shape[:, 1], lw=2, label=f"k = {k:g}")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Roll-up by a tip moment 2πk EI/L (cable5, 20 elements)")
    ax.legend(loc="center right", fontsize=8)
    fig.savefig(out / "rollup.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    print("tip error over L at each k:", [f"{e:.2e}" for e in result["errors"]])
    return result


if __name__ == "__main__":
    main()
