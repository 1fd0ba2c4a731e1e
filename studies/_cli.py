"""The ``__main__`` of every study: ``python -m ancf_casadi_studies.NAME [--out DIR] [--fast]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ancf_casadi.kernels.blas import single_threaded


def study_main(module, argv=None) -> int:
    parser = argparse.ArgumentParser(prog=f"python -m ancf_casadi_studies.{module.NAME}", description=module.TITLE)
    parser.add_argument("--out", type=Path, default=Path("ancf-out"))
    parser.add_argument("--fast", action="store_true", help="a reduced set that runs in seconds")
    args = parser.parse_args(argv)
    with single_threaded():  # small dense algebra: one BLAS thread (see ancf_casadi.app.study_command)
        results = module.run(fast=args.fast)
        paths = module.save(results, args.out)
    for path in paths:
        print(path)
    return 0
