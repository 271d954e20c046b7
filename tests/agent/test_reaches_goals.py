"""The SBL agent reaches a visible goal, on fixed seeds, within a stated multiple of the oracle.

In the spirit of Stable-Baselines3's identity tests: if the agent stops using what it learns,
this fails. On these seeds (three trials each, as ``sbl run``) the agent reaches 13 of 18 trials
at a median of 9.9x the oracle's shortest path; an agent that does not use its model reaches
few trials and takes 300 actions on the rest (about 35x). The figure moves a lot with the
agent's random numbers alone: the same code and seeds 0-11 with four different random streams
gave medians of 4.1x to 22x over trials 2-3, so the bounds guard against losing the skill, not
against a change of luck; ``benchmarks/agent_quality.py`` gives the 40-seed figure with an
interval.
"""

from __future__ import annotations

import statistics

import pytest

from sbl.session import run_session

SEEDS = range(6)
MOST_TIMES_THE_ORACLE = 14.0
LEAST_REACHED = 12


@pytest.mark.slow  # 18 trials of up to 300 actions: over half of tests/agent's time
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
