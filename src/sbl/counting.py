"""Counts turned into estimates: the one smoothed success ratio every part uses.

>>> success_ratio(0, 0), success_ratio(3, 1), success_ratio(0, 8)
(0.5, 0.6666666666666666, 0.1)
"""

from __future__ import annotations

__all__ = ["success_ratio"]


def success_ratio(successes: float, failures: float) -> float:
    """Laplace's rule of succession: ``(successes + 1) / (successes + failures + 2)``.

    The chance the next try succeeds after ``successes`` and ``failures``: one half for
    something never tried, near 1 or 0 only after many tries, so that a new rule (a new place, a
    new action) counts and one that keeps failing counts little.
    """
    return (successes + 1.0) / (successes + failures + 2.0)
