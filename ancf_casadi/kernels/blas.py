"""Small dense linear algebra without thread start-up costs.

numpy's bundled OpenBLAS runs every LAPACK call on all cores; for the small dense problems of this
package (an 80 x 80 symmetric eigenproblem of a continuation step) waking the threads costs far more
than the work (``benchmarks/README.md``, "The library's own runs").
:func:`single_threaded` runs a block with one BLAS thread and restores the previous count on exit; the
library is found among the loaded shared objects of the process (OpenBLAS of the numpy wheels); where
none is found the block runs unchanged.  The count is process-wide while the block runs, so the context
is meant for short sections of the main thread.
"""

from __future__ import annotations

import contextlib
import ctypes
from collections.abc import Iterator
from functools import cache
from typing import Any

_SETTERS = ("scipy_openblas_set_num_threads64_", "openblas_set_num_threads64_", "openblas_set_num_threads")
_GETTERS = ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads64_", "openblas_get_num_threads")


@cache
def _openblas() -> tuple[Any, Any]:
    import numpy  # noqa: F401  (loads the library)

    try:
        with open("/proc/self/maps", encoding="utf-8") as maps:
            paths = sorted({ln.split()[-1] for ln in maps if "openblas" in ln.lower() and "/" in ln})
    except OSError:
        return None, None
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for set_name, get_name in zip(_SETTERS, _GETTERS, strict=True):
            setter, getter = getattr(lib, set_name, None), getattr(lib, get_name, None)
            if setter is not None and getter is not None:
                setter.argtypes, getter.restype = [ctypes.c_int], ctypes.c_int
                return setter, getter
    return None, None


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """Run the block with one BLAS thread (no-op where the BLAS cannot be found)."""
    setter, getter = _openblas()
    if setter is None or getter is None:
        yield
        return
    before = int(getter())
    setter(1)
    try:
        yield
    finally:
        setter(before)
