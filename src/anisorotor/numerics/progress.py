"""Progress of long work: a bar on a terminal, plain lines off one, and a bound on the estimated time.

On a terminal the bar redraws at most ten times a second, with the time left.  Off a terminal (stderr
redirected to a file or a pipe) the bar would be control characters in a log, so plain lines are written
instead: the first once the work has run :data:`FIRST_LINE_S` seconds (its estimate of the time left, up
front), then one every :data:`EVERY_S` seconds, and one at the end if any was written.

Whether quiet or not, once the work has run :data:`JUDGE_AFTER_S` seconds its estimated total time is
compared with :data:`MAX_ESTIMATE_S`; beyond it the work stops with :class:`TooLong`, unless ``force``.
"""

from __future__ import annotations

import sys
import threading
import time
import weakref

__all__ = ["Progress", "TooLong", "MAX_ESTIMATE_S", "EVERY_S", "FIRST_LINE_S", "JUDGE_AFTER_S", "duration"]

#: the longest estimated time a job may take without ``--force`` (s)
MAX_ESTIMATE_S = 2 * 3600.0
#: seconds between two progress lines off a terminal
EVERY_S = 10.0
#: seconds of work before the first line off a terminal (short work says nothing)
FIRST_LINE_S = 2.0
#: seconds of work before the estimate is judged against :data:`MAX_ESTIMATE_S`
JUDGE_AFTER_S = 5.0


class TooLong(ValueError):
    """Work whose estimated time is beyond :data:`MAX_ESTIMATE_S`; ``str(err)`` is one line naming ``--force``."""


def duration(seconds: float) -> str:
    """A time for people: seconds, minutes, hours or days.

    Examples
    --------
    >>> duration(42.0), duration(150.0), duration(11 * 3600.0), duration(3e6)
    ('42 s', '2.5 min', '11 h', '35 days')
    """
    if not seconds < 1e300:
        return "forever"
    if seconds < 100:
        return f"{seconds:.0f} s"
    if seconds < 6000:
        return f"{seconds / 60:.2g} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.0f} days"


class Progress:
    """Call ``progress(done, total)`` as work goes on; ``progress(done, total, note)`` shows ``note`` (e.g. a
    rate) after the bar or line.

    Off a terminal a thread writes the lines, from the last ``(done, total)`` reported, so that work whose
    first report is late (one long chunk) still says, every :data:`EVERY_S` seconds, that it runs.

    Parameters
    ----------
    label : str
        What the work is, at the head of the bar and of every line.
    quiet : bool
        No bar and no lines (the bound on the estimate still holds).
    stream : file, optional
        Where to write (default ``sys.stderr``).
    force : bool
        Run on whatever the estimate: no :class:`TooLong`.

    Examples
    --------
    >>> p = Progress("chart", quiet=True)
    >>> p(1, 2); p(2, 2)
    """

    def __init__(self, label: str = "", quiet: bool = False, stream=None, force: bool = False):
        self.stream = stream or sys.stderr
        tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.enabled = (not quiet) and tty  # the bar
        self.lines = (not quiet) and not tty  # plain lines
        self.force = force
        self.label = label
        self.start = time.perf_counter()
        self._last = 0.0
        self._state: tuple[int, int, str] = (0, 0, "")  # the last (done, total, note) reported
        self._line: float | None = None  # when the last line was written (None: none yet)
        self._finished = False
        self._lock = threading.Lock()
        if self.lines:
            threading.Thread(target=_heartbeat, args=(weakref.ref(self),), daemon=True,
                             name=f"progress {label}").start()

    def __call__(self, done: int, total: int, note: str = "") -> None:
        if total <= 0:
            return
        now = time.perf_counter()
        frac = min(1.0, done / total)
        elapsed = now - self.start
        whole = elapsed / frac if frac > 0 else float("inf")
        if not self.force and 0 < done < total and elapsed >= JUDGE_AFTER_S and whole > MAX_ESTIMATE_S:
            self._finished = True
            raise TooLong(f"--force: {self.label or 'the work'} would take about {duration(whole)} "
                          f"({100 * frac:.2g} % done in {duration(elapsed)}), more than the "
                          f"{duration(MAX_ESTIMATE_S)} a run may take unasked; ask for less (fewer speeds, "
                          "points or steps) or give --force")
        self._state = (done, total, note)
        if self.enabled:
            self._bar(done, total, frac, elapsed, whole - elapsed, note, now)
        elif self.lines and done >= total and not self._finished:
            self._finished = True
            with self._lock:
                if self._line is not None:  # a long job says that it ended; a short one said nothing
                    self._write(f"{self.label}: done in {duration(elapsed)}" + (f" ({note})" if note else ""))

    def _bar(self, done, total, frac, elapsed, left, note, now) -> None:
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        self.stream.write(f"\r{self.label} [{bar}] {100 * frac:5.1f}%  {elapsed:5.1f} s, ~{left:5.1f} s left "
                          + (f" {note} " if note else ""))
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()

    def _write(self, line: str) -> None:
        try:
            self.stream.write(line + "\n")
            self.stream.flush()
        except (ValueError, OSError):  # the stream was closed under the thread: nothing left to tell
            self._finished = True

    def _tick(self) -> None:
        """One line off a terminal, when one is due: the first after :data:`FIRST_LINE_S`, then every
        :data:`EVERY_S` seconds, from the last state reported.
        """
        with self._lock:
            elapsed = time.perf_counter() - self.start
            due = FIRST_LINE_S if self._line is None else self._line + EVERY_S
            if self._finished or elapsed < due:
                return
            done, total, note = self._state
            self._line = elapsed
            if done > 0 and total > 0:
                left = elapsed * total / done - elapsed
                self._write(f"{self.label}: {100 * done / total:.3g} % ({done} of {total}) in {duration(elapsed)}, "
                            f"about {duration(left)} left" + (f"; {note}" if note else ""))
            else:
                self._write(f"{self.label}: running for {duration(elapsed)}; nothing finished yet to estimate the "
                            f"time from" + (f" (0 of {total})" if total else ""))


def _heartbeat(ref) -> None:
    """The thread of a :class:`Progress` off a terminal: a tick every half second while the progress lives and
    is not finished (each tick writes only when a line is due).
    """
    while True:
        time.sleep(0.5)
        progress = ref()
        if progress is None or progress._finished:
            return
        progress._tick()
        del progress  # no reference kept while asleep: the progress can go
