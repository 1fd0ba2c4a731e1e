"""``ancf-casadi study``: run registered studies, and say which of their runs did not converge.

A study prints every run that did not converge and exits 1, unless the failure is the documented point of
the study (its module's ``EXPECTED_FAILURES`` says why; the failure is then shown as such).

Studies run with one BLAS thread (:func:`ancf_casadi.kernels.blas.single_threaded`): their dense linear algebra is small
(Gauss rules, mass factorisations of a few hundred coordinates), where waking OpenBLAS's threads costs
more than the work (the figures: ``benchmarks/README.md``, "The library's own runs").
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import entry_points
from pathlib import Path

from ancf_casadi.app.outdir import OutError, check_out
from ancf_casadi.kernels.blas import single_threaded
from ancf_casadi.status import Status


def _fail(message: str, code: int = 2) -> int:
    sys.stderr.write(f"ancf-casadi: error: {message}\n")
    return code


STUDY_GROUP = "ancf_casadi.studies"
# the paper's own examples, in its order: ``ancf-casadi study paper``
PAPER_STUDIES = ("table2", "table3", "table5", "cantilever_gravity", "pendulum", "spinup")


def _studies() -> dict[str, str]:
    """Studies registered by installed packages (entry-point group ``ancf_casadi.studies``)."""
    return {ep.name: ep.value for ep in entry_points(group=STUDY_GROUP)}


def cmd_study(args) -> int:
    studies = _studies()
    if args.list or not args.name:
        for name, target in sorted(studies.items()):
            mod = importlib.import_module(target)
            print(f"{name:<14} {mod.TITLE}")
        return 0
    groups = {"all": sorted(studies), "paper": [s for s in PAPER_STUDIES if s in studies]}
    names = groups.get(args.name, [args.name])
    for name in names:
        if name not in studies:
            return _fail(f"study: unknown study {name!r}; known: all, paper, {', '.join(sorted(studies))}")
    try:
        check_out(Path(args.out))
    except OutError as exc:
        return _fail(str(exc))
    code = 0
    for name in names:
        module = importlib.import_module(studies[name])
        with single_threaded():
            results = module.run(fast=args.fast)
            paths = module.save(results, args.out)
        for path in paths:
            print(path)
        found = list(failures(results))
        # a run recorded twice (its trajectory and its summary: the same last key) is reported once
        unique = {(w if ", " in w else w.split(".")[-1], st, d): (w, st, d) for w, st, d in reversed(found)}
        failed = list(unique.values())[::-1]
        expected = getattr(module, "EXPECTED_FAILURES", "")
        for where, status, detail in failed:
            tag = " (expected: see the study)" if expected else ""
            sys.stderr.write(f"ancf-casadi: study {name}: {where}: {status}{'; ' + detail if detail else ''}{tag}\n")
        if failed and not expected:
            code = 1
    return code


# statuses of a converged run: ours, and IPOPT's return status where a study records it
SUCCESS = frozenset({Status.CONVERGED.value, "Solve_Succeeded", "Solved_To_Acceptable_Level"})
RUN_KEYS = ("problem", "scene", "case", "element", "n_elements", "integrator", "dt")


def failures(results, where: str = "", depth: int = 0):
    """(where, status, detail) of every run in a study's results that did not converge: any object with a
    :class:`Status` ``status`` (solutions, paths, trajectories), and records with a ``status`` string."""
    if depth > 6:
        return
    status = getattr(results, "status", None)
    if isinstance(status, Status):
        if not status.ok:
            yield where or "run", status.value, str(getattr(results, "detail", "") or "")
        return
    if isinstance(results, dict):
        st = results.get("status")
        if isinstance(st, str):
            if st not in SUCCESS:
                ident = ", ".join(f"{k} {results[k]}" for k in RUN_KEYS if k in results)
                yield ident or where or "run", st, str(results.get("detail", results.get("reason", "")) or "")
            return
        for key, value in results.items():
            yield from failures(value, f"{where}.{key}" if where else str(key), depth + 1)
    elif isinstance(results, (list, tuple)):
        for i, value in enumerate(results):
            yield from failures(value, f"{where}[{i}]", depth + 1)
