"""Pictures of the structure: deformed centreline tables, figures, animations and VTK time series.

The centreline is sampled with the element's own interpolation (:func:`ancf_casadi.results.point`),
``per_element`` intervals per element, so the first and last samples are the end nodes.

- :func:`write_shape_csv` / :func:`write_path_shapes_csv`: ``member,X,x,y,z`` (and ``point,lambda`` per
  path point) in m, never magnified; ``member`` is 0 while a model has one beam.
- :func:`draw_shapes`: the deformed structure over the reference (dashed grey), supports and load points
  marked, equal axes in m; several shapes are coloured by their load factor.  A spatial beam is drawn in
  two projections: the plane of its two largest extents and the largest against the third.  Displacements
  below 5 % of the size are magnified (by 1, 2 or 5 times a power of ten, said in the title) so that the
  picture shows them; the tables keep true values.
- :func:`animate`: a GIF of the centreline over time (matplotlib with blitting, written by pillow, which comes with
  matplotlib), at most ``max_frames`` frames evenly sampled, the axes fixed over the whole run.
- :func:`write_vtk_series`: a ParaView time series (:mod:`ancf_casadi.vtk`): one XML PolyData file per
  frame, the centreline as a polyline with point data ``displacement`` and ``X``, and a ``.pvd`` collection
  with the times.

matplotlib is optional (``pip install 'ancf_casadi[plot]'``): without it the figures raise ImportError,
and :func:`write_outputs` reports them skipped in one line while the tables and VTK files are written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .results import point
from .vtk import write_collection, write_polylines

if TYPE_CHECKING:
    from .model import Model

AXIS_NAMES = ("x", "y", "z")
SUPPORT_MARKERS = {"clamp": "s", "rotating_clamp": "s", "pin": "^", "prescribed": "D"}
MAGNIFY_BELOW = 0.05  # displacements below this fraction of the size are magnified in figures
MAGNIFIED_TO = 0.15  # ... to about this fraction


@dataclass(frozen=True)
class PictureOptions:
    """What :func:`write_outputs` writes besides ``shape.csv``.

    Args:
        png: ``shape.png`` of static results and paths.
        path_shapes: ``path_shapes.csv``, the centreline at every stored point of a path.
        animate: ``animation.gif`` of a dynamic run (or of a path, frame by load factor).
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

    def __post_init__(self) -> None:
        for name in ("per_element", "max_frames"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "per_element" else 2):
                low = 1 if name == "per_element" else 2
                raise ValueError(f"{name}: must be an integer of at least {low}, got {v!r}")


# ---- tables ------------------------------------------------------------------------------------------
def sample_x(model: Model, per_element: int = 8) -> np.ndarray:
    """X of the centreline samples: ``per_element`` equal intervals in each element, nodes included."""
    beam = model.beam
    return np.linspace(0.0, beam.length, beam.n_elements * per_element + 1)


