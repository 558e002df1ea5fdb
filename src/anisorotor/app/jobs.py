"""Long work off the page: each analysis runs in a worker thread, reports its progress through the
library's ``progress(done, total)`` callbacks, and stops at the next of them once cancelled.

Every job belongs to the browser tab (session) that started it; a tab runs one job at a time, and a
finished job's results stay (a bounded number of them, the oldest dropped first) for its downloads.
"""

from __future__ import annotations

import secrets
import threading
import time
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from anisorotor.numerics.warmup import set_notice

#: worker threads where numba's parallel kernels may run in two threads at once (the analyses use the
#: cores themselves: numba, LAPACK); else one, and other tabs' jobs wait their turn ("queued")
WORKERS = 2


def threadsafe_numba() -> bool:
    """Whether numba has a thread-safe threading layer here (OpenMP or TBB): its fallback, the workqueue
    layer, aborts the process when two threads launch parallel kernels at once.
    """
    for layer in ("omppool", "tbbpool"):
        try:
            __import__(f"numba.np.ufunc.{layer}")
            return True
        except ImportError:
            continue
    return False
#: finished jobs kept for their downloads (a simulation's records can take tens of MB)
KEEP = 16


#: the job each worker thread runs (for :func:`_note_on_job`)
_running = threading.local()


def _note_on_job(line: str) -> None:
    """The notice of :mod:`anisorotor.numerics.warmup` (a kernel compiling once after install), kept on the job
    of the worker thread it came from, which the page shows beside its progress.
    """
    job = getattr(_running, "job", None)
    if job is not None:
        job.note = line


class Cancelled(Exception):
    """Raised inside a job's progress callback once the job is cancelled."""


class JobError(ValueError):
    """A request about jobs that cannot be met (unknown job, another job of the tab still running)."""


@dataclass
class Job:
    id: str
    session: str
    analysis: str
    state: str = "queued"  # queued, running, done, error, cancelled
    done: int = 0
    total: int = 0
    error: dict | None = None
    view: dict | None = None
    results: dict = field(default_factory=dict)
    started: float = field(default_factory=time.time)
    finished: float | None = None
    cancel: threading.Event = field(default_factory=threading.Event)
    #: what the job is waiting for besides its work, for the page: a one-time compilation of a kernel
    note: str = ""

    def progress(self, done: int, total: int) -> None:
        """The library's progress callback: records the step, stops the work once cancelled."""
        if self.cancel.is_set():
            raise Cancelled
        self.done, self.total = int(done), int(total)

    def status(self) -> dict:
        frac = self.done / self.total if self.total else (1.0 if self.state == "done" else 0.0)
        return {"id": self.id, "analysis": self.analysis, "state": self.state, "done": self.done,
                "total": self.total, "fraction": 1.0 if self.state == "done" else frac, "error": self.error,
                "elapsed": (self.finished or time.time()) - self.started,
                "view": self.view if self.state == "done" else None,
                "downloads": sorted(self.results) if self.state == "done" else [], "note": self.note}


class JobManager:
    """Jobs of every tab, run on :data:`WORKERS` threads."""

    def __init__(self, workers: int | None = None, keep: int = KEEP, describe_error=None):
        if workers is None:
            workers = WORKERS if threadsafe_numba() else 1
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="anisorotor-job")
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._lock = threading.Lock()
        self._keep = keep
        self._describe = describe_error or (lambda exc: {"key": "", "message": str(exc)})
        set_notice(_note_on_job)  # a kernel compiling on first use: said on the page of the job that waits

    def submit(self, session: str, analysis: str, work) -> Job:
        """Start ``work(progress) -> (results, view)`` for tab ``session``; refused while its last job runs."""
        with self._lock:
            for job in self._jobs.values():
                if job.session == session and job.state in ("queued", "running"):
                    raise JobError(f"job: this tab is still running {job.analysis}; cancel it or wait")
            job = Job(secrets.token_hex(16), session, analysis)
            self._jobs[job.id] = job
            self._trim()
        self._pool.submit(self._run, job, work)
        return job

    def _run(self, job: Job, work) -> None:
        if job.cancel.is_set():
            job.state, job.finished = "cancelled", time.time()
            return
        job.state = "running"
        _running.job = job
        try:
            job.results, job.view = work(job.progress)
            job.state = "cancelled" if job.cancel.is_set() else "done"  # work without progress steps
        except Cancelled:
            job.state = "cancelled"
        except Exception as exc:  # bad input found by the analysis itself: shown as the command line would
            job.error = self._describe(exc)
            job.state = "error"
        finally:
            job.finished = time.time()
            _running.job = None

    def get(self, job_id: str, session: str) -> Job:
        with self._lock:
            job = self._jobs.get(job_id)
        if job is None or not secrets.compare_digest(job.session, session):
            raise JobError(f"job: no job {job_id!r} in this tab")
        return job

    def cancel(self, job_id: str, session: str) -> Job:
        job = self.get(job_id, session)
        job.cancel.set()
        if job.state == "queued":
            job.state = "cancelled"
        return job

    def _trim(self) -> None:
        finished = [k for k, j in self._jobs.items() if j.state not in ("queued", "running")]
        for k in finished[: max(0, len(self._jobs) - self._keep)]:
            del self._jobs[k]

    def shutdown(self) -> None:
        for job in list(self._jobs.values()):
            job.cancel.set()
        self._pool.shutdown(wait=False, cancel_futures=True)
