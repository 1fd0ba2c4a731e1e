"""The studies' figures as a reader sees them: no legend over a line (Table 5's legend covered the
Euler–Bernoulli line), the converged tips apart (a log panel of their distance from the reference), every
mesh of the NE iteration history visible (a marker per mesh, and a panel of each one's convergence), the
tests' bound drawn where the tests put it, and the animation's axis labels inside the frame.

The table figures are drawn from the paper's printed values (``studies/data/paper_tables.csv``) shifted as our
rows are, with no solve: the layout is what is tested, not the numbers."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.transforms import Bbox

from ancf_casadi.results import figures
from ancf_casadi_studies import static_tables as st


def _rows(case: st.Case, paper: dict, shift: float, scale: float = 1.0) -> list[dict]:
    rows = []
    for element in st.ELEMENTS:
        for n in st.MESHES:
            ref = paper[(case.name, element, n)]
            uy = ref * scale + shift
            rows.append({"case": case.name, "element": element, "n_elements": n, "tip_ux": 0.0, "tip_uy": uy})
            rows[-1].update(paper_tip_uy=ref, abs_error=abs(uy - ref))
    return rows


def _draw(monkeypatch, tmp_path, case_name: str) -> list:
    case, paper = st.CASES[case_name], st.paper_values()
    res = st.TableResults(case, _rows(case, paper, 2e-9), _rows(case, paper, 0.0, 0.97))
    res.histories = {n: {"ipopt": list(np.linspace(0, -0.02, 11)), "newton": [0.0, -0.02, -0.02]} for n in st.MESHES}
    drawn = []
    original = st.save_figure

    def keep(fig, path, rect=None):
        original(fig, path, rect) if rect is not None else original(fig, path)
        FigureCanvasAgg(fig).draw()  # as written (the figure is closed: its own canvas is gone)
        drawn.append(fig)
        return path

    monkeypatch.setattr(st, "save_figure", keep)
    st._plot(res, tmp_path, case_name)
    return drawn


def _line_points(line) -> np.ndarray:
    """Display points along a drawn line (its segments sampled, so that a horizontal line counts all along)."""
    xy = line.get_transform().transform(np.column_stack(line.get_data()).astype(float))
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) < 2:
        return xy
    s = np.linspace(0.0, 1.0, 60)[:, None]
    return np.vstack([a + s * (b - a) for a, b in zip(xy[:-1], xy[1:], strict=True)])


def _legend_boxes(fig) -> list[Bbox]:
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    renderer = fig.canvas.get_renderer()  # the Agg canvas of _draw
    return [lg.get_window_extent(renderer) for lg in legends]


@pytest.mark.parametrize("case_name", ["thick_force", "slender_force"])
def test_no_legend_covers_a_line_of_the_table_figure(monkeypatch, tmp_path, case_name):
    fig = _draw(monkeypatch, tmp_path, case_name)[0]
    boxes = _legend_boxes(fig)
    assert boxes
    for ax in fig.axes:
        for line in ax.get_lines():
            pts = _line_points(line)
            for box in boxes:
                x, y = pts[:, 0], pts[:, 1]
                inside = (x > box.x0) & (x < box.x1) & (y > box.y0) & (y < box.y1)
                assert not np.any(inside), (ax.get_title(), line.get_label())


def test_converged_tips_are_apart_and_the_bound_is_the_tests_one(monkeypatch, tmp_path):
    fig = _draw(monkeypatch, tmp_path, "slender_force")[0]
    titles = [ax.get_title() for ax in fig.axes]
    zoom = fig.axes[titles.index("distance from the reference (o: paper clamp, s: full)")]
    assert zoom.get_yscale() == "log"
    err = fig.axes[titles.index("agreement with the printed values")]
    bounds = [ln.get_ydata()[0] for ln in err.get_lines() if "bound" in ln.get_label()]
    assert bounds == [st.BOUND_M] and st.BOUND_M == 5e-8  # tests/studies/test_study_registry.py asserts 5e-8


def test_every_mesh_of_the_iteration_history_has_its_own_marker(monkeypatch, tmp_path):
    fig = _draw(monkeypatch, tmp_path, "slender_force")[1]
    ax = fig.axes[0]
    ipopt = [ln for ln in ax.get_lines() if ln.get_label().startswith("IPOPT")]
    assert len(ipopt) == len(st.MESHES)
    assert len({ln.get_marker() for ln in ipopt}) == len(ipopt)
    assert len({ln.get_markersize() for ln in ipopt}) == len(ipopt)  # the coarse drawn larger, under the fine
    assert len(fig.axes) == 2 and fig.axes[1].get_yscale() == "log"  # each mesh's convergence


def test_the_animation_keeps_its_axis_labels_inside_the_frame(monkeypatch, tmp_path):
    import matplotlib.pyplot as plt
    from models import pendulum

    closed = []
    close = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: closed.append(fig) or close(fig))
    model = pendulum("ne", 2)
    figures.animate(tmp_path / "a.gif", model, [0.0, 0.1], [model.q_ref, model.q_ref])
    fig = closed[0]
    renderer = FigureCanvasAgg(fig).get_renderer()
    frame = fig.bbox
    for ax in fig.axes:
        for label in (ax.xaxis.label, ax.yaxis.label):
            box = label.get_window_extent(renderer)
            assert box.x0 >= frame.x0 and box.y0 >= frame.y0 and box.x1 <= frame.x1 and box.y1 <= frame.y1, (
                label.get_text(),
                box,
                frame,
            )


def test_a_dynamic_headline_says_where_a_run_stopped():
    from types import SimpleNamespace

    from ancf_casadi.status import Status
    from ancf_casadi_studies import _dynamics as dyn

    def run(status, t_end, tip):
        t = np.linspace(0.0, t_end, 3)
        path = np.array([[1.0, 0.0], [1.0, 0.0], tip])
        return SimpleNamespace(
            model=SimpleNamespace(moving_supports=True), point_history=lambda: path, t=t, status=status
        )

    line = dyn.headline(
        {
            "trajectories": {
                "ne": run(Status.CONVERGED, 0.5, (0.1, -0.9)),
                "x": run(Status.NEWTON_FAILED, 0.01, (1.0, 0.0)),
            }
        }
    )
    assert line == "tip at t = 0.5 s: ne (0.1000, -0.9000) m, x (1.0000, 0.0000) m newton_failed at t = 0.01 s"
