"""The roll-up's continuum reference: NE and NE-ANS on fine meshes along the scene's 20 load steps (the tip
moment on the section, :mod:`ancf_casadi_studies.rollup`), then Richardson at the observed order.

Computed once, offline; the tests read the results from ``data/work_precision_meshes.csv`` and
``data/work_precision_references.csv``.

    python -m ancf_casadi_studies.references_rollup solve --element ne --meshes 640,1280,2560
    python -m ancf_casadi_studies.references_rollup extrapolate

``solve`` prints the meshes' CSV lines (``scene,element,n_elements,ux,uy``) to append to the meshes file;
``extrapolate`` reads that file and prints, for each family, the differences of consecutive meshes, the
observed orders and the extrapolation of every three consecutive meshes.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

from . import work_precision as wp

MESHES_CSV = Path(__file__).parent / "data" / "work_precision_meshes.csv"
SCENE = "rollup"


def solve(element: str, n: int) -> tuple[np.ndarray, float]:
    """The tip displacement (m) at k = 1 along the work-precision study's 20 load steps, and its CPU time."""
    t0 = time.process_time()
    tip = wp.static_tip(SCENE, element, n)
    return tip, time.process_time() - t0


def read_meshes(path: Path = MESHES_CSV, element: str = "ne") -> dict[int, np.ndarray]:
    """``n -> tip`` of the roll-up rows of ``element`` in the meshes file."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln and not ln.startswith("#")]
    return {
        int(r["n_elements"]): np.array([float(r["ux"]), float(r["uy"])])
        for r in csv.DictReader(lines)
        if r["scene"] == SCENE and r["element"] == element
    }


def richardson3(meshes: list[int], tips: list[np.ndarray]) -> tuple[float, np.ndarray, float]:
    """(observed order, extrapolated tip, size of the correction) from three meshes refined by 2."""
    d1, d2 = tips[1] - tips[0], tips[2] - tips[1]
    if meshes[1] != 2 * meshes[0] or meshes[2] != 2 * meshes[1]:
        raise ValueError(f"meshes: must double, got {meshes}")
    p = math.log2(float(np.linalg.norm(d1)) / float(np.linalg.norm(d2)))
    correction = d2 / (2.0**p - 1.0)
    return p, tips[2] + correction, float(np.linalg.norm(correction))


def extrapolate(path: Path = MESHES_CSV) -> None:
    for element in ("ne", "ne_ans"):
        tips = read_meshes(path, element)
        ns = sorted(tips)
        print(f"{element}: meshes {ns}")
        for a, b in zip(ns, ns[1:], strict=False):
            print(f"  |tip({b}) - tip({a})| = {np.linalg.norm(tips[b] - tips[a]):.3e}")
        for i in range(len(ns) - 2):
            trio = ns[i : i + 3]
            if trio[1] != 2 * trio[0] or trio[2] != 2 * trio[1]:
                continue
            p, ext, corr = richardson3(trio, [tips[n] for n in trio])
            ux, uy = float(ext[0]), float(ext[1])
            print(f"  {trio}: order {p:.3f}, extrapolated ({ux!r}, {uy!r}), correction {corr:.2e}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ancf_casadi_studies.references_rollup")
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="solve the roll-up on the given meshes and print the CSV lines")
    s.add_argument("--element", default="ne")
    s.add_argument("--meshes", default="640,1280,2560")
    sub.add_parser("extrapolate", help="Richardson on the meshes file")
    args = parser.parse_args(argv)
    if args.command == "extrapolate":
        extrapolate()
        return 0
    for n in (int(v) for v in args.meshes.split(",")):
        tip, cpu = solve(args.element, n)
        print(f"{SCENE},{args.element},{n},{float(tip[0])!r},{float(tip[1])!r}  # cpu {cpu:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
