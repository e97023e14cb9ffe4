"""One place for the look of every figure in the book.

Stable branches are solid, unstable dashed, folds are open circles, jumps are
arrows.  Functions take an ``Axes`` and return it; nothing here changes
matplotlib's global state.
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["COLORS", "figure", "finish", "plot_curve", "plot_branches", "mark_folds", "jump_arrow"]

COLORS = ["#1f4e79", "#c0392b", "#27ae60", "#8e44ad", "#d68910", "#17a589", "#555555"]
FIGSIZE = (6.4, 4.0)
LINEWIDTH = 1.6


def figure(ncols=1, nrows=1, width=None, height=None):
    """A new figure with the book's size; returns (fig, axes).

    The figure is a plain ``matplotlib.figure.Figure``, not registered with pyplot:
    nothing global is created, notebooks display it only where it is glued, and it
    is freed when no longer referenced.
    """
    w = (width or FIGSIZE[0]) * (1 if ncols == 1 else 0.8 * ncols)
    h = (height or FIGSIZE[1]) * (1 if nrows == 1 else 0.8 * nrows)
    fig = Figure(figsize=(w, h), layout="constrained")
    ax = fig.subplots(nrows, ncols)
    return fig, ax


def finish(ax, xlabel, ylabel, title=None, legend=True):
    """Labels, grid and legend in the book's style."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.tick_params(direction="in", top=True, right=True)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, frameon=False)
    return ax


def plot_curve(ax, curve, color=COLORS[0], label=None, lw=LINEWIDTH, alpha=1.0):
    """Draw a :class:`fracpipe.ResponseCurve`: stable solid, unstable dashed, folds marked."""
    first = True
    for x, a, stable in curve.segments():
        ax.plot(x, a, ls="-" if stable else "--", color=color, lw=lw, alpha=alpha,
                label=label if first else None)
        first = False
    mark_folds(ax, curve.folds_x, curve.folds_a, color)
    return ax


def plot_branches(ax, branches, color=COLORS[0], label=None, lw=LINEWIDTH):
    """Draw a :class:`fracpipe.Branches` column by column, dashed where unstable."""
    first = True
    for col in range(branches.a.shape[1]):
        a = branches.a[:, col]
        st = branches.stable[:, col]
        for mask, ls in ((st, "-"), (~st & np.isfinite(a), "--")):
            y = np.where(mask, a, np.nan)
            if np.isfinite(y).any():
                ax.plot(branches.x, y, ls=ls, color=color, lw=lw, label=label if first else None)
                first = False
    return ax


def mark_folds(ax, x, a, color=COLORS[0]):
    """Open circles at fold points."""
    if len(x):
        ax.plot(x, a, "o", mfc="white", mec=color, ms=5, zorder=5)
    return ax


def jump_arrow(ax, x, a_from, a_to, color=COLORS[0]):
    """A vertical arrow for the jump at a fold, from ``a_from`` to ``a_to``."""
    ax.annotate("", xy=(x, a_to), xytext=(x, a_from),
                arrowprops=dict(arrowstyle="->", color=color, lw=1.0, ls=":"))
    return ax
