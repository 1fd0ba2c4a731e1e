"""Pictures of the structure: deformed centreline tables, figures, animations and VTK time series.

The centreline is sampled with the element's own interpolation (that of :func:`ancf_casadi.model.points.point`,
batched by :class:`~ancf_casadi.results.centreline.Centreline`), ``per_element`` intervals per element, so that
samples fall on the nodes.

- :func:`write_shape_csv` / :func:`write_path_shapes_csv`: ``member,X,x,y,z`` (and ``point,lambda`` per
  path point) in m, never magnified; ``member`` is 0 while a model has one beam, else the member's name.
- figures (:mod:`ancf_casadi.results.figures`): ``shape.png``, the deformed structure over the reference, and
  ``animation.gif`` (or ``animation.mp4`` through ffmpeg), at most ``max_frames`` frames evenly sampled.
- :func:`write_vtk_series`: a ParaView time series (:mod:`ancf_casadi.results.vtk`): one XML PolyData file per
  frame, the centreline as a polyline with point data ``displacement`` and ``X``, and a ``.pvd`` collection
  with the times.

matplotlib is optional (``pip install 'ancf_casadi[plot]'``): without it the figures raise ImportError,
and :func:`write_outputs` reports them skipped in one line while the tables and VTK files are written.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.results.centreline import Centreline
from ancf_casadi.results.video import find_ffmpeg
from ancf_casadi.results.vtk import write_collection, write_polylines

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model

VIDEO_FORMATS = ("gif", "mp4")


@dataclass(frozen=True)
class PictureOptions:
    """What :func:`write_outputs` writes besides ``shape.csv``.

    Args:
        png: ``shape.png`` of static results and paths.
        path_shapes: ``path_shapes.csv``, the centreline at every stored point of a path.
        animate: ``animation.gif`` of a dynamic run (or of a path, frame by load factor).
        video: the animation's format, ``"gif"`` or ``"mp4"`` (needs ffmpeg; GIF with a warning without it).
        vtk: ``frames.pvd`` and ``frames/frame_NNNNN.vtp`` of a dynamic run or a path.
        per_element: sample intervals per element of the centreline.
        max_frames: at most this many frames (evenly sampled) in the animation and the VTK series.
    """

    png: bool = True
    path_shapes: bool = False
    animate: bool = False
    vtk: bool = False
    per_element: int = 8
    max_frames: int = 200
    video: str = "gif"

    def __post_init__(self) -> None:
        if self.video not in VIDEO_FORMATS:
            raise ValueError(
                f"video: the animation format must be one of {', '.join(VIDEO_FORMATS)}, got {self.video!r}"
            )
        for name in ("per_element", "max_frames"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "per_element" else 2):
                low = 1 if name == "per_element" else 2
                raise ValueError(f"{name}: must be an integer of at least {low}, got {v!r}")


# ---- tables ------------------------------------------------------------------------------------------
def _rows(line: Centreline, q) -> list[str]:
    xs, pos = line.x, line(q)  # written exactly (shortest round-trip repr)
    if len(line.parts) == 1:
        return [f"0,{X!r},{p[0]!r},{p[1]!r},{p[2]!r}" for X, p in zip(xs.tolist(), pos.tolist(), strict=True)]
    return [
        f"{line.label(k)},{X!r},{p[0]!r},{p[1]!r},{p[2]!r}"
        for k, (X, p) in enumerate(zip(xs.tolist(), pos.tolist(), strict=True))
    ]


def write_shape_csv(path: Path, model: Model, q, per_element: int = 8) -> Path:
    """``member,X,x,y,z`` of the deformed centreline (``member`` 0 for a single beam, else the name)."""
    Path(path).write_text("member,X,x,y,z\n" + "\n".join(_rows(Centreline(model, per_element), q)) + "\n")
    return Path(path)


def write_path_shapes_csv(path: Path, model: Model, lams, qs, per_element: int = 8) -> Path:
    """``point,lambda,member,X,x,y,z``: the centreline at every point of a path."""
    with Path(path).open("w") as fh:
        fh.write("point,lambda,member,X,x,y,z\n")
        line = Centreline(model, per_element)
        for k, (lam, q) in enumerate(zip(lams, qs, strict=True)):
            fh.writelines(f"{k},{float(lam):.12g},{row}\n" for row in _rows(line, q))
    return Path(path)


def frame_indices(n: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` indices of ``n`` stored states, evenly spread, first and last included."""
    if n < 1:
        return np.zeros(0, dtype=int)
    return np.unique(np.rint(np.linspace(0, n - 1, min(n, max_frames))).astype(int))


