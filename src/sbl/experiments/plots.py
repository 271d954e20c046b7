"""The experiments' figures, drawn on :class:`matplotlib.figure.Figure` objects.

No pyplot and no ``matplotlib.use``: a figure made here is saved through the canvas that
``savefig`` picks for its format, so drawing a plot never changes the caller's backend or open
figures (a notebook's backend stays the notebook's).

Every figure is written in the formats and at the resolution of the current
:class:`FigureFormat` (PNG at 110 dpi unless :func:`figure_format` says otherwise; PDF and SVG
are vector formats, the dpi sets only their embedded images): ``sbl experiment --format
png,pdf,svg --dpi 300``. An experiment's ``plot`` returns the path of each figure's first format.

:func:`plot_lines` draws what a reviewer reads: the mean over seeds with its 95% bootstrap
interval (:func:`~sbl.experiments.stats.mean_ci`, inside the quantity's bounds), no interval
where fewer than :data:`~sbl.experiments.stats.MIN_SEEDS` seeds were run (the figure says so),
whole-number x ticks, marked events (a fault's start), legends beside the axes, never over the
data, and more than :data:`MAX_IN_ONE_PANEL` series as small multiples: one panel per agent,
each with SBL's mean drawn in grey behind it for comparison.
"""

from __future__ import annotations

import contextlib
import contextvars
import io
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sbl.errors import ConfigError
from sbl.experiments.outputs import writing
from sbl.experiments.stats import MIN_SEEDS, mean_ci
from sbl.io import Staging, atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "FORMATS",
    "MAX_IN_ONE_PANEL",
    "FigureFormat",
    "figure",
    "figure_format",
    "interval_note",
    "parse_formats",
    "plot_lines",
    "save_figure",
    "staged_plots",
]

#: The file formats a figure can be written in.
FORMATS: tuple[str, ...] = ("png", "pdf", "svg")

#: The most series drawn in one panel; more are drawn as small multiples.
MAX_IN_ONE_PANEL = 4

#: The series every small multiple is compared with, where there is one.
REFERENCE = "sbl"

#: The smallest and largest ``--dpi``.
MIN_DPI, MAX_DPI = 20, 1200


@dataclass(frozen=True, slots=True)
class FigureFormat:
    """The formats and resolution figures are written in."""

    formats: tuple[str, ...] = ("png",)
    """File formats, the first one's path returned (:data:`FORMATS`)."""
    dpi: int = 110
    """Dots per inch of raster output (PNG, and images inside PDF and SVG)."""

    def __post_init__(self) -> None:
        if not self.formats:
            raise ConfigError(f"--format: expected one or more of {', '.join(FORMATS)}")
        for name in self.formats:
            if name not in FORMATS:
                raise ConfigError(
                    f"--format: unknown format {name!r} (known: {', '.join(FORMATS)})"
                )
        if isinstance(self.dpi, bool) or not MIN_DPI <= self.dpi <= MAX_DPI:
            raise ConfigError(f"--dpi must be {MIN_DPI} to {MAX_DPI}, got {self.dpi}")


def parse_formats(text: str) -> tuple[str, ...]:
    """``"png,pdf"`` -> ``("png", "pdf")``, each once, in order.

    >>> parse_formats("png, PDF,png")
    ('png', 'pdf')

    Raises:
        ConfigError: an unknown format, or none.
    """
    names = tuple(dict.fromkeys(part.strip().lower() for part in text.split(",") if part.strip()))
    return FigureFormat(names).formats


_DEFAULT_FORMAT = FigureFormat()
_FORMAT: contextvars.ContextVar[FigureFormat | None] = contextvars.ContextVar(
    "sbl_figure_format", default=None
)


@contextlib.contextmanager
def figure_format(fmt: FigureFormat) -> Iterator[FigureFormat]:
    """Write the figures made inside the block in ``fmt``'s formats and resolution."""
    token = _FORMAT.set(fmt)
    try:
        yield fmt
    finally:
        _FORMAT.reset(token)


_STAGE: contextvars.ContextVar[Staging | None] = contextvars.ContextVar("_STAGE", default=None)


