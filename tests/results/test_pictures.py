"""Pictures of the structure: shape tables, figures, animations and the VTK time series."""

from __future__ import annotations

import json
import re
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scenes import BASE_DYNAMIC, BASE_PATH, BASE_STATIC, run_in_process

import ancf_casadi as ac
from ancf_casadi import results
from ancf_casadi.results import figures, pictures


def _csv(path):
    header, *rows = path.read_text().splitlines()
    values = {"true": 1.0, "false": 0.0}
    return header.split(","), np.array([[values.get(v, v) for v in r.split(",")] for r in rows], dtype=float)


def _solve(tmp_path, text, *extra):
    tmp_path.mkdir(parents=True, exist_ok=True)
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, stdout, stderr = run_in_process(["solve", str(scene), "--out", str(out), *extra])
    return code, stderr, out


# ---- shape.csv ---------------------------------------------------------------------------------------
def test_shape_of_a_cantilever_under_a_small_tip_load_is_the_euler_bernoulli_curve(tmp_path):
    """w(X) = P X^2 (3L - X) / (6 EI) (Euler–Bernoulli), and the shortening of the inextensible line,
    u(X) = -(1/2) int_0^X w'^2 = -(P / 2EI)^2 (4 L^2 X^3 / 3 - L X^4 + X^5 / 5) / 2 (-alpha^2 L / 15 at the
    tip, alpha = P L^2 / EI = 3e-4).  The cable's cubic Hermite interpolation holds the cubic w exactly, so
    the mesh adds no error to w; what is left is the geometric nonlinearity, of relative order alpha^2 ~ 1e-7:
    the bound is 1e-6 of the tip deflection.  In x the next terms are of relative order alpha (and the axial
    stretch P sin(theta) / EA ~ 1e-13): the bound is 1e-2 of the shortening.  Both lie far above the Newton
    tolerance."""
    L, n = 1.0, 4
    beam = ac.Beam("cable", L, 0.01, 0.01, n)
    ei = 2e11 * beam.second_moment
    P = 3e-4 * ei / L**2
    model = ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)], [ac.PointForce(L, (0.0, -P))])
    sol = ac.solve_static(model, ac.Newton(tol=1e-12))
    pictures.write_shape_csv(tmp_path / "shape.csv", model, sol.q)
    header, rows = _csv(tmp_path / "shape.csv")
    assert header == ["member", "X", "x", "y", "z"]
    assert len(rows) == 8 * n + 1 and np.all(rows[:, 0] == 0)
    X = rows[:, 1]
    w = P * X**2 * (3 * L - X) / (6 * ei)
    w_tip = P * L**3 / (3 * ei)
    np.testing.assert_allclose(-rows[:, 3], w, rtol=0, atol=1e-6 * w_tip)
    u = -((P / (2 * ei)) ** 2) * (4 * L**2 * X**3 / 3 - L * X**4 + X**5 / 5) / 2
    np.testing.assert_allclose(u[-1], -(3e-4**2) * L / 15, rtol=1e-12)
    np.testing.assert_allclose(rows[:, 2] - X, u, rtol=0, atol=1e-2 * abs(u[-1]))
    assert np.all(rows[:, 4] == 0)
    assert np.ptp(np.diff(X)) < 1e-12 and X[0] == 0.0 and X[-1] == L


@pytest.mark.parametrize("element", ["cable", "cable5", "ne", "cable3d"])
def test_samples_at_the_nodes_are_the_node_positions(tmp_path, element):
    beam = ac.Beam(element, 1.0, 0.02, 0.02, 3)
    law = ac.Law.ISOTROPIC if beam.dim == 3 else ac.Law.PLANE_STRESS
    model = ac.Model(beam, ac.Material(law, 2e11, 0.3), [ac.Clamp(0.0)])
    rng = np.random.default_rng(7)
    q = model.q_ref + 0.05 * rng.standard_normal(model.q_ref.size)  # any state: interpolation, not mechanics
    pictures.write_shape_csv(tmp_path / "shape.csv", model, q, per_element=5)
    _, rows = _csv(tmp_path / "shape.csv")
    nodes = np.array(results.node_positions(model.dofs, q))
    np.testing.assert_array_equal(rows[::5, 2:], nodes)  # the same interpolation, written exactly
    np.testing.assert_allclose(rows[[0, -1], 1], [0.0, 1.0])


