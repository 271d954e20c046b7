"""Statistics over seeds: each seed is one independent run, so the seeds are the sample.

Intervals are 95% percentile-bootstrap intervals of the mean over seeds (:func:`mean_ci`): the
mean of many resamples of the seeds, drawn with replacement from a generator of fixed seed, so a
table is the same every time it is made. A percentile interval of a mean never leaves the range
of the values it resamples, so it respects the bounds of what is measured: a count of actions
capped at 300 gets an interval inside ``[0, 300]``, where a Student-t interval of two seeds
reached from -385 to 529. Below :data:`MIN_SEEDS` seeds no interval is given at all: the
resamples of so few values say nothing about the spread of a new seed.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence

import numpy as np

__all__ = ["BOOTSTRAP_RESAMPLES", "MIN_SEEDS", "mean_ci", "median", "too_few_seeds"]

#: The fewest seeds an interval is given (or drawn) for.
MIN_SEEDS = 5

#: Resamples of the percentile bootstrap.
BOOTSTRAP_RESAMPLES = 2000

#: Cells of resampled values held at once (16 MB of floats), whatever the number of seeds.
_CHUNK_CELLS = 2_000_000


def mean_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and its percentile-bootstrap interval over seeds; NaNs are dropped.

    The interval is NaN with fewer than :data:`MIN_SEEDS` values (the mean is still given).

    >>> mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    (3.0, 1.8, 4.2)
    >>> mean_ci([0.0, 0.0, 0.0, 0.0, 300.0])[1:]  # never below 0, never above the cap
    (0.0, 180.0)
    >>> mean_ci([5.0, 7.0])
    (6.0, nan, nan)
    """
    clean = np.asarray([v for v in values if not math.isnan(v)], dtype=np.float64)
    n = len(clean)
    if n == 0:
        return math.nan, math.nan, math.nan
    mean = float(clean.mean())
    if n < MIN_SEEDS:
        return mean, math.nan, math.nan
    rng = np.random.default_rng(0)
    rows = max(1, _CHUNK_CELLS // n)
    means: list[np.ndarray] = []
    left = BOOTSTRAP_RESAMPLES
    while left > 0:
        take = min(rows, left)
        means.append(clean[rng.integers(n, size=(take, n))].mean(axis=1))
        left -= take
    low, high = np.quantile(np.concatenate(means), [(1 - level) / 2, (1 + level) / 2])
    # Rounded off below the values' own precision, so that a table prints 1.8, not 1.7999999.
    return mean, round(float(low), 9), round(float(high), 9)


def too_few_seeds(counts: Sequence[int]) -> str:
    """A sentence saying why some intervals are missing, or ``""`` when none is.

    >>> too_few_seeds([10, 10]), too_few_seeds([2])  # doctest: +ELLIPSIS
    ('', 'No interval is given where fewer than 5 seeds were run (here 2): ...')
    """
    few = sorted({c for c in counts if 0 < c < MIN_SEEDS})
    if not few:
        return ""
    shown = ", ".join(str(c) for c in few)
    return (
        f"No interval is given where fewer than {MIN_SEEDS} seeds were run (here {shown}): "
        "an interval from so few runs says nothing about the next one. Run with --seeds "
        f"{MIN_SEEDS} or more for intervals."
    )


def median(values: Sequence[float]) -> float:
    """:func:`statistics.median` of ``values``; NaN for none.

    An even count gives the mean of the middle two.

    >>> median([3.0, 1.0, 2.0]), median([4, 1, 3, 2]), median([1.0, math.inf]), median([])
    (2.0, 2.5, inf, nan)
    """
    return statistics.median(values) if values else math.nan
