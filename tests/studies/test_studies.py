"""Studies run fast in tests against the paper's printed values; outputs go to a temporary folder."""

import json
from pathlib import Path

import pytest
from conftest import run_cli

import ancf_casadi as ac
from ancf_casadi_studies import static_tables

SHARED = Path(__file__).resolve().parents[3] / "shared" / "reference" / "paper_tables.csv"


def test_shipped_paper_values_match_the_reference_file():
    if not SHARED.exists():
        pytest.skip("the shared reference folder is not beside this checkout")
    assert static_tables.PAPER_CSV.read_text() == SHARED.read_text()


def test_full_clamp_is_stiffer_for_the_elements_whose_paper_clamp_frees_the_section(tmp_path):
    res = static_tables.run_table("slender_force", meshes=(5,), progress=False)
    paper = {r["element"]: r["tip_uy"] for r in res.rows}
    full = {r["element"]: r["tip_uy"] for r in res.full_clamp}
    assert full["omsh"] == pytest.approx(paper["omsh"], abs=1e-12)  # Om-Sh's paper clamp is the full clamp
    for e in ("ne", "patsh", "shen"):
        assert abs(full[e]) < abs(paper[e]) - 1e-4
    assert full["ne"] == pytest.approx(-0.01944, abs=1e-5)  # studies/data/REPRODUCTION.md: "about -0.01944"


def test_elastica_against_published_values():
    """Bisshopp & Drucker (1945), cantilever under a tip load: alpha = 1 -> (0.05643, 0.30172),
    alpha = 10 -> (0.55500, 0.81061) for the horizontal and vertical tip deflections over L."""
    for alpha, dh, dv in ((1.0, 0.05643, 0.30172), (10.0, 0.55500, 0.81061)):
        tip = ac.analytic.cantilever_elastica(alpha)
        assert tip.ux == pytest.approx(-dh, abs=1e-5)
        assert tip.uy == pytest.approx(-dv, abs=1e-5)
    # small loads: linear theory uy = alpha / 3; studies/data/REPRODUCTION.md quotes 0.0199918 for Table 2
    assert ac.analytic.cantilever_elastica(1e-4).uy == pytest.approx(-1e-4 / 3, rel=1e-6)
    assert ac.analytic.cantilever_elastica(0.06).uy == pytest.approx(-0.0199918, abs=1e-7)


def test_cli_study_writes_csv_and_png(tmp_path):
    res = run_cli("study", "table5", "--fast", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "table5.csv").exists() and (tmp_path / "table5.png").exists()
    # the last line: the status and the table's largest difference from the paper (the tests' bound, 5e-8 m)
    last = res.stdout.strip().splitlines()[-1]
    assert last.startswith("study table5: ok; largest |ours - paper| ") and " m (" in last, last
    assert float(last.split("| ")[1].split(" m")[0]) < 5e-8
    listing = run_cli("study", "--list")
    assert {"table2", "table3", "table5"} <= {ln.split()[0] for ln in listing.stdout.splitlines()}


@pytest.mark.parametrize(("scene", "paper"), [("table2_ne10.toml", -0.01993731), ("table5_shen10.toml", -0.19189735)])
def test_shipped_scenes_reproduce_the_paper(scene, paper, tmp_path):
    path = Path(static_tables.__file__).parent / "scenes" / scene
    res = run_cli("solve", path, "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    result = json.loads((tmp_path / "result.json").read_text())
    assert abs(result["tip"]["displacement"][1] - paper) < 5e-8
