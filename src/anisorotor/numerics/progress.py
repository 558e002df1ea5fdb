"""A small progress bar with an estimate of the time left, on a terminal only."""

from __future__ import annotations

import sys
import time


class Progress:
    """Call ``progress(done, total)``; draws on stderr when it is a terminal and not quiet.

    Examples
    --------
    >>> p = Progress("chart", quiet=True)
    >>> p(1, 2); p(2, 2)

    ``progress(done, total, note)`` shows ``note`` (e.g. a rate) after the bar.
    """

    def __init__(self, label: str = "", quiet: bool = False, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = (not quiet) and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label = label
        self.start = time.perf_counter()
        self._last = 0.0

    def __call__(self, done: int, total: int, note: str = "") -> None:
        if not self.enabled or total <= 0:
            return
        now = time.perf_counter()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = min(1.0, done / total)
        elapsed = now - self.start
        left = elapsed / frac - elapsed if frac > 0 else float("nan")
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        self.stream.write(f"\r{self.label} [{bar}] {100 * frac:5.1f}%  {elapsed:5.1f} s, ~{left:5.1f} s left "
                          + (f" {note} " if note else ""))
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()
