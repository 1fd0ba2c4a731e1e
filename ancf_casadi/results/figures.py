"""Figures of the structure (matplotlib, imported lazily): the deformed shape over the reference and
animations of the centreline.

- :func:`draw_shapes`: the deformed structure over the reference (dashed grey), supports and load points
  marked, equal axes in m; several shapes are coloured by their load factor.  A spatial beam is drawn in
  two projections: the plane of its two largest extents and the largest against the third.  Displacements
  below 5 % of the size are magnified (by 1, 2 or 5 times a power of ten, said in the title) so that the
  picture shows them; the tables of :mod:`ancf_casadi.results.pictures` keep true values.
- :func:`animate`: a GIF of the centreline (matplotlib with blitting, written by pillow, which comes with
  matplotlib), or an MP4 through ffmpeg (:mod:`ancf_casadi.results.video`), the axes fixed over the whole run.

Without matplotlib (``pip install 'ancf_casadi[plot]'``) both raise ImportError.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.model.points import point
from ancf_casadi.results.centreline import Centreline
from ancf_casadi.results.video import find_ffmpeg, write_mp4

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model
    from ancf_casadi.model.dofs import DofMap

AXIS_NAMES = ("x", "y", "z")
SUPPORT_MARKERS = {"clamp": "s", "rotating_clamp": "s", "pin": "^", "prescribed": "D"}
MAGNIFY_BELOW = 0.05  # displacements below this fraction of the size are magnified in figures
MAGNIFIED_TO = 0.15  # ... to about this fraction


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


def _load_marks(model: Model) -> list[tuple[str, float, np.ndarray, DofMap]]:
    """(kind, X, vector, numbering of its member) of the point loads: a force's direction, a moment's components."""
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
        marks.append((ld.kind, float(at), vec, _at(model, ld)))
    return marks


def _support_marks(model: Model) -> list[tuple[str, float, DofMap]]:
    """(kind, X, numbering of its member) of the supports at a point."""
    return [(c.kind, float(c.at), _at(model, c)) for c in model.constraints if getattr(c, "at", None) is not None]


def _at(model: Model, item) -> DofMap:
    """The numbering of the member an item (support, load) names (the beam itself for a single beam)."""
    return model.dofs.member(getattr(item, "member", None))


def _draw_marks(ax, model: Model, q_draw, i: int, j: int, size: float, labelled: set) -> None:
    def label(name: str) -> str:
        if name in labelled:
            return "_nolegend_"
        labelled.add(name)
        return name

    for kind, at, dofs in _support_marks(model):
        (p,), _ = point(dofs, q_draw, [at])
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
    for kind, at, vec, dofs in _load_marks(model):
        (p,), _ = point(dofs, q_draw, [at])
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


def _drawn(model: Model, qs, per_element: int):
    """(reference, shapes as drawn, their magnification, all points, panels) of the centrelines of ``qs``."""
    sampler = Centreline(model, per_element)
    ref, shapes = sampler(model.q_ref), [sampler(q) for q in qs]
    f = magnification(ref, shapes)
    drawn = [ref + f * (s - ref) for s in shapes]
    allpts = np.vstack([ref, *drawn])
    return ref, drawn, f, allpts, _panels(allpts, model.beam.dim)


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


def draw_shapes(path: Path, model: Model, qs, lams=None, title: str = "", per_element: int = 8, stable=None) -> Path:
    """``path`` (PNG): the centrelines of ``qs`` over the reference; with ``lams``, coloured by load factor,
    and with ``stable`` (a flag per shape) the unstable equilibria dotted."""
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    qs = [np.asarray(q, dtype=float) for q in qs]
    ref, drawn, f, allpts, panels = _drawn(model, qs, per_element)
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
            elif stable is not None and not stable[k]:
                first = k == min(m for m, ok in enumerate(stable) if not ok)
                ax.plot(s[:, i], s[:, j], ":", color=cmap(norm(lams[k])), lw=1.8, label="unstable" if first else None)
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
    """``path`` (GIF, or MP4 where the name ends in ``.mp4``): one frame per state of ``qs``, all drawn
    (:func:`ancf_casadi.results.pictures.frame_indices` samples).

    Rendered by matplotlib with blitting (the axes drawn once, the centreline per frame) and written by
    pillow, rather than by ``PillowWriter``, which redraws the whole figure for every frame
    (``benchmarks/bench_pictures.py`` measures both)."""
    from ancf_casadi.results.plotting import pyplot

    plt = pyplot()
    from PIL import Image  # pillow: a dependency of matplotlib

    ref, drawn, f, allpts, panels = _drawn(model, qs, per_element)
    fig, axes = plt.subplots(1, len(panels), figsize=_figsize(allpts, panels, 5.0), squeeze=False)
    lines, traces = [], []
    for ax, (i, j) in zip(axes[0], panels, strict=True):
        ax.plot(ref[:, i], ref[:, j], "--", color="0.55", lw=1.0, label="reference")
        traces.append(ax.plot([], [], "-", color="C1", lw=0.8, alpha=0.7, label="path of X = L")[0])
        lines.append(ax.plot([], [], "-", color="C0", lw=2.0, label="centreline")[0])
        for kind, at, dofs in _support_marks(model):
            (p,), _ = point(dofs, model.q_ref, [at])
            ax.plot(p[i], p[j], SUPPORT_MARKERS.get(kind, "o"), color="k", ms=7, mfc="white", mew=1.4, zorder=5)
        _limits(ax, allpts, i, j)
    axes[0][0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, fontsize=7, frameon=False)
    head = fig.suptitle("", fontsize=10, x=0.98, ha="right")
    note = f" (displacements × {f:g})" if f != 1.0 else ""
    fig.set_dpi(80)
    # the axis labels inside the frame, the legend and the time line above the panels (room at the top)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.9))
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
        images.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    if Path(path).suffix == ".mp4":
        exe = find_ffmpeg()
        if exe is None:
            raise ImportError("animation.mp4 needs ffmpeg (on PATH, or pip install 'ancf_casadi[video]')")
        return write_mp4(Path(path), images, fps, exe)
    gif = [Image.fromarray(im) for im in images]
    palette = gif[-1].quantize(colors=64)  # one palette (from the last frame, which has every colour)
    frames = [im.quantize(palette=palette) for im in gif]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=round(1000 / fps), loop=0)
    return Path(path)
