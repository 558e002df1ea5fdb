"""The package version: one source, pyproject.toml, through the installed metadata."""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("anisorotor")
except PackageNotFoundError:  # pragma: no cover - running from a source tree that was never installed
    __version__ = "0+unknown"