def centreline(model: Model, q, per_element: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """(X (n,), positions (n, 3)) of the centreline for the nodal coordinates ``q`` (z = 0 in the plane)."""
    xs = sample_x(model, per_element)
    pos, _ = point(model.dofs, q, xs)
    return xs, np.hstack([pos, np.zeros((pos.shape[0], 3 - pos.shape[1]))])


def _rows(model: Model, q, per_element: int) -> list[str]:
    xs, pos = centreline(model, q, per_element)  # written exactly (shortest round-trip repr)
    return [f"0,{X!r},{p[0]!r},{p[1]!r},{p[2]!r}" for X, p in zip(xs.tolist(), pos.tolist(), strict=True)]


def write_shape_csv(path: Path, model: Model, q, per_element: int = 8) -> Path:
    """``member,X,x,y,z`` of the deformed centreline."""
    Path(path).write_text("member,X,x,y,z\n" + "\n".join(_rows(model, q, per_element)) + "\n")
    return Path(path)


def write_path_shapes_csv(path: Path, model: Model, lams, qs, per_element: int = 8) -> Path:
    """``point,lambda,member,X,x,y,z``: the centreline at every point of a path."""
    with Path(path).open("w") as fh:
        fh.write("point,lambda,member,X,x,y,z\n")
        for k, (lam, q) in enumerate(zip(lams, qs, strict=True)):
            fh.writelines(f"{k},{float(lam):.12g},{row}\n" for row in _rows(model, q, per_element))
    return Path(path)


def frame_indices(n: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` indices of ``n`` stored states, evenly spread, first and last included."""
    if n < 1:
        return np.zeros(0, dtype=int)
    return np.unique(np.rint(np.linspace(0, n - 1, min(n, max_frames))).astype(int))


# ---- figures -----------------------------------------------------------------------------------------
def magnification(ref: np.ndarray, shapes: list[np.ndarray]) -> float:
    """1, or the factor (1, 2 or 5 times a power of ten) that shows displacements too small to see."""
    size = float(np.ptp(np.vstack([ref, *shapes]), axis=0).max())
    u = max((float(np.abs(s - ref).max()) for s in shapes), default=0.0)
    if size == 0.0 or u == 0.0 or u >= MAGNIFY_BELOW * size:
        return 1.0
    target = MAGNIFIED_TO * size / u
    decade = 10.0 ** math.floor(math.log10(target))
    return decade * max(m for m in (1.0, 2.0, 5.0) if m * decade <= target)


def _panels(points: np.ndarray, dim: int) -> list[tuple[int, int]]:
    if dim == 2:
        return [(0, 1)]
    a, b, c = (int(i) for i in np.argsort(-np.ptp(points, axis=0), kind="stable"))
    return [(min(a, b), max(a, b)), (min(a, c), max(a, c))]


def _load_marks(model: Model) -> list[tuple[str, float, np.ndarray]]:
    """(kind, X, vector) of the point loads: a force's direction, a moment's components."""
    marks = []
    for ld in model.loads:
        at = getattr(ld, "at", None)
        if at is None:
            continue
        value = getattr(ld, "value", None)
        history = getattr(ld, "history", None)
        if value is None and history is not None:
            value = history.values[-1]
        vec = np.atleast_1d(np.asarray(value if value is not None else 0.0, dtype=float)).ravel()
        marks.append((ld.kind, float(at), vec))
    return marks


def _support_marks(model: Model) -> list[tuple[str, float]]:
    return [(c.kind, float(c.at)) for c in model.constraints if getattr(c, "at", None) is not None]


def _draw_marks(ax, model: Model, q_draw, i: int, j: int, size: float, labelled: set) -> None:
    def label(name: str) -> str:
        if name in labelled:
            return "_nolegend_"
        labelled.add(name)
        return name

    for kind, at in _support_marks(model):
        (p,), _ = point(model.dofs, q_draw, [at])
        ax.plot(
            p[i],
            p[j],
            SUPPORT_MARKERS.get(kind, "o"),
            color="k",
            ms=8,
            mfc="white",
            mew=1.5,
            zorder=5,
            label=label(kind.replace("_", " ")),
        )
    for kind, at, vec in _load_marks(model):
        (p,), _ = point(model.dofs, q_draw, [at])
        if kind == "force":
            d = np.zeros(3)
            d[: vec.size] = vec
            d2 = np.array([d[i], d[j]])
            norm = float(np.linalg.norm(d))
            if norm > 0 and np.linalg.norm(d2) > 1e-6 * norm:
                tail = np.array([p[i], p[j]]) - 0.15 * size * d2 / np.linalg.norm(d2)
                ax.update_datalim([tuple(tail)])
                ax.annotate(
                    "",
                    xy=(p[i], p[j]),
                    xytext=tuple(tail),
                    zorder=6,
                    arrowprops={
                        "arrowstyle": "-|>",
                        "color": "C3",
                        "lw": 1.8,
                        "mutation_scale": 14,
                        "shrinkA": 0,
                        "shrinkB": 0,
                    },
                )
                ax.plot([], [], color="C3", lw=1.8, label=label("force"))
            else:  # along the normal of this view
                ax.plot(p[i], p[j], "o", color="C3", ms=7, mfc="none", mew=1.8, zorder=6, label=label("force"))
        else:
            mz = vec[-1] if vec.size else 0.0
            marker = r"$\circlearrowleft$" if mz >= 0 else r"$\circlearrowright$"
            ax.plot(p[i], p[j], marker=marker, ls="none", color="C3", ms=13, zorder=6, label=label("moment"))


def _figsize(pts: np.ndarray, panels: list[tuple[int, int]], width: float) -> tuple[float, float]:
    """Width per panel and a height that follows the data's aspect (a slender beam gets a flat figure)."""
    ext = np.ptp(pts, axis=0) + 0.16 * float(np.ptp(pts, axis=0).max())
    aspect = max(ext[j] / ext[i] for i, j in panels)
    return width * len(panels), width * min(max(aspect, 0.45), 1.0) + 1.0


def _limits(ax, pts: np.ndarray, i: int, j: int) -> None:
    """Equal axes around ``pts`` (fixed: lines updated later in an animation do not rescale them)."""
    ax.update_datalim(pts[:, [i, j]])
    ax.margins(0.08)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel(f"{AXIS_NAMES[i]} (m)")
    ax.set_ylabel(f"{AXIS_NAMES[j]} (m)")
    ax.grid(True, lw=0.4, alpha=0.5)


def draw_shapes(path: Path, model: Model, qs, lams=None, title: str = "", per_element: int = 8) -> Path:
    """``path`` (PNG): the centrelines of ``qs`` over the reference; with ``lams``, coloured by load factor."""
    from .plotting import pyplot

    plt = pyplot()
    qs = [np.asarray(q, dtype=float) for q in qs]
    _, ref = centreline(model, model.q_ref, per_element)
    shapes = [centreline(model, q, per_element)[1] for q in qs]
    f = magnification(ref, shapes)
    drawn = [ref + f * (s - ref) for s in shapes]
    allpts = np.vstack([ref, *drawn])
    panels = _panels(allpts, model.beam.dim)
    size = float(np.ptp(allpts, axis=0).max())
    fig, axes = plt.subplots(1, len(panels), figsize=_figsize(allpts, panels, 6.4), squeeze=False)
    cmap = plt.get_cmap("viridis")
    span = (min(lams), max(lams)) if lams is not None else (0.0, 1.0)
    norm = plt.Normalize(*span) if span[1] > span[0] else plt.Normalize(span[0] - 1, span[0] + 1)
    for ax, (i, j) in zip(axes[0], panels, strict=True):
        ax.plot(ref[:, i], ref[:, j], "--", color="0.55", lw=1.2, label="reference")
        for k, s in enumerate(drawn):
            if lams is None:
                ax.plot(s[:, i], s[:, j], "-", color="C0", lw=2.0, label="deformed" if k == 0 else "_nolegend_")
            else:
                ax.plot(s[:, i], s[:, j], "-", color=cmap(norm(lams[k])), lw=1.8)
        q_marks = model.q_ref + f * (qs[-1] - model.q_ref)
        _draw_marks(ax, model, q_marks, i, j, size, set())
        _limits(ax, allpts, i, j)
        if len(panels) > 1:
            ax.set_title(f"{AXIS_NAMES[i]}–{AXIS_NAMES[j]} projection", fontsize=9)
    axes[0][0].legend(loc="best", fontsize=8, framealpha=0.9)
    if lams is not None:
        sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=list(axes[0]), label="load factor λ", shrink=0.85)
    text = title + (f" (displacements × {f:g})" if f != 1.0 else "")
    if text:
        fig.suptitle(text, fontsize=11)
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return Path(path)


def animate(
    path: Path, model: Model, times, qs, label: str = "t = {:.4g} s", per_element: int = 8, fps: int = 20
) -> Path:
    """``path`` (GIF): one frame per state of ``qs`` (all drawn; sample them with :func:`frame_indices`).

    Rendered by matplotlib with blitting (the axes drawn once, the centreline per frame) and written by
    pillow: 200 frames take about a second, against some 25 s through ``PillowWriter``, which redraws the
    whole figure per frame."""
    from .plotting import pyplot

    plt = pyplot()
    from PIL import Image  # pillow: a dependency of matplotlib

    _, ref = centreline(model, model.q_ref, per_element)
    shapes = [centreline(model, np.asarray(q, dtype=float), per_element)[1] for q in qs]
    f = magnification(ref, shapes)
    drawn = [ref + f * (s - ref) for s in shapes]
    allpts = np.vstack([ref, *drawn])
    panels = _panels(allpts, model.beam.dim)
    fig, axes = plt.subplots(1, len(panels), figsize=_figsize(allpts, panels, 5.0), squeeze=False)
    lines, traces = [], []
    for ax, (i, j) in zip(axes[0], panels, strict=True):
        ax.plot(ref[:, i], ref[:, j], "--", color="0.55", lw=1.0, label="reference")
        traces.append(ax.plot([], [], "-", color="C1", lw=0.8, alpha=0.7, label="path of X = L")[0])
        lines.append(ax.plot([], [], "-", color="C0", lw=2.0, label="centreline")[0])
        for kind, at in _support_marks(model):
            (p,), _ = point(model.dofs, model.q_ref, [at])
            ax.plot(p[i], p[j], SUPPORT_MARKERS.get(kind, "o"), color="k", ms=7, mfc="white", mew=1.4, zorder=5)
        _limits(ax, allpts, i, j)
    axes[0][0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, fontsize=7, frameon=False)
    head = fig.suptitle("", fontsize=10, x=0.98, ha="right")
    note = f" (displacements × {f:g})" if f != 1.0 else ""
    fig.set_dpi(80)
    for artist in (*lines, *traces, head):
        artist.set_animated(True)  # drawn per frame over the background, which is drawn once (blitting)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k, (t, s) in enumerate(zip(times, drawn, strict=True)):
        tip = np.array([d[-1] for d in drawn[: k + 1]])
        canvas.restore_region(background)
        for ax, line, trace, (i, j) in zip(axes[0], lines, traces, panels, strict=True):
            line.set_data(s[:, i], s[:, j])
            trace.set_data(tip[:, i], tip[:, j])
            ax.draw_artist(trace)
            ax.draw_artist(line)
        head.set_text(label.format(float(t)) + f"  [{k + 1}/{len(drawn)}]" + note)
        fig.draw_artist(head)
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    plt.close(fig)
    palette = images[-1].quantize(colors=64)  # one palette (from the last frame, which has every colour)
    frames = [im.quantize(palette=palette) for im in images]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=round(1000 / fps), loop=0)
    return Path(path)


# ---- VTK ---------------------------------------------------------------------------------------------
def write_vtk_series(out: Path, model: Model, times, qs, name: str = "frames", per_element: int = 8) -> Path:
    """``out/name.pvd`` and ``out/name/frame_NNNNN.vtp`` (:mod:`ancf_casadi.vtk`), one frame per state of
    ``qs`` at ``times``: the centreline with point data ``displacement`` and ``X``."""
    folder = Path(out) / name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("frame_*.vtp"):  # a previous, longer run must not leave frames behind
        old.unlink()
    _, ref = centreline(model, model.q_ref, per_element)
    entries = []
    for k, (t, q) in enumerate(zip(times, qs, strict=True)):
        xs, pos = centreline(model, q, per_element)
        write_polylines(folder / f"frame_{k:05d}.vtp", [pos], {"displacement": [pos - ref], "X": [xs]})
        entries.append((float(t), f"{name}/frame_{k:05d}.vtp"))
    return write_collection(Path(out) / f"{name}.pvd", entries)


# ---- the command line's outputs -------------------------------------------------------------------------
def write_outputs(
    out: Path, model: Model, qs, keys=None, kind: str = "static", options: PictureOptions | None = None, title: str = ""
) -> tuple[list[Path], list[str]]:
    """Write the pictures of a run into ``out``: (files written, warning lines).  Never raises: a picture
    that fails becomes a warning, so that drawing never changes the outcome of a solve.

    ``kind`` is ``"static"`` (one state in ``qs``), ``"path"`` (``keys`` the load factors) or
    ``"dynamic"`` (``keys`` the times).  ``shape.csv`` is the last state (static result, path end point);
    a state that is not finite (a diverged solve) is not drawn.
    """
    opt = options or PictureOptions()
    qs = [np.asarray(q, dtype=float) for q in qs]
    keys = [0.0] * len(qs) if keys is None else [float(k) for k in keys]
    keep = [k for k, q in enumerate(qs) if np.all(np.isfinite(q))]
    qs, keys = [qs[k] for k in keep], [keys[k] for k in keep]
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
    if kind != "dynamic" and opt.png:
        picked = [len(qs) - 1]
        if kind == "path":  # six shapes along the path; the unloaded start only if it is not the reference
            start = 0 if np.abs(qs[0] - model.q_ref).max() > 1e-9 * model.beam.length or len(qs) == 1 else 1
            picked = [start + int(k) for k in frame_indices(len(qs) - start, 6)]
        lams = [keys[k] for k in picked] if kind == "path" else None
        attempt("shape.png", True, draw_shapes, out / "shape.png", model, [qs[k] for k in picked], lams, title, pe)
    frames = [int(k) for k in frame_indices(len(qs), opt.max_frames)]
    f_keys, f_qs = [keys[k] for k in frames], [qs[k] for k in frames]
    if kind != "static" and opt.vtk:
        attempt("frames.pvd", False, write_vtk_series, out, model, f_keys, f_qs, "frames", pe)
    if kind != "static" and opt.animate:
        label = "t = {:.4g} s" if kind == "dynamic" else "λ = {:.4g}"
        attempt("animation.gif", True, animate, out / "animation.gif", model, f_keys, f_qs, label, pe)
    if missing:
        warned.append(f"figures need matplotlib (pip install 'ancf_casadi[plot]'): {', '.join(missing)} not written")
    return written, warned
