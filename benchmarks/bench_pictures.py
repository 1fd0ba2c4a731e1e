"""Cost of the pictures of a run: shape.csv, shape.png, the GIF animation and the VTK series.

    python benchmarks/bench_pictures.py [--elements 20] [--frames 200]

States are random perturbations of a ``cable`` cantilever (no solve: the cost is the pictures alone).  The
animation is timed as written (matplotlib with blitting, frames saved by pillow) against matplotlib's
``PillowWriter``, which redraws the whole figure for every frame.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

import ancf_casadi as ac
from ancf_casadi.results import figures, pictures
from ancf_casadi.results.centreline import centreline


def _pillow_writer(path: Path, model, qs, fps: int = 20) -> None:
    from matplotlib.animation import PillowWriter

    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.0, 3.25))
    line = ax.plot([], [], "-", lw=2.0)[0]
    pts = [centreline(model, q)[1] for q in qs]
    allpts = np.vstack(pts)
    ax.set_xlim(allpts[:, 0].min() - 0.1, allpts[:, 0].max() + 0.1)
    ax.set_ylim(allpts[:, 1].min() - 0.1, allpts[:, 1].max() + 0.1)
    head = fig.suptitle("")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=80):
        for k, p in enumerate(pts):
            line.set_data(p[:, 0], p[:, 1])
            head.set_text(f"frame {k}")
            writer.grab_frame()
    plt.close(fig)


def run(n_elements: int, frames: int) -> dict:
    beam = ac.Beam("cable", 1.0, 0.01, 0.01, n_elements)
    model = ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -1.0))])
    rng = np.random.default_rng(0)
    qs = [model.q_ref + 0.02 * k / frames * rng.normal(size=model.q_ref.size) for k in range(frames)]
    times = np.linspace(0.0, 1.0, frames)
    out: dict = {"n_elements": n_elements, "frames": frames}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        figures.draw_shapes(d / "warm.png", model, [qs[-1]])  # matplotlib's import and first figure
        for name, job in (
            ("shape_csv_s", lambda: pictures.write_shape_csv(d / "shape.csv", model, qs[-1])),
            ("shape_png_s", lambda: figures.draw_shapes(d / "shape.png", model, [qs[-1]])),
            ("gif_blit_s", lambda: figures.animate(d / "a.gif", model, times, qs)),
            ("gif_pillow_writer_s", lambda: _pillow_writer(d / "b.gif", model, qs)),
            ("vtk_series_s", lambda: pictures.write_vtk_series(d, model, times, qs)),
        ):
            t0 = time.perf_counter()
            job()
            out[name] = round(time.perf_counter() - t0, 3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=20)
    parser.add_argument("--frames", type=int, default=200)
    args = parser.parse_args()
    print(json.dumps(run(args.elements, args.frames)))


if __name__ == "__main__":
    main()