@pytest.mark.parametrize("element", ["cable", "ne", "shen"])
def test_the_sampled_centreline_is_the_element_interpolation(element):
    """The batched sampler against :func:`ancf_casadi.model.points.point`, point by point, at a random state."""
    beam = ac.Beam(element, 2.0, 0.05, 0.04, 3)
    law = ac.Law.ISOTROPIC if beam.dim == 3 else ac.Law.PLANE_STRESS
    model = ac.Model(beam, ac.Material(law, 2e11, 0.3), [ac.Clamp(0.0)])
    q = model.q_ref + 0.05 * np.random.default_rng(3).standard_normal(model.q_ref.size)
    line = pictures.Centreline(model, 8)
    expected = np.array([results.point(model.dofs, q, [x])[0][0] for x in line.x])
    np.testing.assert_allclose(line(q)[:, : beam.dim], expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(line.x, np.linspace(0.0, 2.0, 25), rtol=0, atol=1e-15)


# ---- the command line --------------------------------------------------------------------------------
def test_static_solve_writes_shape_csv_and_png(tmp_path):
    from PIL import Image

    code, stderr, out = _solve(tmp_path, BASE_STATIC)
    assert code == 0, stderr
    result = json.loads((out / "result.json").read_text())
    _, rows = _csv(out / "shape.csv")
    np.testing.assert_allclose(rows[-1, 2:], result["tip"]["position"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rows[::8, 2:], result["nodes"], rtol=0, atol=1e-12)
    with Image.open(out / "shape.png") as im:
        assert im.format == "PNG" and im.size[0] > 400


def test_no_png_and_animate_on_a_static_scene(tmp_path):
    code, stderr, out = _solve(tmp_path, BASE_STATIC, "--no-png")
    assert code == 0 and (out / "shape.csv").exists() and not (out / "shape.png").exists()
    code, stderr, out = _solve(tmp_path / "b", BASE_STATIC, "--animate")
    assert code == 2 and stderr.startswith("ancf-casadi: error: animate: a static analysis"), stderr
    assert len(stderr.strip().splitlines()) == 1 and not out.exists()
    code, stderr, out = _solve(tmp_path / "c", BASE_DYNAMIC, "--vtk", "--max-frames", "1")
    assert code == 2 and stderr.startswith("ancf-casadi: error: max_frames:"), stderr
    assert not out.exists()


def test_path_writes_the_end_shape_and_the_shapes_at_every_point(tmp_path):
    code, stderr, out = _solve(tmp_path, BASE_PATH, "--path-shapes")
    assert code == 0, stderr
    _, path = _csv(out / "path.csv")
    header, shapes = _csv(out / "path_shapes.csv")
    assert header == ["point", "lambda", "member", "X", "x", "y", "z"]
    n = 3 * 8 + 1
    assert len(shapes) == n * len(path)
    np.testing.assert_allclose(shapes[::n, 1], path[:, 0], rtol=1e-11)
    tip = shapes[n - 1 :: n, 4:6] - [1.0, 0.0]  # the free end of each point, as path.csv's displacement
    np.testing.assert_allclose(tip, path[:, 1:3], rtol=0, atol=1e-11)
    _, end = _csv(out / "shape.csv")
    np.testing.assert_allclose(end, shapes[-n:, 2:], rtol=0, atol=1e-12)
    assert (out / "shape.png").stat().st_size > 0


def test_dynamic_run_writes_an_animation_and_a_vtk_series(tmp_path):
    from PIL import Image

    code, stderr, out = _solve(tmp_path, BASE_DYNAMIC, "--animate", "--vtk", "--max-frames", "3")
    assert code == 0, stderr
    _, traj = _csv(out / "trajectory.csv")  # 5 stored states: t = 0, 1, ..., 4 ms
    assert len(traj) == 5
    with Image.open(out / "animation.gif") as im:
        assert im.format == "GIF" and im.n_frames == 3
    sets = ET.parse(out / "frames.pvd").getroot().findall("./Collection/DataSet")
    times = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(times, traj[[0, 2, 4], 0], rtol=0, atol=1e-15)  # first, middle, last
    for d, row in zip(sets, traj[[0, 2, 4]], strict=True):
        piece = ET.parse(out / d.get("file")).getroot().find("./PolyData/Piece")
        assert piece.get("NumberOfPoints") == str(3 * 8 + 1) and piece.get("NumberOfLines") == "1"
        pts = np.array(piece.find("./Points/DataArray").text.split(), dtype=float).reshape(-1, 3)
        np.testing.assert_allclose(pts[-1], row[1:4], rtol=0, atol=1e-9)  # the tip, as trajectory.csv
        arrays = {a.get("Name"): a for a in piece.iter("DataArray")}
        disp = np.array(arrays["displacement"].text.split(), dtype=float).reshape(-1, 3)
        X = np.array(arrays["X"].text.split(), dtype=float)
        np.testing.assert_allclose(disp, pts - np.c_[X, 0 * X, 0 * X], rtol=0, atol=1e-12)
        assert arrays["connectivity"].text.split() == [str(i) for i in range(len(X))]
        assert arrays["offsets"].text.split() == [str(len(X))]
    assert not (out / "shape.png").exists()


def test_a_picture_that_fails_is_a_warning_not_a_failed_solve(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("no canvas")

    monkeypatch.setattr(figures, "draw_shapes", broken)
    code, stderr, out = _solve(tmp_path, BASE_STATIC)
    assert code == 0, stderr
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "converged"
    assert any("shape.png not written (RuntimeError: no canvas)" in w for w in result["warnings"])
    assert "warning: pictures: shape.png" in stderr and (out / "shape.csv").exists()


def test_without_matplotlib_the_tables_and_vtk_are_written_with_one_warning(tmp_path, monkeypatch):
    import ancf_casadi.results.plotting

    def missing():
        raise ImportError("figures need matplotlib")

    monkeypatch.setattr(ancf_casadi.results.plotting, "pyplot", missing)
    model = ac.Model(ac.Beam("cable", 1.0, 0.01, 0.01, 2), ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)])
    qs = [model.q_ref, model.q_ref + 1e-3]
    opt = pictures.PictureOptions(path_shapes=True, animate=True, vtk=True)
    files, warned = pictures.write_outputs(tmp_path, model, qs, [0.0, 1.0], "path", opt)
    assert {f.name for f in files} == {"shape.csv", "path_shapes.csv", "frames.pvd"}
    assert len(warned) == 1 and "matplotlib" in warned[0] and "shape.png, animation.gif" in warned[0]


def test_a_dynamic_run_writes_an_mp4_with_every_frame(tmp_path):
    from ancf_casadi.results.video import find_ffmpeg

    if find_ffmpeg() is None:
        pytest.skip("no ffmpeg (on PATH or from imageio-ffmpeg)")
    code, stderr, out = _solve(tmp_path, BASE_DYNAMIC, "--animate", "mp4", "--max-frames", "4")
    assert code == 0, stderr
    assert not (out / "animation.gif").exists()
    probe = subprocess.run(
        [find_ffmpeg(), "-hide_banner", "-i", str(out / "animation.mp4"), "-map", "0:v", "-f", "null", "-"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    frames = [int(m) for m in re.findall(r"frame=\s*(\d+)", probe.stderr)]
    assert frames and frames[-1] == 4  # the frames asked for, decoded back
    assert "h264" in probe.stderr


def test_an_mp4_without_ffmpeg_falls_back_to_a_gif_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setattr(pictures, "find_ffmpeg", lambda: None)
    model = ac.Model(ac.Beam("cable", 1.0, 0.01, 0.01, 2), ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)])
    qs = [model.q_ref, model.q_ref + 1e-3]
    opt = pictures.PictureOptions(png=False, animate=True, video="mp4")
    files, warned = pictures.write_outputs(tmp_path, model, qs, [0.0, 1.0], "dynamic", opt)
    assert [f.name for f in files] == ["animation.gif"]
    assert len(warned) == 1 and warned[0].startswith("animation.mp4 needs ffmpeg")


def test_an_unknown_animation_format_names_the_option():
    with pytest.raises(ValueError, match="^video: "):
        pictures.PictureOptions(video="avi")


# ---- helpers -----------------------------------------------------------------------------------------
def test_frames_are_bounded_and_evenly_spread():
    k = pictures.frame_indices(1001, 200)
    assert len(k) == 200 and k[0] == 0 and k[-1] == 1000
    assert np.ptp(np.diff(k)) <= 1
    assert list(pictures.frame_indices(4, 200)) == [0, 1, 2, 3]


def test_small_displacements_are_magnified_and_large_ones_are_not():
    ref = np.c_[np.linspace(0, 1, 9), np.zeros(9), np.zeros(9)]
    small = ref + [0.0, 1e-4, 0.0]
    f = figures.magnification(ref, [small])
    mantissa = f / 10 ** np.floor(np.log10(f))
    assert np.isclose(mantissa, 1) or np.isclose(mantissa, 2) or np.isclose(mantissa, 5)
    assert 0.06 <= f * 1e-4 <= 0.15  # the magnified displacement: a visible fraction of the size
    assert figures.magnification(ref, [ref + [0.0, 0.1, 0.0]]) == 1.0
    assert figures.magnification(ref, [ref]) == 1.0


def test_picture_options_name_the_bad_parameter():
    with pytest.raises(ValueError, match=r"^max_frames:"):
        pictures.PictureOptions(max_frames=1)
    with pytest.raises(ValueError, match=r"^per_element:"):
        pictures.PictureOptions(per_element=0)


def test_vtk_writer_refuses_empty_or_single_point_lines(tmp_path):
    from ancf_casadi.results.vtk import write_polylines

    with pytest.raises(ValueError, match=r"^lines:"):
        write_polylines(tmp_path / "a.vtp", [], {})
    with pytest.raises(ValueError, match=r"^lines:"):
        write_polylines(tmp_path / "a.vtp", [np.zeros((1, 3))], {})
