"""The command-line cases that once hung, printed a traceback, said the wrong words or reported nonsense as
converged: each ends in bounded time with the promised behaviour (exit 2 and one line naming the key; exit 1
and ``result.json`` with its status; or a converged result with its warnings)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import run_cli
from scenes import BASE_STATIC, check_outcome, run_in_process

SLENDER = BASE_STATIC.replace("elements = 3", "elements = 20")


def _solve(tmp_path, text: str, *extra: str):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, stdout, stderr = run_in_process(["solve", str(scene), "--out", str(out), *extra])
    check_outcome(code, stderr, out)
    result = json.loads((out / "result.json").read_text()) if code != 2 else None
    return code, stderr, result


def _error(tmp_path, text: str) -> str:
    code, stderr, _ = _solve(tmp_path, text)
    assert code == 2, stderr
    return stderr.strip().removeprefix("ancf-casadi: error: ")


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("elements = 3", "elements = 10000000", "beam.elements"),
        ("height = 0.01", "height = 1e-300", "beam.height"),
        ("at = 1.0", "at = [1.0]", "load[0].at"),
        ("at = 1.0", 'at = "tip"', "load[0].at"),
        ('kind = "static"', 'kind = "static"\nsteps = 1000000000', "analysis.steps"),
        ('kind = "static"', 'kind = "path"\nlambda_end = 0.0', "analysis.lambda_end"),
        ('kind = "static"', 'kind = "dynamic"\nt_end = 1.0\ndt = 1e-9', "analysis.dt"),
        (
            'kind = "clamp"\nat = 0.0',
            'kind = "prescribed"\nat = 0.0\ncomponent = "r.x"\nvalue = "a lot"',
            "constraint[0].value",
        ),
    ],
)
def test_bad_values_name_their_key(tmp_path, old, new, key):
    assert old in BASE_STATIC
    msg = _error(tmp_path, BASE_STATIC.replace(old, new, 1))
    assert msg.startswith(key + ":"), msg


def test_symmetry_on_a_planar_element_names_the_kind(tmp_path):
    text = BASE_STATIC.replace('kind = "clamp"', 'kind = "symmetry"')
    msg = _error(tmp_path, text)
    assert msg.startswith("constraint[0]"), msg
    assert ".constraints" not in msg


def test_a_beam_held_by_nothing_is_refused_before_solving(tmp_path):
    text = BASE_STATIC.replace('[[constraint]]\nkind = "clamp"\nat = 0.0\n', "")
    for solver in ("ipopt", "newton"):
        msg = _error(tmp_path, text.replace('kind = "static"', f'kind = "static"\nsolver = "{solver}"'))
        assert msg.startswith("constraint"), msg
        assert "free" in msg


def test_output_folder_problems_are_found_before_the_solve(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(BASE_STATIC)
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out in (blocker, blocker / "sub"):
        code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
        assert code == 2, stderr
        assert stderr.startswith("ancf-casadi: error: out:"), stderr
    assert blocker.read_text() == ""


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any folder")
def test_unwritable_output_folder(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(BASE_STATIC)
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(locked / "out")])
    assert code == 2 and stderr.startswith("ancf-casadi: error: out:"), stderr


def test_scene_path_that_is_a_directory(tmp_path):
    code, _, stderr = run_in_process(["solve", str(tmp_path), "--out", str(tmp_path / "out")])
    assert code == 2 and stderr.startswith("ancf-casadi: error: scene:"), stderr


def test_quarter_rollup_with_the_default_solver_ends(tmp_path):
    """A tip moment of a quarter of the roll-up (2 pi EI / L / 4) on 20 slender cables once hung in IPOPT's
    load stepping.  The tip then turns by pi/2 (pure bending of the inextensible rod: rotation M L / EI; the
    Green cable differs at the order of the axial strain, 1e-4 here)."""
    ei = 2.0e11 * 0.01**4 / 12
    text = SLENDER.replace(
        'kind = "force"\nat = 1.0\nvalue = [0.0, -10.0]',
        f'kind = "moment"\nat = 1.0\nvalue = {0.5 * 3.141592653589793 * ei}',
    )
    code, stderr, result = _solve(tmp_path, text)
    assert code == 0, stderr
    assert abs(result["tip"]["rotation"] - 0.5 * 3.141592653589793) < 1e-3


def test_absurd_load_is_flagged(tmp_path):
    """A 1e12 N tip load stretches the beam to many times its length: converged, but not silently."""
    code, stderr, result = _solve(tmp_path, SLENDER.replace("[0.0, -10.0]", "[1.0e12, 0.0]"))
    if code == 0:
        assert result["warnings"], result
        assert result["max_strain"] > 0.1
        assert "warning" in stderr


def test_unstable_equilibrium_is_flagged(tmp_path):
    """A pinned beam under a downward tip force solved with Newton from a start that reaches the upright
    branch: any equilibrium it reports says whether it is stable."""
    text = SLENDER.replace('kind = "clamp"', 'kind = "pin"').replace(
        'kind = "static"', 'kind = "static"\nsolver = "newton"'
    )
    code, stderr, result = _solve(tmp_path, text)
    if code == 0:
        assert "stable" in result
        assert result["stable"] or result["warnings"]


def test_nan_load_does_not_flood_stderr(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(BASE_STATIC.replace("[0.0, -10.0]", "[0.0, -1.0e300]"))
    res = run_cli("solve", scene, "--out", tmp_path / "out", timeout=60)
    assert res.returncode in (1, 2), res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.splitlines()) <= 3, res.stderr[:2000]
    assert len(res.stdout.splitlines()) <= 3, res.stdout[:2000]


def test_failed_preload_writes_result(tmp_path):
    text = BASE_STATIC + '\n[[preload]]\nkind = "force"\nat = 1.0\nvalue = [0.0, -1.0e300]\n'
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    code, _, stderr = run_in_process(["solve", str(scene), "--out", str(out)])
    check_outcome(code, stderr, out)
    assert code in (1, 2)


def test_elements_json_into_a_closed_pipe():
    proc = subprocess.run(
        f"{sys.executable} -m ancf_casadi.app.cli elements --json | head -n 1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "BrokenPipe" not in proc.stderr


def test_study_failures_are_found_in_any_result_structure():
    """Studies return nested results; every run that did not converge is found (and only those)."""
    from types import SimpleNamespace

    from ancf_casadi.app.study_command import failures
    from ancf_casadi.status import Status

    ok = SimpleNamespace(status=Status.CONVERGED, detail="")
    bad = SimpleNamespace(status=Status.NEWTON_FAILED, detail="Newton failed at t = 0.006")
    results = {
        "trajectories": {"ne": ok, "ne_ans": bad},
        "rows": [{"element": "cable", "dt": 0.01, "status": "diverged", "reason": "blow-up"}, {"status": "converged"}],
    }
    found = list(failures(results))
    assert ("trajectories.ne_ans", "newton_failed", "Newton failed at t = 0.006") in found
    assert ("element cable, dt 0.01", "diverged", "blow-up") in found
    assert len(found) == 2


def test_a_failed_study_run_exits_non_zero(monkeypatch, tmp_path, capsys):
    """A study whose run diverges prints it and exits 1 unless the failure is its documented point."""
    import sys
    from types import ModuleType, SimpleNamespace

    from ancf_casadi.app import cli, study_command
    from ancf_casadi.status import Status

    module = ModuleType("fake_study")
    module.TITLE = "fake"
    module.run = lambda fast=False: {"a": SimpleNamespace(status=Status.DIVERGED, detail="at t = 1")}
    module.save = lambda results, out: []
    monkeypatch.setitem(sys.modules, "fake_study", module)
    monkeypatch.setattr(study_command, "_studies", lambda: {"fake": "fake_study"})
    assert cli.main(["study", "fake", "--out", str(tmp_path)]) == 1
    assert "study fake: a: diverged; at t = 1" in capsys.readouterr().err
    module.EXPECTED_FAILURES = "the point of the study"
    assert cli.main(["study", "fake", "--out", str(tmp_path)]) == 0


def test_static_time_budget_is_honoured(tmp_path):
    """``analysis.max_time`` bounds a static solve; a budget too short for a step ends it with a status."""
    text = SLENDER.replace('kind = "static"', 'kind = "static"\nsteps = 50\nmax_time = 1e-6')
    code, stderr, result = _solve(tmp_path, text)
    assert code == 1
    assert result["status"] == "max_iterations" and "max_time" in result["message"]


@pytest.mark.slow
def test_unreachable_moment_on_ne_ends_within_a_minute(tmp_path):
    """A 1e7 N m tip moment on 20 slender NE elements (hundreds of turns) was silent for 590 s: it now ends
    with a status within the scene's default time budget."""
    import time

    text = SLENDER.replace('element = "cable"', 'element = "ne"').replace(
        'kind = "force"\nat = 1.0\nvalue = [0.0, -10.0]', 'kind = "moment"\nat = 1.0\nvalue = 1.0e7'
    )
    start = time.perf_counter()
    code, _, result = _solve(tmp_path, text)
    assert time.perf_counter() - start < 60
    assert code in (0, 1) and result["status"]


def test_a_failed_run_recorded_twice_is_reported_once(monkeypatch, tmp_path, capsys):
    """A study keeps a trajectory and its summary record: one failed run, one line; two rows that differ
    only in a decimal step size stay two lines."""
    import sys
    from types import ModuleType, SimpleNamespace

    from ancf_casadi.app import cli, study_command
    from ancf_casadi.status import Status

    module = ModuleType("fake_study2")
    module.TITLE = "fake"
    bad = SimpleNamespace(status=Status.NEWTON_FAILED, detail="at t = 0.006")
    rows = [{"element": "ne", "dt": d, "status": "diverged", "reason": "blow-up"} for d in (0.01, 0.02)]
    module.run = lambda fast=False: {
        "trajectories": {"ne_ans": bad},
        "summary": {"elements": {"ne_ans": {"status": "newton_failed", "detail": "at t = 0.006"}}},
        "rows": rows,
    }
    module.save = lambda results, out: []
    monkeypatch.setitem(sys.modules, "fake_study2", module)
    monkeypatch.setattr(study_command, "_studies", lambda: {"fake2": "fake_study2"})
    assert cli.main(["study", "fake2", "--out", str(tmp_path)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3, lines
