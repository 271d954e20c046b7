"""The SBL agent reaches a visible goal, on fixed seeds, within a stated multiple of the oracle.

In the spirit of Stable-Baselines3's identity tests: if the agent stops using what it learns,
this fails. The figures it guards (seeds 0-5, three trials each, as ``sbl run``): 18 of 18 trials
reached, a median of 4.6x the oracle's shortest path (``benchmarks/agent_quality.py`` gives the
many-seed figure with an interval). The planner before this bound was set reached 15 of 18 at
7.1x, so the bounds below catch a regression of that size.
"""

from __future__ import annotations

import statistics

from sbl.session import run_session

SEEDS = range(6)
MOST_TIMES_THE_ORACLE = 8.0
LEAST_REACHED = 16


def test_sbl_reaches_a_visible_goal_within_a_multiple_of_the_oracle() -> None:
    ratios: list[float] = []
    reached = 0
    for seed in SEEDS:
        result = run_session(seed=seed, goal="visible", trials=3, max_actions=300)
        for trial in result.trials:
            assert trial.oracle_actions is not None and trial.oracle_actions > 0
            # A trial not reached counts its whole cap, as the benchmarks count it.
            ratios.append(trial.actions / trial.oracle_actions)
            reached += trial.reached
    assert reached >= LEAST_REACHED, f"only {reached} of {3 * len(SEEDS)} trials reached"
    median = statistics.median(ratios)
    assert median <= MOST_TIMES_THE_ORACLE, f"median {median:.1f}x the oracle"
