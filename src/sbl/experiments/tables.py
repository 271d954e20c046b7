"""The report's markdown: tables, and numbers formatted for them."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from sbl.experiments.stats import mean_ci

__all__ = ["fmt", "fmt_ci", "markdown_table"]


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub markdown table.

    >>> print(markdown_table(["a", "b"], [[1, 2.5]]))
    | a | b |
    | --- | --- |
    | 1 | 2.5 |
    """
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines.extend("| " + " | ".join(str(cell) for cell in row) + " |" for row in rows)
    return "\n".join(lines)


def fmt(value: float, digits: int = 1) -> str:
    """A number for a table (``-`` for NaN).

    >>> fmt(2.345), fmt(float("nan"))
    ('2.3', '-')
    """
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


def fmt_ci(values: Sequence[float], digits: int = 1) -> str:
    """``mean [lo, hi]`` over seeds (:func:`~sbl.experiments.stats.mean_ci`).

    With fewer than :data:`~sbl.experiments.stats.MIN_SEEDS` values there is no interval, and
    the cell says over how many seeds its mean is (the summary says why:
    :func:`~sbl.experiments.stats.too_few_seeds`).

    >>> fmt_ci([1.0, 2.0, 3.0, 4.0, 5.0]), fmt_ci([1.0, 2.0]), fmt_ci([4.0] * 5)
    ('3.0 [1.8, 4.2]', '1.5 (n=2)', '4.0')
    """
    mean, lo, hi = mean_ci(values)
    if math.isnan(mean):
        return "-"
    if math.isnan(lo):
        return f"{fmt(mean, digits)} (n={sum(not math.isnan(v) for v in values)})"
    if fmt(lo, digits) == fmt(hi, digits) == fmt(mean, digits):
        return fmt(mean, digits)
    return f"{fmt(mean, digits)} [{fmt(lo, digits)}, {fmt(hi, digits)}]"
