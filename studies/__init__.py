"""Studies: each module reproduces one example of the paper (or goes beyond it).

Every study module exposes ``NAME``, ``TITLE``, ``run(fast=False, progress=None) -> results`` and
``save(results, out_dir) -> list[Path]`` (CSV + PNG), and runs as ``python -m ancf_casadi_studies.NAME`` or
``ancf-casadi study NAME``.  Optional: ``headline(results) -> str``, the figure the run's last line reports
(a table's largest difference from the paper, a dynamic study's final tip), and a ``jobs`` argument of
``run`` (processes), which ``ancf-casadi study NAME --jobs N`` then passes.
"""