@contextlib.contextmanager
def staged_plots(stage: Staging) -> Iterator[None]:
    """Within: :func:`save_figure` stages its files in ``stage`` instead of writing them."""
    token = _STAGE.set(stage)
    try:
        yield
    finally:
        _STAGE.reset(token)


def figure(width: float, height: float) -> Figure:
    """A new figure of ``width`` x ``height`` inches, attached to no backend."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` in every format of the current :class:`FigureFormat`.

    ``path``'s suffix is replaced by each format's (``fig6a.png`` -> ``fig6a.pdf``...); each
    file is written atomically.

    Returns:
        The path of the first format's file.

    Raises:
        ConfigError: a file cannot be written (the path and the system's reason).
    """
    current = _FORMAT.get() or _DEFAULT_FORMAT
    written: list[Path] = []
    for name in current.formats:
        target = path.with_suffix(f".{name}")
        buffer = io.BytesIO()
        # A fixed creation date and no tool version in the metadata: the same data, the same bytes.
        metadata: dict[str, Any] = {"png": {"Software": None}, "pdf": {"CreationDate": None}}
        metadata["svg"] = {"Date": None}
        fig.savefig(buffer, format=name, dpi=current.dpi, metadata=metadata[name])
        stage = _STAGE.get()
        with writing("a plot", target):
            if stage is None:
                written.append(atomic_write_bytes(target, buffer.getvalue()))
            else:  # put in place with the experiment's other outputs (staged_plots)
                written.append(stage.write_bytes(target, buffer.getvalue()))
    return written[0]


def _stats(points: Mapping[float, Sequence[float]]) -> tuple[list[float], list[Any], int]:
    xs = sorted(points)
    return xs, [mean_ci(points[x]) for x in xs], min((len(points[x]) for x in xs), default=0)


def _draw(ax: Any, points: Mapping[float, Sequence[float]], style: Mapping[str, Any]) -> Any:
    xs, stats, _ = _stats(points)
    (line,) = ax.plot(xs, [s[0] for s in stats], markersize=3.5, **style)
    bands = [(x, s[1], s[2]) for x, s in zip(xs, stats, strict=True) if not math.isnan(s[1])]
    if bands:
        ax.fill_between(
            [b[0] for b in bands],
            [b[1] for b in bands],
            [b[2] for b in bands],
            color=line.get_color(),
            alpha=0.2,
            linewidth=0,
        )
    return line


def _decorate(
    ax: Any,
    *,
    xticks: Sequence[float] | None,
    marks: Sequence[tuple[float, str]],
    ymin: float | None,
    cap: float | None,
) -> None:
    from matplotlib.ticker import MaxNLocator

    if xticks is not None:
        ax.set_xticks(list(xticks))
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    # The marks' and the cap's words go to the legend or the figure's foot, never over the data.
    seen: set[str] = set()
    for x, text in marks:
        ax.axvline(x, color="black", linestyle="--", linewidth=1.0, label=_once(text, seen))
    if cap is not None:
        ax.axhline(cap, color="grey", linestyle=":", linewidth=1.0, label=f"cap ({cap:g})")
    if ymin is not None:
        ax.set_ylim(bottom=ymin)
    ax.grid(alpha=0.3)


def _once(text: str, seen: set[str]) -> str:
    # A legend entry for the first line of each text only.
    if text in seen:
        return "_nolegend_"
    seen.add(text)
    return text


_STYLES: tuple[dict[str, Any], ...] = (
    {"marker": "o", "linestyle": "-"},
    {"marker": "s", "linestyle": "--"},
    {"marker": "^", "linestyle": "-."},
    {"marker": "D", "linestyle": ":"},
    {"marker": "v", "linestyle": "-"},
    {"marker": "P", "linestyle": "--"},
)


