"""What ``ancf-casadi solve`` reports: exit status 3 and warnings when a converged result is not what was
asked, strict JSON in every file it writes, and the headline line on stdout."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from scenes import check_outcome, run_in_process

import ancf_casadi

SCENES = Path(ancf_casadi.__file__).resolve().parent.parent / "studies" / "scenes"


def refuse(name: str):
    raise ValueError(f"not strict JSON: {name}")


def strict(path: Path) -> dict:
    return json.loads(path.read_text(), parse_constant=refuse)


def solve(tmp_path: Path, scene: Path | str, *extra: str) -> tuple[int, str, str, Path]:
    if isinstance(scene, str):
        text, scene = scene, tmp_path / "scene.toml"
        scene.write_text(text)
    out = tmp_path / "out"
    code, stdout, stderr = run_in_process(["solve", str(scene), "--out", str(out), "--no-png", *extra])
    check_outcome(code, stderr, out)
    return code, stdout, stderr, out


def short(name: str) -> str:
    """A shipped scene, a dynamic one cut to 10 steps (what is tested is the record, not the motion)."""
    return re.sub(r"(?m)^t_end = .*$", "t_end = 0.01", (SCENES / name).read_text())


def test_an_unmet_tolerance_exits_3_with_a_warning_and_strict_json(tmp_path):
    """``--tol 1e-30`` cannot be met (round-off alone is about 1e-12 m): the run used to exit 0, "converged",
    with ``met: false`` deep in result.json, which held ``Infinity`` (candidates whose error cannot be
    estimated)."""
    code, stdout, stderr, out = solve(tmp_path, SCENES / "table2_ne10.toml", "--tol", "1e-30")
    assert code == 3, stderr
    result = strict(out / "result.json")
    assert result["status"] == "converged" and result["model"]["met"] is False
    missed = [w for w in result["warnings"] if w.startswith("model: the tolerance 1e-30")]
    assert missed and f"ancf-casadi: warning: {missed[0]}" in stderr
    assert stdout.strip().splitlines()[-1].startswith("converged with 1 warning(s): tip displacement")


def test_an_unmet_dynamic_tolerance_exits_3(tmp_path):
    """A dynamic ``[model] tol`` below what any candidate reaches (1e-15 m; the best estimate is ~1e-10 m on
    this 10-step run) is a warning and exit 3, not a silent success."""
    text = short("pendulum_ne10.toml").replace('element = "ne"\n', "").replace("elements = 10\n", "")
    code, _, stderr, out = solve(tmp_path, text + "\n[model]\nauto = true\ntol = 1e-15\n")
    assert code == 3, stderr
    result = strict(out / "result.json")
    assert result["model"]["met"] is False
    assert any(w.startswith("model: the tolerance 1e-15 on the tip history was not met") for w in result["warnings"])


@pytest.mark.parametrize("name", sorted(p.name for p in SCENES.glob("*.toml")))
def test_every_shipped_scene_writes_strict_json_and_a_headline(name, tmp_path):
    """Over the shipped scenes (static, path, dynamic): result.json parses strictly, and the last line on
    stdout is the status with the headline figure, which agrees with result.json."""
    code, stdout, stderr, out = solve(tmp_path, short(name))
    result = strict(out / "result.json")
    assert code == (3 if result["warnings"] and "unstable" in " ".join(result["warnings"]) else 0), stderr
    last = stdout.strip().splitlines()[-1]
    assert last.startswith(result["status"]), last
    kind = "steps" if "steps" in result else "points" if "points" in result else "iterations"
    figure = {"steps": "final tip position", "iterations": "tip displacement"}.get(kind)
    if figure is None:
        figure = "limit load lambda" if result["events"] else "no limit point"
    assert figure in last and f"{result[kind]} {kind}" in last, last
    key = "position" if kind == "steps" else "displacement"
    assert f"{result['tip'][key][1]:.6g}" in last, (last, result["tip"])


def test_an_unstable_static_equilibrium_exits_3(tmp_path):
    """A column pushed past its Euler load and solved by Newton from the straight state stays on the
    straight, unstable branch: converged, unstable, exit 3 (it used to exit 0)."""
    column = """
