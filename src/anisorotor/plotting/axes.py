"""The axes every figure draws into: one panel or several, given by the caller or new (:func:`one_axes`,
:func:`panels`), and a new figure laid out when done (:func:`done`).  matplotlib is imported on first use, and
no backend is selected: that is the caller's.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["pyplot", "refuse_path", "axes_list", "one_axes", "panels", "done"]


def pyplot():
    """matplotlib.pyplot, imported on first use; the backend stays the user's (or the command line's)."""
    import matplotlib.pyplot as plt

    return plt


def refuse_path(ax) -> None:
    if isinstance(ax, (str, bytes, os.PathLike)):
        raise TypeError(f"ax: got the file name {ax!r}; plotting saves nothing: "
                        "fig = result.plot(); fig.savefig(path)")


def axes_list(ax) -> list | None:
    """The Axes of a sequence or array of them as a list; None when ``ax`` is a single Axes."""
    refuse_path(ax)
    if hasattr(ax, "figure") and not isinstance(ax, (list, tuple, np.ndarray)):
        return None
    axes = list(np.ravel(np.asarray(ax, dtype=object)))
    if not axes or not all(hasattr(a, "figure") for a in axes):
        raise ValueError(f"ax: expected a matplotlib Axes or a sequence of them, got {ax!r}")
    return axes


def one_axes(ax, figsize, what: str, **subplot_kw):
    """(figure, Axes, new) of a one-panel figure: ``ax`` and its figure, or a new figure of ``figsize``."""
    if ax is None:
        fig = pyplot().figure(figsize=figsize)
        return fig, fig.add_subplot(**subplot_kw), True
    axes = axes_list(ax)
    if axes is not None:
        if len(axes) != 1:
            raise ValueError(f"ax: {what} draws one panel: pass one Axes, got {len(axes)}")
        ax = axes[0]
    return ax.figure, ax, False


def panels(ax, n: int, what: str, figsize, **subplots_kw):
    """(figure, list of n Axes, new) of an n-panel figure in one column: new, or the n Axes given."""
    if ax is None:
        fig, axes = pyplot().subplots(n, 1, figsize=figsize, squeeze=False, **subplots_kw)
        return fig, list(axes[:, 0]), True
    axes = axes_list(ax)
    axes = [ax] if axes is None else axes
    if len(axes) != n:
        raise ValueError(f"ax: {what} draws {n} panel(s): pass a sequence of {n} Axes, got {len(axes)}")
    return axes[0].figure, axes, False


def done(fig, new: bool):
    """The figure, laid out when it is ours (a figure the caller gave keeps its own layout)."""
    if new:
        fig.tight_layout()
    return fig
