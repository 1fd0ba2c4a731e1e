"""A load path through a limit point: the 215-degree hinged-clamped circular arch under a crown load
(DaDeppo & Schmidt 1975), followed by pseudo-arc-length continuation past its limit load
P R^2 / EI = 8.97 onto the falling branch, where load control would snap."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ancf_casadi as ac

R, SLENDERNESS, E = 100.0, 500.0, 1e6
HALF = math.radians(107.5)  # half the opening angle
H = R / SLENDERNESS * math.sqrt(12)  # a depth h with R / r = 500, width 1
EI = E * H**3 / 12


def model(n_elements: int = 16) -> ac.Model:
    """Pinned at the left end, clamped at the right, crown load EI / R^2 times the load factor."""
    left = (R * math.cos(math.pi / 2 + HALF), R * math.sin(math.pi / 2 + HALF))
    arc = ac.Arc(
        R, 2 * HALF, origin=left, tangent=(math.cos(HALF), math.sin(HALF)), normal=(-left[0] / R, -left[1] / R)
    )
    beam = ac.Beam("cable5", None, H, 1.0, n_elements, geometry=arc)  # length None: the arc's
    length = 2 * HALF * R
    mat = ac.Material(ac.Law.PLANE_STRESS, E, 0.0, measure="reissner")  # the extensible rod's strain
    crown = ac.PointForce(at=length / 2, value=(0.0, -EI / R**2))
    return ac.Model(beam, mat, [ac.Pin(at=0.0), ac.Clamp(at=length)], [crown])


def limit_load(load: np.ndarray, v: np.ndarray) -> float:
    """The first maximum of the load along the path: the vertex of the parabola through its neighbours."""
    i = int(np.flatnonzero(np.diff(load) < 0)[0])
    a, b, c = np.polyfit(v[i - 1 : i + 2], load[i - 1 : i + 2], 2)
    return float(c - b * b / (4 * a))


def solve() -> dict:
    m = model()
    crown = m.beam.length / 2
    method = ac.ArcLength(ds=0.05, ds_max=2.0)

    def past_the_limit(point) -> bool:  # on the unstable branch, the load fallen to half the limit
        return point.lam < 4.5 and not point.stable

    path = ac.continue_path(m, method, lam_end=10.0, progress=False, stop=past_the_limit)
    rows = path.table(crown)
    load = np.array([r["lambda"] for r in rows])
    v = np.array([-r["tip_uy"] / R for r in rows])  # the crown's downward displacement over R
    stable = np.array([bool(r["stable"]) for r in rows])
    return {"load": load, "v": v, "stable": stable, "limit": limit_load(load, v), "events": path.events}


def main(out: Path = Path(".")) -> dict:
    result = solve()
    fig, ax = plt.subplots(figsize=(5, 4))
    v, load, stable = result["v"], result["load"], result["stable"]
    ax.plot(v, load, "-", color="0.7", lw=1)
    ax.plot(v[stable], load[stable], ".", color="C0", label="stable")
    ax.plot(v[~stable], load[~stable], ".", color="C3", label="unstable")
    ax.axhline(8.97, color="k", ls=":", lw=0.8, label="DaDeppo & Schmidt: 8.97")
    ax.set_xlabel("crown deflection v / R")
    ax.set_ylabel("load P R² / EI")
    ax.set_title(f"215° arch (cable5, 16 elements): limit {result['limit']:.4f}")
    ax.legend(loc="lower right")
    fig.savefig(out / "arch_limit_point.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    print("limit load P R^2 / EI:", f"{result['limit']:.5f}", "events:", [e.kind for e in result["events"]])
    return result


if __name__ == "__main__":
    main()
