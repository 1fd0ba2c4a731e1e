"""A dependency-free progress bar on stderr for long runs (silent when stderr is not a terminal,
unless forced)."""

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
    done: int = field(default=0, init=False)
    start: float = field(default_factory=time.perf_counter, init=False)

    def __post_init__(self) -> None:
        if self.enabled is None:
            self.enabled = sys.stderr.isatty()

    def advance(self, what: str = "") -> None:
        self.done += 1
        if not self.enabled:
            return
        frac = self.done / max(self.total, 1)
        bar = "#" * int(frac * self.width)
        elapsed = time.perf_counter() - self.start
        sys.stderr.write(f"\r{self.label} [{bar:<{self.width}}] {self.done}/{self.total} {elapsed:6.1f}s {what:<30}")
        if self.done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()