# ---- VTK ---------------------------------------------------------------------------------------------
def write_vtk_series(out: Path, model: Model, times, qs, name: str = "frames", per_element: int = 8) -> Path:
    """``out/name.pvd`` and ``out/name/frame_NNNNN.vtp`` (:mod:`ancf_casadi.results.vtk`), one frame per state of
    ``qs`` at ``times``: the centreline with point data ``displacement`` and ``X``."""
    folder = Path(out) / name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("frame_*.vtp"):  # a previous, longer run must not leave frames behind
        old.unlink()
    line = Centreline(model, per_element)
    xs, ref = line.x, line(model.q_ref)
    entries = []
    for k, (t, q) in enumerate(zip(times, qs, strict=True)):
        pos = line(q)
        parts = line.parts
        write_polylines(
            folder / f"frame_{k:05d}.vtp",
            [pos[p] for p in parts],
            {"displacement": [(pos - ref)[p] for p in parts], "X": [xs[p] for p in parts]},
        )
        entries.append((float(t), f"{name}/frame_{k:05d}.vtp"))
    return write_collection(Path(out) / f"{name}.pvd", entries)


# ---- the command line's outputs -------------------------------------------------------------------------
def write_outputs(
    out: Path,
    model: Model,
    qs,
    keys=None,
    kind: str = "static",
    options: PictureOptions | None = None,
    title: str = "",
    stable=None,
) -> tuple[list[Path], list[str]]:
    """Write the pictures of a run into ``out``: (files written, warning lines).  Never raises: a picture
    that fails becomes a warning, so that drawing never changes the outcome of a solve.

    ``kind`` is ``"static"`` (one state in ``qs``), ``"path"`` (``keys`` the load factors) or
    ``"dynamic"`` (``keys`` the times); ``stable`` (a flag per state of a path) draws the unstable ones
    dotted, one of them at least.  ``shape.csv`` is the last state (static result, path end point);
    a state that is not finite (a diverged solve) is not drawn.
    """
    opt = options or PictureOptions()
    qs = [np.asarray(q, dtype=float) for q in qs]
    keys = [0.0] * len(qs) if keys is None else [float(k) for k in keys]
    keep = [k for k, q in enumerate(qs) if np.all(np.isfinite(q))]
    qs, keys = [qs[k] for k in keep], [keys[k] for k in keep]
    flags = None if stable is None else [bool(stable[k]) for k in keep]
    written: list[Path] = []
    warned: list[str] = []
    missing: list[str] = []
    if not qs:
        return written, warned
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pe = opt.per_element

    def attempt(name: str, figure: bool, job, *args) -> None:
        try:
            written.append(job(*args))
        except Exception as exc:  # noqa: BLE001 - a picture must not end a solve
            if figure and isinstance(exc, ImportError):
                missing.append(name)
            else:
                warned.append(f"pictures: {name} not written ({type(exc).__name__}: {str(exc).strip()[:200]})")

    if kind != "dynamic":
        attempt("shape.csv", False, write_shape_csv, out / "shape.csv", model, qs[-1], pe)
    if kind == "path" and opt.path_shapes:
        attempt("path_shapes.csv", False, write_path_shapes_csv, out / "path_shapes.csv", model, keys, qs, pe)
    from ancf_casadi.results import figures

    if kind != "dynamic" and opt.png:
        picked = [len(qs) - 1]
        if kind == "path":  # six shapes along the path; the unloaded start only if it is not the reference
            start = 0 if np.abs(qs[0] - model.q_ref).max() > 1e-9 * model.beam.length or len(qs) == 1 else 1
            picked = [start + int(k) for k in frame_indices(len(qs) - start, 6)]
            unstable = [k for k, ok in enumerate(flags or []) if not ok]
            if unstable and not any(k in unstable for k in picked):  # show the unstable branch
                picked = sorted({*picked, unstable[len(unstable) // 2]})
        lams = [keys[k] for k in picked] if kind == "path" else None
        shown = [flags[k] for k in picked] if flags is not None and kind == "path" else None
        attempt(
            "shape.png",
            True,
            figures.draw_shapes,
            out / "shape.png",
            model,
            [qs[k] for k in picked],
            lams,
            title,
            pe,
            shown,
        )
    frames = [int(k) for k in frame_indices(len(qs), opt.max_frames)]
    f_keys, f_qs = [keys[k] for k in frames], [qs[k] for k in frames]
    if kind != "static" and opt.vtk:
        attempt("frames.pvd", False, write_vtk_series, out, model, f_keys, f_qs, "frames", pe)
    if kind != "static" and opt.animate:
        label = "t = {:.4g} s" if kind == "dynamic" else "λ = {:.4g}"
        video = opt.video
        if video == "mp4" and find_ffmpeg() is None:
            warned.append(
                "animation.mp4 needs ffmpeg (on PATH, or pip install 'ancf_casadi[video]'): wrote animation.gif"
            )
            video = "gif"
        name = f"animation.{video}"
        attempt(name, True, figures.animate, out / name, model, f_keys, f_qs, label, pe)
    if missing:
        warned.append(f"figures need matplotlib (pip install 'ancf_casadi[plot]'): {', '.join(missing)} not written")
    return written, warned
