"""The ``__main__`` of every study: ``python -m ancf_casadi_studies.NAME [--out DIR] [--fast]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ancf_casadi.app.study_command import headline
from ancf_casadi.kernels.blas import single_threaded
from ancf_casadi.progress import Heartbeat


def study_main(module, argv=None) -> int:
    parser = argparse.ArgumentParser(prog=f"python -m ancf_casadi_studies.{module.NAME}", description=module.TITLE)
    parser.add_argument("--out", type=Path, default=Path("ancf-out"), help="folder of the tables and figures")
    parser.add_argument("--fast", action="store_true", help="a reduced set of runs (seconds to a few minutes)")
    args = parser.parse_args(argv)
    # small dense algebra: one BLAS thread (see ancf_casadi.app.study_command); a line at least every 5 s
    with single_threaded(), Heartbeat(f"study {module.NAME}"):
        results = module.run(fast=args.fast)
        paths = module.save(results, args.out)
    for path in paths:
        print(path)
    print(f"study {module.NAME}: {headline(module, results)}")
    return 0
