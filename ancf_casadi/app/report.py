"""What ``ancf-casadi solve`` reports about a run: its exit status, the warnings that say where a converged
result is not what was asked, the strict JSON of ``result.json`` and the one-line headline on stdout.

Exit statuses: 0 converged as asked, 1 the solver (or integrator, or path) failed, 2 bad input (nothing
written), 3 converged with warnings about the result (a missed tolerance, unstable states on a path or an
unstable static equilibrium, numbers that matter that are not finite).  The other warnings of a result (a
strain beyond the small-strain range, pictures not written) are printed and recorded but leave the status.
"""

from __future__ import annotations

import enum
import json

from ancf_casadi.results.records import strict_json


class Exit(enum.IntEnum):
    OK = 0
    FAILED = 1
    BAD_INPUT = 2
    WARNED = 3


EXIT_HELP = (
    "exit status: 0 converged as asked; 1 the solver, path or integration failed (result.json says its status); "
    "2 bad input, named by its key (nothing written); 3 converged with warnings about the result (a missed "
    "tolerance, unstable states on a path, an unstable static equilibrium), printed on stderr and listed in "
    "result.json's warnings; other warnings (e.g. a large strain) leave the status at 0"
)
# replaced non-finite numbers under these keys are expected (an estimate that cannot be made is infinite)
# and are not worth a warning
_QUIET = ("model.candidates", "model.estimate", "model.reference", "estimated_error")


def exit_code(ok: bool, doubts: list[str]) -> Exit:
    if not ok:
        return Exit.FAILED
    return Exit.WARNED if doubts else Exit.OK


def choice_doubts(chosen: dict | None) -> list[str]:
    """A model choice that did not meet its tolerance."""
    if chosen is None or chosen.get("met", True):
        return []
    est = chosen.get("estimated_error")
    est_text = "not estimable" if est is None or not _finite(est) else f"{est:.3g}"
    return [
        f"model: the tolerance {chosen.get('tol'):g} on the {chosen.get('quantity', 'tip')} was not met: the best "
        f"candidate ({chosen.get('element')}, {chosen.get('n_elements')} elements) has an estimated error of "
        f"{est_text}"
    ]


def path_doubts(rows: list[dict]) -> list[str]:
    """Unstable equilibria on a path."""
    unstable = [r["lambda"] for r in rows if not r["stable"]]
    if not unstable:
        return []
    return [
        f"path: {len(unstable)} of {len(rows)} points are unstable equilibria (lambda between {min(unstable):.4g} "
        f"and {max(unstable):.4g}); path.csv marks them stable = false, shape.png draws them dotted"
    ]


def static_doubts(result: dict) -> list[str]:
    """An unstable static equilibrium (its warning is among the result's sanity warnings, which otherwise
    leave the status at 0: a large strain or a stretched centreline is a caveat, not a missed request)."""
    if result.get("stable", True):
        return []
    listed = [w for w in result.get("warnings", []) if w.startswith("stability:")]
    return listed or ["stability: the equilibrium is unstable"]


def dumps(result: dict) -> tuple[str, list[str]]:
    """Strict JSON of a record (non-finite numbers as null) and a warning naming the replaced keys where
    they matter."""
    clean, replaced = strict_json(result)
    loud = [k for k in replaced if not k.startswith(_QUIET)]
    notes = []
    if loud:
        shown = ", ".join(loud[:5]) + (f" and {len(loud) - 5} more" if len(loud) > 5 else "")
        notes.append(f"result: numbers that are not finite written as null: {shown}")
    return json.dumps(clean, indent=2, allow_nan=False), notes


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and v == v and abs(v) != float("inf")


def _vector(values, dim: int, prefix: str = "") -> str:
    names = [prefix + n for n in ("x", "y", "z")[:dim]]
    return f"({', '.join(names)}) = ({', '.join(_number(v) for v in values[:dim])})"


def _number(v) -> str:
    return f"{v:.6g}" if _finite(v) else "nan"


def headline(kind: str | None, result: dict, dim: int) -> str:
    """One line: the status, the headline figure of the run, its work and time."""
    status = result["status"] + (f" with {len(result['warnings'])} warning(s)" if result.get("warnings") else "")
    if kind is None:
        return f"{status}: {result['message']}"
    tip = result["tip"]
    seconds = float(result.get("build_s", 0.0) or 0.0) + float(result.get("solve_s", 0.0) or 0.0)
    if kind == "path":
        limits = [e["lambda"] for e in result.get("events", []) if e["kind"] == "limit_point"]
        figure = (
            f"limit load lambda = {_number(limits[0])}"
            if limits
            else f"no limit point up to lambda = {_number(result['lambda'])}"
        )
        figure += f", tip displacement {_vector(tip['displacement'], dim, 'u')} m at the end"
        work = f"{result['points']} points"
    elif kind == "dynamic":
        figure = f"final tip position {_vector(tip['position'], dim)} m at t = {_number(result['t'])} s"
        work = f"{result['steps']} steps"
    else:
        figure = f"tip displacement {_vector(tip['displacement'], dim, 'u')} m"
        work = f"{result['iterations']} iterations"
    return f"{status}: {figure}, {work}, {seconds:.2f} s"
