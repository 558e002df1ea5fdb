"""The package version: one source, pyproject.toml, through the installed metadata.

A regular install has its ``anisorotor-X.dist-info`` beside the package in site-packages; its ``METADATA`` is
read directly, without importing :mod:`importlib.metadata` (most of the time ``anisorotor --version`` took).
Anywhere else (an editable install, a source tree) :func:`importlib.metadata.version` answers.
"""

import os


def _from_dist_info(folder: str) -> str | None:
    """The ``Version:`` of the one ``anisorotor-*.dist-info`` in ``folder``; None if there is none, several,
    or it cannot be read.
    """
    try:
        found = [n for n in os.listdir(folder) if n.startswith("anisorotor-") and n.endswith(".dist-info")]
        if len(found) != 1:
            return None
        with open(os.path.join(folder, found[0], "METADATA"), encoding="utf-8") as f:
            for line in f:
                if line.startswith("Version:"):
                    return line.partition(":")[2].strip() or None
                if not line.strip():  # the headers end here
                    return None
    except OSError:
        return None
    return None


def _version() -> str:
    beside = _from_dist_info(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if beside is not None:
        return beside
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("anisorotor")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree that was never installed
        return "0+unknown"


__version__ = _version()
