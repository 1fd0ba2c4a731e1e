"""Where methods fail: the largest time step each integrator survives, against omega_max of the model.

For the pendulum (Table 7) and the spin-up beam (Table 8), each integrator and planar element is run with
steps h = 0.02 / 2^k, from the largest down, until a run converges (every Newton solve) and stays bounded
(the total energy never leaves the band E_0 +- 50 % of the peak kinetic energy, positions finite).  The
reason of each failure is recorded: Newton divergence (implicit schemes: unconditionally stable in the
linear sense, they fail by their nonlinear solve), or blow-up (RK4, beyond h omega_max ~ 2.8).  omega_max
is the highest frequency of the model linearised at the reference (generalised eigenvalues of K and M).
A second panel shows the energy of each scheme on the pendulum at one step: the trapezoidal rule
(Newmark) keeps every mode ringing, the dissipative schemes damp the stiff ones.
Columns ``problem,element,integrator,dt,h_omega_max,status,reason,energy_drift,tip_error``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ancf_casadi.progress import Progress
from ancf_casadi.solvers.dynamics import (
    BDF2,
    HHT,
    RK4,
    GeneralizedAlpha,
    Newmark,
    RadauIIA,
    System,
    highest_frequency,
    simulate,
)
from ancf_casadi.status import Status

from . import pendulum, spinup
from ._cli import study_main
from ._io import save_figure, write_tables

NAME = "stability"
# the failed runs are what this study measures: each is a row of the CSV with its reason
EXPECTED_FAILURES = "the largest stable step is found by running each integrator until it fails"
TITLE = "Where integrators fail: largest stable step against omega_max (pendulum, spin-up)"
COLUMNS = ("problem", "element", "integrator", "dt", "h_omega_max", "status", "reason", "energy_drift", "tip_error")
INTEGRATORS = (
    ("generalized_alpha(0.8)", GeneralizedAlpha(0.8)),
    ("generalized_alpha(1.0)", GeneralizedAlpha(1.0)),
    ("hht(0.1)", HHT(0.1)),
    ("newmark", Newmark()),
    ("bdf2", BDF2()),
    ("radau_iia", RadauIIA()),
    ("rk4", RK4()),
)
PROBLEMS = {"pendulum": (pendulum.build, 0.5), "spinup": (spinup.build, 0.1)}


def _trial(model, system, integ, t_end, dt, ref_tip):
    tr = simulate(model, integ, t_end=t_end, dt=dt, system=system)
    e = tr.energies
    peak = max(float(np.max(e["kinetic"])), 1e-12)
    drift = float(np.max(np.abs(e["total"] - e["total"][0])) / peak)
    tip = tr.point_history()[-1]
    err = float(np.linalg.norm(tip - ref_tip)) if tr.ok else float("nan")
    if not tr.ok:
        reason = "newton" if tr.status is Status.NEWTON_FAILED else "blow-up"
    elif not np.isfinite(drift) or drift > 0.5:
        reason = "unbounded energy"
    else:
        reason = ""
    return tr, drift, err, reason


def run(fast: bool = False, progress: bool | None = None) -> dict:
    problems = {"pendulum": (pendulum.build, 0.05)} if fast else PROBLEMS
    elements = ("ne",) if fast else ("omsh", "ne", "cable5")
    integrators = INTEGRATORS[::2] if fast else INTEGRATORS
    rows, best, omegas = [], {}, {}
    bar = Progress(len(problems) * len(elements) * len(integrators), "stability", progress)
    energy_demo = {}
    for pname, (build, t_end) in problems.items():
        for element in elements:
            model = build(element)
            w = highest_frequency(model)
            omegas[f"{pname}/{element}"] = w
            ref = simulate(model, GeneralizedAlpha(0.8), t_end=t_end, dt=2.5e-4).point_history()[-1]
            for label, integ in integrators:
                system = System(model, integ)  # its step Functions, built once for every trial step below
                h0 = 0.02 if not isinstance(integ, RK4) else 4.0 / w
                found = None
                for k in range(10):
                    dt = h0 / 2**k
                    tr, drift, err, reason = _trial(model, system, integ, t_end, dt, ref)
                    rows.append(
                        {
                            "problem": pname,
                            "element": element,
                            "integrator": label,
                            "dt": dt,
                            "h_omega_max": dt * w,
                            "status": tr.status.value,
                            "reason": reason or "ok",
                            "energy_drift": drift,
                            "tip_error": err,
                        }
                    )
                    if not reason:
                        found = dt
                        break
                best[f"{pname}/{element}/{label}"] = found
                bar.advance(f"{pname} {element} {label}")
        if "pendulum" in problems and pname == "pendulum":
            model = build("ne")
            for label, integ in integrators:
                if not isinstance(integ, RK4):
                    tr = simulate(model, integ, t_end=t_end, dt=1e-3)
                    energy_demo[label] = (tr.t, tr.energies["total"] - tr.energies["total"][0])
    return {"rows": rows, "best": best, "omega_max": omegas, "energy": energy_demo}


def save(results: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, NAME, results["rows"], COLUMNS)
    paths.append(out_dir / f"{NAME}_summary.json")
    paths[-1].write_text(
        json.dumps({"largest_stable_dt": results["best"], "omega_max": results["omega_max"]}, indent=2)
    )
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(14, 5))
    ax = axes[0]
    keys = list(results["best"])
    groups = sorted({k.rsplit("/", 1)[0] for k in keys})
    labels = [lbl for lbl, _ in INTEGRATORS if any(k.endswith("/" + lbl) for k in keys)]
    width = 0.8 / max(len(labels), 1)
    for j, lbl in enumerate(labels):
        vals = [results["best"].get(f"{g}/{lbl}") or np.nan for g in groups]
        ax.bar(np.arange(len(groups)) + j * width, vals, width, label=lbl)
    for i, g in enumerate(groups):
        w = results["omega_max"][g]
        ax.plot([i - 0.1, i + 0.9], [2.8 / w] * 2, "k:", lw=1)
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(groups)) + 0.4, groups, rotation=20, fontsize=8)
    ax.set_ylabel("largest step that converges and stays bounded (s)")
    ax.set_title("largest stable step (dotted: RK4's limit 2.8 / omega_max)")
    ax.legend(fontsize=7)
    ax = axes[1]
    for lbl, (t, de) in results["energy"].items():
        ax.plot(t, de, label=lbl)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("E(t) - E(0) (J)")
    ax.set_title("pendulum, NE, dt = 1e-3: energy error of each scheme")
    ax.legend(fontsize=7)
    paths.append(save_figure(fig, out_dir / f"{NAME}.png"))
    return paths


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))
