"""Fast runs of the structure studies (``arch``, ``bend45``, ``lee_frame``): outputs as specified, and the
coarse meshes of the fast runs within a loose, stated tolerance of the exact rods."""

import csv
import json

import pytest
from conftest import run_cli

from ancf_casadi_studies import arch, bend45, lee_frame


def _rows(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def arch_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("arch")
    arch.save(arch.run(fast=True, progress=False), out)
    return out


def test_arch_fast(arch_out):
    rows = _rows(arch_out / "arch.csv")
    assert list(rows[0]) == list(arch.COLUMNS)
    assert {r["element"] for r in rows} == {"shooting", "cable5"}
    summary = json.loads((arch_out / "arch_summary.json").read_text())
    assert summary["reference_limit_load"] == pytest.approx(8.97, abs=5e-3)  # DaDeppo & Schmidt (1975)
    conv = _rows(arch_out / "arch_convergence.csv")
    # cable5, 16 elements: a coarse mesh of the 215-degree arch; its limit load is within 1 % of the rod
    assert float(conv[0]["error_vs_rod"]) < 1e-2
    stable = [r["stable"] == "True" for r in rows if r["element"] == "cable5"]
    assert stable[0] and not all(stable)  # the path passes the limit point onto the unstable branch
    assert (arch_out / "arch.png").stat().st_size > 10_000


def test_bend45_fast(tmp_path):
    bend45.save(bend45.run(fast=True, progress=False), tmp_path)
    rows = _rows(tmp_path / "bend45.csv")
    assert list(rows[0]) == list(bend45.COLUMNS)
    conv = {int(r["n_elements"]): r for r in _rows(tmp_path / "bend45_convergence.csv")}
    # omsh3d with the torsion factor J / I_p: 32 elements within 0.5 % of the rod, error falling with the mesh
    assert float(conv[32]["error_vs_rod"]) < 5e-3
    assert float(conv[32]["error_vs_rod"]) < float(conv[16]["error_vs_rod"]) / 4
    summary = json.loads((tmp_path / "bend45_summary.json").read_text())
    assert summary["rod_vs_bathe_bolourchi"] < 1e-2
    assert (tmp_path / "bend45.png").stat().st_size > 10_000


def test_lee_frame_fast(tmp_path):
    lee_frame.save(lee_frame.run(fast=True, progress=False), tmp_path)
    rows = _rows(tmp_path / "lee_frame.csv")
    assert list(rows[0]) == list(lee_frame.COLUMNS)
    conv = _rows(tmp_path / "lee_frame_convergence.csv")[0]
    # cable, 10 elements per member: both limit points within 1 % of the rod and of Table 11
    for key in ("error1_vs_rod", "error2_vs_rod", "error1_vs_table11", "error2_vs_table11"):
        assert float(conv[key]) < 1e-2, key
    summary = json.loads((tmp_path / "lee_frame_summary.json").read_text())
    # load control stops before the first limit point (18.56): Newton finds no equilibrium beyond it
    assert summary["load_control"]["status"] != "converged"
    assert summary["load_control"]["last_load"] < 18.6
    arc = [float(r["load"]) for r in rows if r["element"] == "cable"]
    assert max(arc) > 18.5 and min(arc) < -9.4  # arc length passes both limit points
    assert (tmp_path / "lee_frame.png").stat().st_size > 10_000


def test_lee_frame_from_the_command_line_exits_0_with_its_expected_load_control_failure(tmp_path):
    """The load-control run stopping at the first limit point is the study's point, not a failed study:
    the command says so and exits 0 (it exited 1 before the study declared it)."""
    res = run_cli("study", "lee_frame", "--fast", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    assert "load_control" in res.stderr and "(expected: see the study)" in res.stderr
    assert (tmp_path / "lee_frame.csv").exists()


@pytest.mark.slow
def test_lee_frame_rigid_corner_block_by_the_element_against_the_rod():
    """The rigid corner block as a structure of five members (``lee_frame.rigid_block_model``: the blocks are
    members of length h / 2 with a section 300 times wider) against the rod of the same model by shooting
    (18.6714, -9.2922 at 400 steps, studies/data): cable with the Reissner measure, 20 elements per leg, both
    limit points within the issue's 0.5 % (at 40 elements they agree to 1e-5)."""
    import numpy as np

    import ancf_casadi as ac
    from ancf_casadi_studies.arch import limit_points

    m = lee_frame.rigid_block_model("cable", 20)
    path = ac.continue_path(m, ac.ArcLength(ds=0.05, ds_max=2.0), lam_end=20.0)
    lam = np.array([p.lam for p in path.points])
    v = np.array([lee_frame.load_point(m, p.x)[1] for p in path.points])
    lims = [lm for lm, _ in limit_points(lam, v)]
    assert len(lims) == 2
    assert lims[0] == pytest.approx(18.6714, rel=5e-3)
    assert lims[1] == pytest.approx(-9.2922, rel=5e-3)
