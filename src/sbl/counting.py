"""Counting successes: the one smoothed success ratio that rules, views and actions share."""

from __future__ import annotations

__all__ = ["success_ratio"]


def success_ratio(successes: float, failures: float) -> float:
    """Laplace's rule of succession, ``(s + 1) / (s + f + 2)``: never 0 or 1, ½ with no evidence.

    >>> success_ratio(0, 0), success_ratio(3, 1)
    (0.5, 0.6666666666666666)
    """
    return (successes + 1.0) / (successes + failures + 2.0)
