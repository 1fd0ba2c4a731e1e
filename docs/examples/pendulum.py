"""Pendulum dynamics: the paper's flexible beam pendulum (pinned at one end, released horizontal under
gravity), integrated by generalized-alpha; the total energy stays at its initial value while the beam
swings down and bends."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ancf_casadi as ac


def solve() -> dict:
    """The tip's path and the energies over 0.6 s."""
    model = ac.Model(
        ac.Beam("ne", length=1.0, height=0.01, width=0.1, n_elements=4),
        ac.plane_stress(2e6, 0.3, density=7750.0),
        [ac.Pin(at=0.0)],
        [ac.Gravity((0.0, -9.81))],
    )
    tr = ac.simulate(model, ac.GeneralizedAlpha(rho_inf=0.8), t_end=0.6, dt=2e-3, progress=False)
    return {"t": np.asarray(tr.t), "tip": tr.point_history(), "energies": tr.energies, "status": tr.status}


def main(out: Path = Path(".")) -> dict:
    result = solve()
    e = result["energies"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    ax1.plot(result["tip"][:, 0], result["tip"][:, 1], lw=2)
    ax1.plot([0.0], [0.0], "ko")
    ax1.set_aspect("equal")
    ax1.set_xlabel("x (m)")
    ax1.set_ylabel("y (m)")
    ax1.set_title("tip path")
    for name in ("kinetic", "total"):
        ax2.plot(result["t"], e[name], label=name)
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("energy (J)")
    ax2.set_title("energies")
    ax2.legend()
    fig.savefig(out / "pendulum.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    drift = np.max(np.abs(np.asarray(e["total"]) - e["total"][0])) / np.max(e["kinetic"])
    print(result["status"], "energy drift over the peak kinetic energy:", f"{drift:.2e}")
    return result


if __name__ == "__main__":
    main()
