"""Statistics over seeds: each seed is one independent run, so the seeds are the sample.

Intervals are 95% Student-t intervals of the mean over seeds (:func:`mean_ci`).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence

__all__ = ["mean_ci", "median"]


def mean_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and a Student-t confidence interval of the mean; NaNs are dropped.

    >>> mean_ci([1.0, 2.0, 3.0])  # doctest: +ELLIPSIS
    (2.0, -0.484..., 4.484...)
    >>> mean_ci([5.0])
    (5.0, 5.0, 5.0)
    """
    clean = [v for v in values if not math.isnan(v)]
    if not clean:
        return math.nan, math.nan, math.nan
    n = len(clean)
    mean = sum(clean) / n
    if n < 2:
        return mean, mean, mean
    from scipy import stats

    sd = math.sqrt(sum((v - mean) ** 2 for v in clean) / (n - 1))
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * sd / math.sqrt(n)
    return mean, mean - half, mean + half


def median(values: Sequence[float]) -> float:
    """:func:`statistics.median` of ``values``; NaN for none.

    An even count gives the mean of the middle two.

    >>> median([3.0, 1.0, 2.0]), median([4, 1, 3, 2]), median([1.0, math.inf]), median([])
    (2.0, 2.5, inf, nan)
    """
    return statistics.median(values) if values else math.nan
