"""First use of the compiled kernels: whether numba must compile them, and a notice when it does.

numba compiles a kernel the first time it is called after an install (or an upgrade) and caches the machine
code next to the source (``cache=True``: ``__pycache__``, or ``NUMBA_CACHE_DIR``); later processes load it in
milliseconds.  :func:`first_use`, called by each kernel's Python entry, finds out once per process whether the
cache holds the kernel and, where it does not, passes a line such as "compiling the Floquet kernel, once
after install: ~4 s" to the notice set by :func:`set_notice` (the command line prints it on stderr; a
library caller gets none unless it sets one).  ``anisorotor warm-up`` compiles every kernel at once.
"""

from __future__ import annotations

from collections.abc import Callable

#: each family of kernels: what it is called in the notice, and about how long it compiles on a 2-core
#: machine that others share (s; measured with numba's start, at load 2-3: 4.6-5.5; RK4 at constant speed
#: or the other one, each about 0.43 of the 6.2-8 s of both together; 4-6)
KERNELS: dict[str, tuple[str, float]] = {
    "floquet": ("the Floquet kernel", 5.0),
    "rk4": ("the RK4 integrator", 4.0),
    "dopri5": ("the Dopri5 integrator", 5.0),
}

_seen: set[tuple] = set()
_notice: Callable[[str], None] | None = None


def set_notice(notice: Callable[[str], None] | None) -> None:
    """Where the line about a compilation goes (``None``: nowhere, the default)."""
    global _notice
    _notice = notice


def is_cached(dispatcher) -> bool:
    """Whether a numba dispatcher has machine code in this process or in its on-disk cache.

    Reads numba's cache index (an internal of numba's ``FunctionCache``); where it cannot be read the kernel
    counts as cached, so that no notice is given on a guess.
    """
    if getattr(dispatcher, "signatures", None):
        return True
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # a numba without this internal: say nothing
        return True


def first_use(family: str, *dispatchers) -> None:
    """At the first call of these ``dispatchers`` of a kernel family in this process: the notice, if any of them
    must compile.
    """
    key = (family, *(id(d) for d in dispatchers))
    if key in _seen:
        return
    _seen.add(key)
    if _notice is not None and not all(is_cached(d) for d in dispatchers):
        label, seconds = KERNELS[family]
        _notice(f"compiling {label}, once after install: ~{seconds:.0f} s")
