"""Progress of long runs on stderr, dependency-free.

On a terminal: a bar redrawn in place.  Elsewhere (a file, a pipe, a CI log): one plain line every
``interval_s`` seconds with the count, the elapsed time and an estimate of the time left, so that a long run
is never silent; a run that ends before the first interval prints nothing.  ``enabled=False`` silences it.
:class:`Heartbeat` covers the steps between two of its lines that are long themselves.
"""

from __future__ import annotations

import re
import sys
import threading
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


class _Stamped:
    """A text stream that records when it was last written to, and starts every line with ``prefix`` (but
    those that already do); the rest is the stream's own."""

    def __init__(self, stream, prefix: str = "") -> None:
        self.stream = stream
        self.prefix = prefix
        self.last = time.perf_counter()
        self.open_line = False  # the last write left a line open (a terminal's bar, redrawn with a carriage return)

    def write(self, text: str) -> int:
        self.last = time.perf_counter()
        if self.prefix and text:
            pieces = re.split(r"(?<=\n)", text)  # each ends in a newline but maybe the last
            text = "".join(
                self.prefix + p if p and (k or not self.open_line) and not p.startswith(self.prefix) else p
                for k, p in enumerate(pieces)
            )
        if text:
            self.open_line = not text.endswith("\n")
        return self.stream.write(text)

    def __getattr__(self, name: str):
        return getattr(self.stream, name)


@dataclass
class Heartbeat:
    """``with Heartbeat("study slew"):`` a line ``study slew: running, 35 s`` on stderr whenever nothing has
    been written there for ``interval_s`` seconds, so that a run whose single steps are long (one IPOPT
    solve of an optimal control, one integration) is never silent either.  The lines of :class:`Progress`
    and any other writes to ``sys.stderr`` inside the block count: no heartbeat follows them closer than
    ``interval_s``.  Where stderr is not a terminal, every line written inside the block starts with
    ``label`` (``study slew: generalized_alpha: 40/100 ...``), so that a log says which run it came from.
    Inside the block ``sys.stderr`` is a thin wrapper of the stream it was (restored on exit); a thread
    waits and writes."""

    label: str
    interval_s: float = 5.0
    enabled: bool = True
    beats: int = field(default=0, init=False)

    def __enter__(self) -> Heartbeat:
        self.start = time.perf_counter()
        if not self.enabled:
            return self
        self._saved = sys.stderr
        # a file or a pipe: every line names the run (a terminal's bar is redrawn in place: left as it is)
        self._stream = _Stamped(sys.stderr, "" if sys.stderr.isatty() else f"{self.label}: ")
        sys.stderr = self._stream
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, name=f"heartbeat {self.label}", daemon=True)
        self._thread.start()
        return self

    def _beat(self) -> None:
        stream = self._stream
        while not self._stop.wait(max(0.01, stream.last + self.interval_s - time.perf_counter())):
            now = time.perf_counter()
            if now - stream.last >= self.interval_s:
                head = "\n" if stream.open_line else ""
                stream.write(f"{head}{self.label}: running, {now - self.start:.0f} s\n")
                stream.flush()
                self.beats += 1

    def __exit__(self, *exc) -> None:
        if not self.enabled:
            return
        self._stop.set()
        self._thread.join()
        sys.stderr = self._saved