def interval_note(series: Mapping[str, Mapping[float, Sequence[float]]]) -> str:
    """What the bands are, and where there are none because there were too few seeds.

    >>> interval_note({"a": {1: [1.0] * 6}})
    'mean over 6 seeds; band: 95% bootstrap interval'
    >>> interval_note({"a": {1: [1.0, 2.0]}})
    'mean over 2 seeds; no interval drawn: fewer than 5 seeds'
    """
    counts = [len(v) for points in series.values() for v in points.values()]
    low, high = min(counts, default=0), max(counts, default=0)
    seeds = f"{low}" if low == high else f"{low}-{high}"
    if low < MIN_SEEDS:
        return f"mean over {seeds} seeds; no interval drawn: fewer than {MIN_SEEDS} seeds"
    return f"mean over {seeds} seeds; band: 95% bootstrap interval"


def plot_lines(
    path: Path,
    series: Mapping[str, Mapping[float, Sequence[float]]],
    *,
    title: str,
    xlabel: str,
    ylabel: str,
    paper: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    xticks: Sequence[float] | None = None,
    marks: Sequence[tuple[float, str]] = (),
    ymin: float | None = 0.0,
    cap: float | None = None,
) -> Path:
    """Draw one line per series (mean over seeds at each x, shaded 95% bootstrap interval).

    Up to :data:`MAX_IN_ONE_PANEL` series share one panel, their legend beside it; more are
    small multiples, one panel per series on shared axes, with :data:`REFERENCE`'s mean drawn
    in grey in every other panel. The figure's foot says what the bands are, or why there are
    none (:func:`interval_note`).

    Args:
        path: where the figure goes (its suffix is replaced by each format's).
        series: label -> x -> the values over seeds.
        title: the figure's title.
        xlabel: the x axis' label.
        ylabel: the y axis' label.
        paper: optional reference points (label -> [(x, y)]), drawn as markers.
        xticks: optional x ticks (default: whole numbers only).
        marks: vertical lines ``(x, text)``, such as where a fault starts.
        ymin: the y axis starts here (None: matplotlib's choice); 0 for counts.
        cap: optional horizontal line: the most a trial may take.

    Returns:
        The path of the figure's first format.
    """
    small_multiples = len(series) > MAX_IN_ONE_PANEL
    note = interval_note(series)
    if not small_multiples:
        fig = figure(7.2, 4.2)
        ax = fig.subplots()
        for index, (label, points) in enumerate(series.items()):
            _draw(ax, points, {"label": label, **_STYLES[index % len(_STYLES)]})
        for label, points_list in (paper or {}).items():
            ax.plot([m[0] for m in points_list], [m[1] for m in points_list], "k*", label=label)
        _decorate(ax, xticks=xticks, marks=marks, ymin=ymin, cap=cap)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    else:
        columns = 3
        lines = math.ceil(len(series) / columns)
        fig = figure(3.1 * columns, 2.5 * lines + 0.7)
        axes = fig.subplots(lines, columns, squeeze=False, sharex=True, sharey=True)
        reference = series.get(REFERENCE)
        for index, ax in enumerate(axes.flat):
            if index >= len(series):
                ax.axis("off")
                continue
            label, points = list(series.items())[index]
            if reference is not None and label != REFERENCE:
                xs, stats, _ = _stats(reference)
                ax.plot(xs, [s[0] for s in stats], color="0.6", linewidth=1.2, label="sbl (mean)")
            _draw(ax, points, {"color": f"C{index}", **_STYLES[0]})
            _decorate(ax, xticks=xticks, marks=marks, ymin=ymin, cap=cap)
            ax.set_title(label, fontsize="medium")
            if index % columns == 0:
                ax.set_ylabel(ylabel if lines == 1 else ylabel.split(" (")[0])
            if index >= len(series) - columns:
                ax.set_xlabel(xlabel)
                ax.tick_params(labelbottom=True)
        if reference is not None:
            note += "; grey: sbl's mean, for comparison"
        texts = list(dict.fromkeys(text for _, text in marks))
        if texts:
            note += "; dashed: " + ", ".join(texts)
        if cap is not None:
            note += f"; dotted: the cap ({cap:g} actions)"
    fig.suptitle(title)
    fig.supxlabel(note, fontsize="small", color="0.3")
    return save_figure(fig, path)
