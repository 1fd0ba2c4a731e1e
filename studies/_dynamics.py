"""Shared parts of the dynamic studies: the paper's beams, running several elements, saving and plotting."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.assembly.functions import point_matrix
from ancf_casadi.progress import Progress
from ancf_casadi.solvers.dynamics import System, chunked, simulate

from ._compile import options as compile_options
from ._io import save_figure, write_tables

COLUMNS = ("element", "t", "tip_x", "tip_y", "kinetic", "strain", "potential", "total")
PLANAR = ("omsh", "patsh", "ne", "ne_ans")


def material(element: str, E: float, nu: float, density: float) -> ac.Material:
    law = ac.Law.ISOTROPIC if ac.get_element(element).dim == 3 else ac.Law.PLANE_STRESS
    return ac.Material(law, E, nu, density, ac.paper_shear_factor(nu))


def model(
    element: str,
    n: int,
    length: float,
    height: float,
    width: float,
    mat_args: tuple,
    supports,
    loads,
) -> ac.Model:
    el = ac.get_element(element)
    constraints = list(supports)
    if el.dim == 3:
        constraints.append(ac.Symmetry())
        loads = [_to3d(ld) for ld in loads]
    return ac.Model(
        ac.Beam(el, length, height, width, n),
        material(element, *mat_args),
        constraints,
        loads,
        threads=2 if el.dim == 3 else 1,
        compiled=compile_options(element),
    )


def _to3d(load):
    if isinstance(load, ac.Gravity):
        return ac.Gravity((*load.value, 0.0))
    if isinstance(load, ac.PointMoment):
        return ac.PointMoment(load.at, (0.0, 0.0, float(load.value)), load.formulation)
    if isinstance(load, ac.PointForce):
        return ac.PointForce(load.at, (*load.value, 0.0))
    return load


class Reuse:
    """The models of one study run, their dynamic systems and their runs, built once: the simulations of one
    element, mesh and integrator share their graphs and the compiled libraries loaded for them, and a run
    asked for twice (the paper's run is also a point of the step and the mesh convergence) is computed once."""

    def __init__(self, build):
        self._build = build
        self._models: dict = {}
        self._systems: dict = {}
        self._runs: dict = {}

    def __call__(self, element: str, n: int = 10) -> ac.Model:
        if (element, n) not in self._models:
            self._models[element, n] = self._build(element, n)
        return self._models[element, n]

    def simulate(self, element: str, integrator, n: int = 10, **kwargs):
        """``simulate`` on the shared model and system; by chunks wherever they apply, also on an
        interpreted model (fewer Jacobians and no Python per step: 1.6-2.5x faster there)."""
        model = self(element, n)
        key = (element, n, integrator)
        if key not in self._systems:
            self._systems[key] = System(model, integrator)
        system = self._systems[key]
        run = (*key, tuple(sorted({"store_every": 1, **kwargs}.items())))
        if run not in self._runs:  # a run is deterministic: the same arguments give the same trajectory
            loop = "chunked" if not chunked.plan(system, kwargs.get("adaptive"), "chunked") else "auto"
            self._runs[run] = simulate(model, integrator, system=system, time_loop=loop, **kwargs)
        return self._runs[run]


def reuse(build) -> Reuse:
    return build if isinstance(build, Reuse) else Reuse(build)


def run_elements(
    build,
    elements,
    integrator,
    t_end: float,
    dt: float,
    progress,
    label: str,
    store_every: int = 1,
    modified_newton: tuple[str, ...] = (),
) -> dict:
    """A run of every element; those in ``modified_newton`` reuse their Jacobian while Newton contracts fast
    (``simulate(modified_newton=True)``: the trajectory then differs from full Newton's within the Newton
    tolerance)."""
    out = {}
    bar = Progress(len(elements), label, progress)
    build = reuse(build)
    for el in elements:
        extra = {"modified_newton": True} if el in modified_newton else {}
        tr = build.simulate(el, integrator, t_end=t_end, dt=dt, store_every=store_every, **extra)
        out[el] = tr
        bar.advance(el)
    return out


def tip_history(tr) -> np.ndarray:
    """Tip positions (n_t, dim) of a trajectory: ``Trajectory.point_history()`` as one matrix product (the tip
    is linear in the coordinates; supports at rest), where that evaluates the shape functions per stored state."""
    m = tr.model
    if m.moving_supports:
        return tr.point_history()
    idx, S, _ = point_matrix(m.dofs, m.beam.length)
    q = np.tile((m.q_ref + m.u_fixed)[idx], (len(tr.t), 1))
    loc = m.free_index[idx]
    free = loc >= 0
    q[:, free] += np.asarray(tr.x)[:, loc[free]]
    return q @ S.T


def headline(results: dict) -> str:
    """The final tip of every element's trajectory (a study's ``{"trajectories": {element: Trajectory}}``)."""
    trajectories = results["trajectories"]
    t_end = max(float(tr.t[-1]) for tr in trajectories.values())
    parts = []
    for el, tr in trajectories.items():
        tip = tip_history(tr)[-1]
        part = f"{el} ({', '.join(f'{v:.4f}' for v in tip)}) m"
        if not tr.status.ok:  # a run that stopped early: its last tip, when, and why
            part += f" {tr.status.value} at t = {float(tr.t[-1]):g} s"
        parts.append(part)
    return f"tip at t = {t_end:g} s: " + ", ".join(parts)


def rows_of(trajectories: dict) -> list[dict]:
    """The CSV rows (``COLUMNS``) of every trajectory: ``Trajectory.rows()`` with the tips of :func:`tip_history`."""
    rows = []
    for el, tr in trajectories.items():
        pos, e = tip_history(tr), tr.energies
        for k, t in enumerate(tr.t):
            rows.append(
                {
                    "element": el,
                    "t": float(t),
                    "tip_x": pos[k, 0],
                    "tip_y": pos[k, 1],
                    **{key: e[key][k] for key in ("kinetic", "strain", "potential", "total")},
                }
            )
    return rows


def tip_difference(a, b) -> float:
    """Largest distance between the tips of two trajectories at their common stored times."""
    ta, tb = np.round(a.t, 9), np.round(b.t, 9)
    common, ia, ib = np.intersect1d(ta, tb, return_indices=True)
    pa, pb = tip_history(a)[ia], tip_history(b)[ib]
    return float(np.max(np.linalg.norm(pa - pb, axis=1)))


def summary_of(trajectories: dict) -> dict:
    out = {}
    for el, tr in trajectories.items():
        e = tr.energies
        peak = float(np.max(e["kinetic"])) or 1.0
        out[el] = {
            "status": tr.status.value,
            "detail": tr.detail,
            "steps": tr.steps,
            "newton_iterations": tr.newton_iterations,
            "wall_s": tr.wall_s,
            "energy_gain_over_peak_kinetic": float((e["total"].max() - e["total"][0]) / peak),
            "energy_loss_over_peak_kinetic": float((e["total"][0] - e["total"][-1]) / peak),
        }
    return out


def save_trajectories(
    name: str, out_dir: Path, trajectories: dict, summary: dict, title: str, extra_plot=None
) -> list[Path]:
    out_dir = Path(out_dir)
    paths = write_tables(out_dir, name, rows_of(trajectories), COLUMNS, summary)
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    ncols = 3 if extra_plot else 2
    fig, axes = plt.subplots(1, ncols, figsize=(5.5 * ncols, 4.5))
    for i, (el, tr) in enumerate(trajectories.items()):
        pos = tip_history(tr)
        lbl = ac.get_element(el.split("@")[0]).label if "@" not in el else el
        if not tr.ok:  # a failed run is shown as such: its curve ends where it stopped
            lbl += f" ({tr.status.value} at t = {tr.t[-1]:.3g} s)"
            for ax, k in ((axes[0], 0), (axes[1], 1)):
                ax.plot(tr.t[-1], pos[-1, k], "x", color=f"C{i}", ms=8)
        axes[0].plot(tr.t, pos[:, 0], color=f"C{i}", label=lbl)
        axes[1].plot(tr.t, pos[:, 1], color=f"C{i}", label=lbl)
    axes[0].set_ylabel("tip x (m)")
    axes[1].set_ylabel("tip y (m)")
    for ax in axes[:2]:
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7)
    axes[0].set_title(f"{title}: tip horizontal position")
    axes[1].set_title("tip vertical position")
    if extra_plot:
        extra_plot(axes[2])
    paths.append(save_figure(fig, out_dir / f"{name}.png"))
    return paths


def convergence(
    build, integrator, t_end: float, step_reference, dts=(2e-3, 1e-3, 5e-4), meshes=(5, 10, 20), fine_mesh: int = 40
) -> dict:
    """NE's step convergence (max tip distance from ``step_reference``) and mesh convergence (from
    ``fine_mesh`` elements), both with ``integrator``."""
    build = reuse(build)
    steps = {
        str(dt): tip_difference(build.simulate("ne", integrator, t_end=t_end, dt=dt), step_reference) for dt in dts
    }
    fine = build.simulate("ne", integrator, fine_mesh, t_end=t_end, dt=1e-3)
    mesh = {str(n): tip_difference(build.simulate("ne", integrator, n, t_end=t_end, dt=1e-3), fine) for n in meshes}
    return {"ne_step_convergence_max_tip_m": steps, "ne_mesh_convergence_max_tip_m": mesh}
