"""First use of the compiled kernels: interpret small work, compile for large, say when it compiles.

numba compiles a kernel the first time it is called after an install (or an upgrade) and caches the machine
code next to the source (``cache=True``: ``__pycache__``, or ``NUMBA_CACHE_DIR``); later processes load it in
milliseconds.  Before the cache holds a kernel, a small job is done sooner without it: each kernel's entry asks
:func:`may_interpret` and, while the time it has spent interpreted plus what the rest of the job is predicted
to take at the measured pace stays within the kernel's compile time (:data:`KERNELS`; or the time to load it,
:data:`LOAD_SECONDS`, where the cache holds it), runs the same source
as plain Python (:func:`interpreted`: numba's ``py_func``, the kernels it calls swapped for theirs) or an
equivalent numpy route; past that it compiles.  The command line also starts ``anisorotor warm-up`` for that
kernel in a detached process (:func:`set_policy`), so that the next command finds it compiled.

:func:`first_use`, called where a kernel is compiled, finds out once per process whether the cache holds it
and, where it does not, passes a line such as "compiling the Floquet kernel, once after install: ~4 s" to the
notice set by :func:`set_notice` (the command line prints it on stderr; a library caller gets none unless it
sets one).  ``anisorotor warm-up`` compiles every kernel at once.
"""

from __future__ import annotations

import os
import subprocess
import sys
import types
from collections.abc import Callable

#: each family of kernels: what it is called in the notice, and about how long it compiles on a 2-core
#: machine that others share (s, ``anisorotor warm-up --only FAMILY`` from an empty cache, less the ~1 s of
#: the process's start, at load 1-2: Floquet 2.3-2.6, 5 under load; RK4, its two kernels, 5.7-6.4; Dopri5 4.9-5.1; the
#: integrators' grew by 2.5 s with the contacts', cracks' and journals' nonlinear forces)
KERNELS: dict[str, tuple[str, float]] = {
    "floquet": ("the Floquet kernel", 5.0),
    "rk4": ("the RK4 integrator", 6.0),
    "dopri5": ("the Dopri5 integrator", 5.0),
}

#: seconds to load a kernel family from numba's cache in a new process (numba's own start included; 0.7 s
#: measured on this project's 2-core machine): a smaller job is done sooner interpreted
LOAD_SECONDS = 0.5

_seen: set[tuple] = set()
_notice: Callable[[str], None] | None = None
_spent: dict[str, float] = {}  # seconds each family has run interpreted in this process
_interpret = True  # small work interpreted before the cache holds a kernel (False: always compile)
_background = False  # start `anisorotor warm-up` for a kernel run interpreted (the command line's choice)
_launched: set[str] = set()
_plain: dict = {}  # each kernel's interpreted function


def set_notice(notice: Callable[[str], None] | None) -> None:
    """Where the line about a compilation goes (``None``: nowhere, the default)."""
    global _notice
    _notice = notice


def is_compiled(dispatcher) -> bool:
    """Whether a numba dispatcher has machine code in this process (compiled, or loaded from the cache)."""
    return bool(getattr(dispatcher, "signatures", None))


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


def set_policy(interpret: bool | None = None, background: bool | None = None) -> None:
    """Whether small work runs interpreted before a kernel is compiled (default True), and whether a kernel run
    so is compiled in a detached ``anisorotor warm-up`` for later processes (default False; the command line
    sets it, unless ``ANISOROTOR_BACKGROUND_COMPILE=0``).
    """
    global _interpret, _background
    if interpret is not None:
        _interpret = bool(interpret)
    if background is not None:
        _background = bool(background) and os.environ.get("ANISOROTOR_BACKGROUND_COMPILE", "1") != "0"


def policy() -> tuple[bool, bool]:
    """The policy set by :func:`set_policy`: ``(interpret, background)``."""
    return _interpret, _background


def may_interpret(family: str, dispatchers, predicted: float = 0.0, same: bool = True) -> bool:
    """Whether the next piece of work of a kernel family runs interpreted: numba is there, the kernels are not
    compiled in this process, and the family's interpreted seconds so far plus ``predicted`` (the rest of the job
    at the measured pace) stay within what getting the compiled kernels would cost: their compile time
    (:data:`KERNELS`), or :data:`LOAD_SECONDS` where numba's cache holds them.  ``same``: whether the interpreted
    route is the kernel's own arithmetic (its source, bit for bit); a route that is not (numpy's BLAS for the
    Floquet kernel's products, equal to round-off) is taken only before the kernel is compiled at all, so that
    once it is, a result does not depend on what this process had loaded.
    """
    if not _interpret or not all(hasattr(d, "py_func") for d in dispatchers):
        return False
    if all(is_compiled(d) for d in dispatchers):
        return False
    cached = all(is_cached(d) for d in dispatchers)
    if cached and not same:
        return False
    if _spent.get(family, 0.0) + predicted > (LOAD_SECONDS if cached else KERNELS[family][1]):
        return False
    if _background and not cached and family not in _launched:
        _launched.add(family)
        _compile_later(family)
    return True


def spend(family: str, seconds: float) -> None:
    """Count ``seconds`` of interpreted work of a kernel family against its compile time."""
    _spent[family] = _spent.get(family, 0.0) + seconds


def interpreted(dispatcher):
    """A numba kernel as plain Python: its source (``py_func``) with the kernels it calls interpreted too."""
    fn = _plain.get(dispatcher)
    if fn is None:
        f = dispatcher.py_func
        scope = dict(f.__globals__)
        fn = types.FunctionType(f.__code__, scope, f.__name__, f.__defaults__, f.__closure__)
        _plain[dispatcher] = fn
        for name in f.__code__.co_names:  # the kernels it calls (each once, cycles included)
            callee = f.__globals__.get(name)
            if callee is not dispatcher and hasattr(callee, "py_func") and hasattr(callee, "signatures"):
                scope[name] = interpreted(callee)
    return fn


def _compile_later(family: str) -> None:
    """``anisorotor warm-up --only family`` in a detached process, its output discarded."""
    try:
        subprocess.Popen([sys.executable, "-m", "anisorotor", "warm-up", "--only", family],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    except OSError:  # no process to be had: the next command compiles
        pass
