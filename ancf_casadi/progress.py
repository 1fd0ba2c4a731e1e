"""Progress of long runs on stderr, dependency-free.

On a terminal: a bar redrawn in place.  Elsewhere (a file, a pipe, a CI log): one plain line every
``interval_s`` seconds with the count, the elapsed time and an estimate of the time left, so that a long run
is never silent; a run that ends before the first interval prints nothing.  ``enabled=False`` silences it.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field


@dataclass
class Progress:
    total: int
    label: str = ""
    enabled: bool | None = None
    width: int = 30
    interval_s: float = 5.0
    done: int = field(default=0, init=False)
    start: float = field(default_factory=time.perf_counter, init=False)
    _last: float = field(default=0.0, init=False)
    _lines: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.enabled is None:
            self.enabled = True
        self._tty = sys.stderr.isatty()
        self._last = self.start

    def advance(self, what: str = "") -> None:
        self.done += 1
        if not self.enabled:
            return
        now = time.perf_counter()
        elapsed = now - self.start
        frac = self.done / max(self.total, 1)
        if self._tty:
            bar = "#" * int(frac * self.width)
            line = f"{self.label} [{bar:<{self.width}}] {self.done}/{self.total} {elapsed:6.1f}s {what:<30}"
            sys.stderr.write("\r" + line)
            if self.done >= self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()
            return
        finished = self.done >= self.total
        if now - self._last >= self.interval_s or (finished and self._lines):
            left = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
            tail = "done" if finished else f"about {left:.0f} s left"
            sys.stderr.write(
                f"{self.label}: {self.done}/{self.total} ({100 * frac:.0f} %), {elapsed:.0f} s, {tail}"
                f"{'; ' + what if what else ''}\n"
            )
            sys.stderr.flush()
            self._last = now
            self._lines += 1