[beam]
element = "ne"
length = 1.0
height = 0.01
width = 0.01
elements = 4

[material]
law = "plane_stress"
E = 2.0e11
nu = 0.3

[[constraint]]
kind = "clamp"
at = 0.0

[[load]]
kind = "force"
at = 1.0
value = [-5000.0, 0.0]

[analysis]
kind = "static"
solver = "newton"
"""
    code, _, stderr, out = solve(tmp_path, column)
    result = strict(out / "result.json")
    assert result["stable"] is False, result  # Euler load pi^2 EI / (4 L^2) = 411 N << 5000 N
    assert code == 3, stderr
    assert any(w.startswith("stability:") for w in result["warnings"])


def test_help_documents_the_exit_statuses():
    code, text, _ = run_in_process(["solve", "--help"])
    assert code == 0
    for code in ("0 converged", "1 the solver", "2 bad input", "3 converged with warnings"):
        assert code in " ".join(text.split()), text


@pytest.mark.parametrize(
    ("flags", "start"),
    [
        (["--tol=nan"], "ancf-casadi: error: --tol: must be a positive number, got nan"),
        (["--rtol=-1"], "ancf-casadi: error: --rtol: must be a positive number, got -1.0"),
        (["--tol=abc"], "ancf-casadi: error: --tol: must be a positive number, got 'abc'"),
        (["--tol=1e-3", "--rtol=1e-3"], "ancf-casadi: error: --tol/--rtol: give one of them, not both"),
    ],
)
def test_bad_tolerance_flags_are_one_line_errors_naming_the_flag(tmp_path, flags, start):
    """They used to name ``tol`` (a scene key that is not there), or print argparse's usage block."""
    code, _, stderr, _ = solve(tmp_path, SCENES / "table2_ne10.toml", *flags)
    assert code == 2 and stderr.startswith(start) and len(stderr.strip().splitlines()) == 1, stderr


def test_negative_rayleigh_damping_is_refused_by_its_key(tmp_path):
    """A negative ``rayleigh_mass`` used to escape as a ValueError traceback (found by the generated suite)."""
    text = short("pendulum_ne10.toml") + "rayleigh_mass = -1.0\n"
    code, _, stderr, _ = solve(tmp_path, text)
    assert code == 2 and stderr.startswith("ancf-casadi: error: analysis.rayleigh_mass: "), stderr


def test_unstable_states_of_a_path_are_drawn_dotted(tmp_path, monkeypatch):
    """shape.png used to draw the unstable branch like the stable one; now the unstable states are dotted,
    and one is among the six shapes drawn even when the even sampling would miss it."""
    pytest.importorskip("matplotlib")
    from matplotlib.axes import Axes
    from models import elastica

    from ancf_casadi.results.pictures import PictureOptions, write_outputs

    styles: list[str] = []
    plot = Axes.plot

    def recording(self, *args, **kwargs):
        styles.extend(a for a in args if isinstance(a, str))
        return plot(self, *args, **kwargs)

    monkeypatch.setattr(Axes, "plot", recording)
    m = elastica("ne", 2, 1.0)
    qs = [m.q_ref * (1 + 0.01 * k) for k in range(20)]
    stable = [k != 4 for k in range(20)]  # one unstable state, which six evenly spaced shapes miss
    _, lines = write_outputs(tmp_path, m, qs, [k / 19 for k in range(20)], "path", PictureOptions(), "", stable)
    assert not lines, lines
    assert styles.count(":") == 1 and styles.count("-") >= 6, styles


def test_an_adaptive_tolerance_below_round_off_is_refused_by_its_key(tmp_path):
    """``adaptive_tol = 1e-30`` used to end as an "internal error" from the sparse solver (found by the
    generated suite); 1e-12 is the documented floor."""
    text = short("pendulum_ne10.toml") + "adaptive_tol = 1.0e-30\n"
    code, _, stderr, _ = solve(tmp_path, text)
    assert code == 2 and stderr.startswith("ancf-casadi: error: analysis.adaptive_tol: "), stderr
