"""Long runs are never silent, also when stderr is a file or a pipe (CI logs)."""

from ancf_casadi.progress import Progress


def test_plain_lines_when_stderr_is_not_a_terminal(capsys):
    bar = Progress(3, "sweep", interval_s=0.0)
    for i in range(3):
        bar.advance(f"case {i}")
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 3
    assert lines[0].startswith("sweep: 1/3 (33 %)") and "left" in lines[0]
    assert lines[-1].startswith("sweep: 3/3 (100 %)") and "done" in lines[-1]
    assert "\r" not in "".join(lines)


def test_short_runs_print_nothing_and_disabled_is_silent(capsys):
    for bar in (Progress(2, "quick", interval_s=60.0), Progress(2, "off", enabled=False, interval_s=0.0)):
        bar.advance()
        bar.advance()
    assert capsys.readouterr().err == ""
