"""An inverse problem: Young's modulus of a cantilever from noisy displacements of five points under a known
tip load (synthetic data: the forward solution for E = 2e11 plus 0.1 mm of Gaussian noise), started from a
guess ten times too low; the estimate comes with its Gauss–Newton standard deviation."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ancf_casadi as ac
from ancf_casadi.control import Identification

E_TRUE, NOISE_STD, POINTS = 2e11, 1e-4, (0.2, 0.4, 0.6, 0.8, 1.0)


def solve() -> dict:
    beam = ac.Beam("cable5", length=1.0, height=0.01, width=0.01, n_elements=6)
    tip_load = ac.PointForce(at=1.0, value=(0.0, -500.0))  # P L^2 / EI = 3 at E = 2e11
    model = ac.Model(beam, ac.plane_stress(E_TRUE, 0.3), [ac.Clamp(at=0.0)], [tip_load])
    idf = Identification(model, points=POINTS, unknowns=("E",), noise_std=NOISE_STD)
    x_true, _ = idf.forward({"E": E_TRUE})
    clean = idf.measure(x_true)
    data = clean + np.random.default_rng(0).normal(0.0, NOISE_STD, clean.size)
    est = idf.solve(data, guess={"E": 0.1 * E_TRUE})
    return {"E": est.values["E"], "std": est.std["E"], "data": data.reshape(len(POINTS), -1), "clean": clean}


def main(out: Path = Path(".")) -> dict:
    result = solve()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    d, c = result["data"], result["clean"].reshape(len(POINTS), -1)
    ax.plot(POINTS, c[:, 1], "-", label="displacement, E = 2e11")
    ax.plot(POINTS, d[:, 1], "o", label="measured (noise 0.1 mm)")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("u_y (m)")
    ax.set_title(f"estimate E = {result['E']:.5e} ± {result['std']:.1e} Pa (guess 2e10)")
    ax.legend()
    fig.savefig(out / "identify_stiffness.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    print(f"E = {result['E']:.6g} +- {result['std']:.3g}")
    return result


if __name__ == "__main__":
    main()
