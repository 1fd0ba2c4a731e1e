"""Inverse statics on the thick Table 5 beam (NE, 1e8 N tip force): recover E (and nu) from the tip
displacement, and E plus an unknown mid-span force from noisy displacements of five points.

Exact data: E alone and E with nu from the tip displacement (ux, uy), each from guesses 10x too low and
10x too high.  Noisy data: Gaussian noise of ``NOISE_STD`` on every measured component, one seed per row;
the estimate's confidence is the Gauss–Newton standard deviation and ``z`` the error in units of it.  The
summary also has the exported ``casadi.Function`` (measurements -> estimate) re-solved for the data of
another E.  Columns of ``identify.csv``: ``case,seed,guess_E,E_true,E_estimate,rel_error,E_std,z,nu_estimate,
F_true,F_estimate,F_std,iterations,approach_iterations,build_s,init_s,solve_s,n_variables,n_constraints,
status``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ancf_casadi.control import Identification, point_forces

from ._cli import study_main
from ._io import save_figure, write_tables
from .static_tables import CASES, build_model

NAME = "identify"
TITLE = "Identification of E, nu and a load on the thick Table 5 beam from displacements"
COLUMNS = (
    "case",
    "seed",
    "guess_E",
    "E_true",
    "E_estimate",
    "rel_error",
    "E_std",
    "z",
    "nu_estimate",
    "F_true",
    "F_estimate",
    "F_std",
    "iterations",
    "approach_iterations",
    "build_s",
    "init_s",
    "solve_s",
    "n_variables",
    "n_constraints",
    "status",
)
E_TRUE = 2e11
F_MID = -5e7  # the unknown mid-span force (N), beside the known 1e8 N at the tip
POINTS = (0.2, 0.4, 0.6, 0.8, 1.0)
NOISE_STD = 1e-4  # m, about 0.05 % of the tip deflection (0.19 m)


def _row(case: str, est, guess_E: float, seed: int | None = None, F_true: float | None = None) -> dict:
    E = est.values["E"]
    F = next((v for k, v in est.values.items() if k.startswith("F")), float("nan"))
    F_std = next((v for k, v in est.std.items() if k.startswith("F")), float("nan"))
    return {
        "case": case,
        "seed": "" if seed is None else seed,
        "guess_E": guess_E,
        "E_true": E_TRUE,
        "E_estimate": E,
        "rel_error": abs(E / E_TRUE - 1.0),
        "E_std": est.std["E"],
        "z": (E - E_TRUE) / est.std["E"] if np.isfinite(est.std["E"]) else float("nan"),
        "nu_estimate": est.values.get("nu", float("nan")),
        "F_true": float("nan") if F_true is None else F_true,
        "F_estimate": F,
        "F_std": F_std,
        "iterations": est.iterations,
        "approach_iterations": est.approach_iterations,
        "build_s": est.build_s,
        "init_s": est.init_s,
        "solve_s": est.solve_s,
        "n_variables": est.n_variables,
        "n_constraints": est.n_constraints,
        "status": est.return_status,
    }


def run(fast: bool = False, progress: bool | None = None) -> dict:
    t_all = time.perf_counter()
    n_el = 4 if fast else 10
    model = build_model(CASES["thick_force"], "ne", n_el)
    rows: list[dict] = []
    # exact data: E, then E and nu, from the tip displacement
    exact = {}
    for unknowns in (("E",), ("E", "nu")):
        idf = Identification(model, points=(1.0,), unknowns=unknowns)
        x, _ = idf.forward({})
        data = idf.measure(x)
        case = "exact_" + "_".join(unknowns)
        for factor in (0.1, 10.0):
            guess = {"E": factor * E_TRUE} | ({"nu": 0.2 if factor < 1 else 0.4} if "nu" in unknowns else {})
            est = idf.solve(data, guess)
            rows.append(_row(case, est, factor * E_TRUE))
            exact.setdefault(case, []).append(est)
    # noisy data: E and a mid-span force from five points
    forces = point_forces(model, (0.5,), axes=(1,))
    idf = Identification(model, points=POINTS, unknowns=("E",), forces=forces, noise_std=NOISE_STD)
    truth = {"E": E_TRUE, forces.labels[0]: F_MID}
    x_true, _ = idf.forward(truth)
    clean = idf.measure(x_true)
    noisy = []
    for seed in range(3 if fast else 10):
        data = clean + np.random.default_rng(seed).normal(0.0, NOISE_STD, clean.size)
        est = idf.solve(data, {"E": 0.1 * E_TRUE, forces.labels[0]: 0.0})
        rows.append(_row("noisy_E_F", est, 0.1 * E_TRUE, seed, F_MID))
        noisy.append((data, est))
    # the exported Function, re-solved for the exact data of another E
    t0 = time.perf_counter()
    fn = idf.to_function(noisy[0][1])
    export_build_s = time.perf_counter() - t0
    x_other, _ = idf.forward({"E": 1.5e11, forces.labels[0]: F_MID})
    t0 = time.perf_counter()
    theta = np.asarray(fn(idf.measure(x_other))).ravel()
    export_solve_s = time.perf_counter() - t0
    first = exact["exact_E"]
    return {
        "rows": rows,
        "model": {"element": "ne", "n_elements": n_el, "points": list(POINTS), "noise_std": NOISE_STD},
        "exact": {
            "E_true": E_TRUE,
            "E_estimate": first[0].values["E"],
            "E_estimates": [e.values["E"] for e in first],
            "guesses": [0.1 * E_TRUE, 10 * E_TRUE],
            "max_rel_error": max(abs(e.values["E"] / E_TRUE - 1) for ests in exact.values() for e in ests),
        },
        "noisy": {
            "E_true": E_TRUE,
            "E_estimate": noisy[0][1].values["E"],
            "E_std": noisy[0][1].std["E"],
            "F_true": F_MID,
            "F_estimate": noisy[0][1].values[forces.labels[0]],
            "F_std": noisy[0][1].std[forces.labels[0]],
            "z_rms_over_seeds": float(np.sqrt(np.mean([r["z"] ** 2 for r in rows if r["case"] == "noisy_E_F"]))),
        },
        "export": {
            "E_true": 1.5e11,
            "E_estimate": float(theta[0]),
            "F_estimate": float(theta[1]),
            "build_s": export_build_s,
            "solve_s": export_solve_s,
        },
        "total_s": time.perf_counter() - t_all,
        "_plot": {"model": model, "x_true": x_true, "noisy": noisy, "idf": idf},
    }


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    summary = {k: v for k, v in results.items() if k not in ("rows", "_plot")}
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS, summary)
    paths.append(_plot(results, out_dir / f"{NAME}.png"))
    return paths


def _plot(results: dict, path: Path) -> Path:
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    p = results["_plot"]
    model, idf = p["model"], p["idf"]
    fig, (ax, ax_e) = plt.subplots(1, 2, figsize=(12, 4.6))
    X = np.linspace(0.0, model.beam.length, 60)
    for q, style, label in ((model.q_ref, "k--", "reference"), (model.full(p["x_true"]), "C0-", "true (E, F)")):
        pts = np.array([model.point(q, xi)[0] for xi in X])
        ax.plot(pts[:, 0], pts[:, 1], style, lw=1.5, label=label)
    data, est = p["noisy"][0]
    ref = np.array([model.point(model.q_ref, xi)[0] for xi in idf.obs.at])
    meas = ref + data.reshape(len(idf.obs.at), -1)
    ax.plot(meas[:, 0], meas[:, 1], "rx", ms=8, mew=2, label=f"measured (noise {NOISE_STD:g} m)")
    pts = np.array([model.point(model.full(est.x), xi)[0] for xi in X])
    ax.plot(pts[:, 0], pts[:, 1], "C1:", lw=2, label="fitted")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Table 5 beam: 1e8 N at the tip, unknown force at L/2", fontsize=10)
    ax.legend(fontsize=8)
    ests = [e for _, e in p["noisy"]]
    seeds = np.arange(len(ests))
    ax_e.errorbar(seeds, [e.values["E"] / 1e9 for e in ests], yerr=[2 * e.std["E"] / 1e9 for e in ests], fmt="o")
    ax_e.axhline(E_TRUE / 1e9, color="k", ls="--", label="E true")
    ax_e.set_xlabel("noise seed")
    ax_e.set_ylabel("E estimate (GPa); bars: 2 sigma")
    ax_e.set_title("E and F from noisy displacements, guess 10x too low (Gauss–Newton 2 sigma)", fontsize=10)
    ax_e.legend(fontsize=8)
    return save_figure(fig, path)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
