"""Cantilever statics against the elastica: a slender cantilever under a dead tip load P L^2 / EI = 3,
solved with Newton on the quintic cable, its tip compared with the exact inextensible elastica."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ancf_casadi as ac

L, H, W, E, ALPHA = 1.0, 0.01, 0.01, 2e11, 3.0


def solve() -> dict:
    """The tip displacement over L from the model and from the elastica."""
    beam = ac.Beam("cable5", length=L, height=H, width=W, n_elements=8)
    EI = E * beam.second_moment
    model = ac.Model(
        beam,
        ac.plane_stress(E, 0.3),
        [ac.Clamp(at=0.0)],
        [ac.PointForce(at=L, value=(0.0, -ALPHA * EI / L**2))],
    )
    sol = ac.solve_static(model, ac.Newton(), steps=4)
    exact = ac.analytic.cantilever_elastica(ALPHA)
    tip = sol.tip()["displacement"]
    xs = np.linspace(0.0, L, 81)
    shape = np.array([sol.point(x)["position"] for x in xs])
    return {"tip": (tip[0] / L, tip[1] / L), "exact": (exact.ux, exact.uy), "shape": shape}


def main(out: Path = Path(".")) -> dict:
    result = solve()
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot([0, L], [0, 0], "k--", lw=0.8, label="reference")
    ax.plot(result["shape"][:, 0], result["shape"][:, 1], lw=2, label="cable5, 8 elements")
    ax.plot(L + result["exact"][0] * L, result["exact"][1] * L, "ro", label="elastica tip")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Cantilever, P L²/EI = {ALPHA:g}")
    ax.legend(loc="lower left")
    fig.savefig(out / "cantilever_elastica.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    print("tip ux/L, uy/L:", result["tip"], "elastica:", result["exact"])
    return result


if __name__ == "__main__":
    main()
