"""The experiments' PNG plots, drawn on :class:`matplotlib.figure.Figure` objects.

No pyplot and no ``matplotlib.use``: a figure made here is saved through the Agg canvas that
``savefig`` picks for PNG, so drawing a plot never changes the caller's backend or open figures
(a notebook's backend stays the notebook's).
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from sbl.experiments.outputs import writing
from sbl.experiments.stats import mean_ci
from sbl.io import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["figure", "plot_lines", "save_png"]


def figure(width: float, height: float) -> Figure:
    """A new figure of ``width`` x ``height`` inches, attached to no backend."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height))


def save_png(fig: Figure, path: Path, *, dpi: int) -> Path:
    """Lay ``fig`` out tightly and write it to ``path`` as a PNG (atomically).

    Raises:
        ConfigError: the file cannot be written (the path and the system's reason).
    """
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    with writing("a plot", path):
        return atomic_write_bytes(path, buffer.getvalue())


def plot_lines(
    path: Path,
    series: Mapping[str, Mapping[float, Sequence[float]]],
    *,
    title: str,
    xlabel: str,
    ylabel: str,
    paper: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    xticks: Sequence[float] | None = None,
) -> Path:
    """Draw one line per series (mean over seeds at each x, shaded 95% t-interval) to a PNG.

    Args:
        path: where the PNG goes.
        series: label -> x -> the values over seeds.
        title: the plot's title.
        xlabel: the x axis' label.
        ylabel: the y axis' label.
        paper: optional reference points (label -> [(x, y)]), drawn as markers.
        xticks: optional x ticks.

    Returns:
        ``path``.
    """
    fig = figure(6.4, 4.2)
    ax = fig.subplots()
    for label, points in series.items():
        xs = sorted(points)
        stats = [mean_ci(points[x]) for x in xs]
        (line,) = ax.plot(xs, [s[0] for s in stats], marker="o", markersize=3, label=label)
        ax.fill_between(
            xs, [s[1] for s in stats], [s[2] for s in stats], color=line.get_color(), alpha=0.2
        )
    for label, marks in (paper or {}).items():
        ax.plot([m[0] for m in marks], [m[1] for m in marks], "k*", label=label)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if xticks is not None:
        ax.set_xticks(list(xticks))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return save_png(fig, path, dpi=110)
