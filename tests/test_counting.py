"""The smoothed success ratio: one half untried, between 0 and 1, up with successes."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from sbl.counting import success_ratio

COUNTS = st.integers(0, 10**6)


def test_untried_is_one_half() -> None:
    assert success_ratio(0, 0) == 0.5


@given(successes=COUNTS, failures=COUNTS)
def test_it_is_a_probability_that_rises_with_successes_and_falls_with_failures(
    successes: int, failures: int
) -> None:
    ratio = success_ratio(successes, failures)
    assert 0.0 < ratio < 1.0
    assert success_ratio(successes + 1, failures) > ratio > success_ratio(successes, failures + 1)
    assert ratio == (successes + 1.0) / (successes + failures + 2.0)
