"""The training experiment: starts, the criterion, CSV, plots, summary, its place in the report."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import pytest

import sbl.baselines
from sbl.baselines.oracle import OracleAgent
from sbl.baselines.random_agent import RandomAgent
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.csvio import read_csv
from sbl.experiments.maze_comparison import maze_fractions
from sbl.experiments.sweep import run_experiment
from sbl.experiments.training import (
    LEARNERS,
    TrainingParams,
    outcomes,
    starts,
    trials_to_criterion,
)

TINY = TrainingParams(trials=4, max_actions=30)


def _as_sbl(agent: RandomAgent | OracleAgent) -> RandomAgent | OracleAgent:
    agent.name = "sbl"
    return agent


@pytest.fixture
def sbl_is_the_oracle(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A stand-in SBL that knows the way: it must win against every baseline."""
    factories = dict(sbl.baselines._FACTORIES)
    factories["sbl"] = lambda names, seed, config: _as_sbl(
        OracleAgent(names, seed=seed, env_config=config)
    )
    monkeypatch.setattr(sbl.baselines, "_FACTORIES", factories)
    yield


@pytest.fixture
def sbl_is_random(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A stand-in SBL that walks at random: it must lose against the oracle, and say so."""
    factories = dict(sbl.baselines._FACTORIES)
    factories["sbl"] = lambda names, seed, config: _as_sbl(RandomAgent(names, seed=seed))
    monkeypatch.setattr(sbl.baselines, "_FACTORIES", factories)
    yield


def test_training_is_an_experiment_of_all_with_the_six_learners() -> None:
    assert "training" in EXPERIMENT_NAMES
    experiment = get_experiment("training")
    assert experiment.default_agents == LEARNERS
    assert set(LEARNERS) == {"sbl", "qlearning", "qlearning-pose", "dynaq", "dynaq-pose", "random"}


@pytest.mark.parametrize("seed", range(5))
def test_starts_never_face_the_platform_and_are_fixed_per_seed(seed: int) -> None:
    params = TrainingParams(trials=50)
    poses = starts(seed, params, 2.0)
    assert poses == starts(seed, params, 2.0) and poses != starts(seed + 1, params, 2.0)
    assert len(set(poses)) == 50  # moved every trial
    px, py = params.platform
    for x, y, heading in poses:
        assert params.margin <= x <= 2.0 - params.margin
        assert params.margin <= y <= 2.0 - params.margin
        assert math.hypot(px - x, py - y) >= params.min_distance
        off = (heading - math.atan2(py - y, px - x) + math.pi) % (2 * math.pi) - math.pi
        assert math.degrees(abs(off)) > params.facing_margin_deg


def test_the_criterion_needs_the_run_in_a_row() -> None:
    assert trials_to_criterion([True, True, True], 3) == 3
    assert trials_to_criterion([True, False, True, True, False, True, True, True], 3) == 8
    assert trials_to_criterion([True, True, False, True, True], 3) is None
    assert trials_to_criterion([], 3) is None


def test_training_writes_csv_plots_and_summary(sbl_is_the_oracle: None, tmp_path: Path) -> None:
    experiment = get_experiment("training")
    agents = ("sbl", "random")
    result = run_experiment(
        experiment, seeds=2, out=tmp_path, agents=agents, progress=False, params=TINY
    )
    assert result.csv.read_text().splitlines()[0] == (
        "config,agent,seed,trial,start_x,start_y,start_heading_deg,platform_x,platform_y,within,"
        "reached,actions,oracle_actions,rules_max,rules_mean,rules_end,rejected_end,surprises_end"
    )
    rows = read_csv(result.csv)
    assert len(rows) == len(agents) * 2 * TINY.trials
    # Every agent of a seed meets the same starts, and the platform never moves.
    for seed in ("0", "1"):
        per_agent = {
            a: [
                (r["start_x"], r["start_y"], r["start_heading_deg"])
                for r in rows
                if r["agent"] == a and r["seed"] == seed
            ]
            for a in agents
        }
        assert per_agent["sbl"] == per_agent["random"]
    assert {(r["platform_x"], r["platform_y"]) for r in rows} == {("1.5", "1.5")}
    assert [p.name for p in result.plots] == ["training.png", "training-ratio.png"]
    for plot in result.plots:
        assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = (tmp_path / "training" / "summary.md").read_text()
    assert summary == result.summary.markdown + "\n"
    # The oracle is within 3x of itself on every trial: trained at trial 3 exactly, on each seed.
    runs = outcomes(rows, TINY.criterion_run)
    assert [runs["sbl"][s].trials for s in (0, 1)] == [3, 3]
    assert [runs["random"][s].trials for s in (0, 1)] == [None, None]
    assert "| sbl | 2/2 | 3 (3-3) |" in summary
    assert "| random | 0/2 | not within 4 |" in summary
    assert "SBL needs less training than every baseline." in summary


def test_the_summary_says_where_sbl_does_not_win(sbl_is_random: None, tmp_path: Path) -> None:
    result = run_experiment(
        get_experiment("training"),
        seeds=1,
        out=tmp_path,
        agents=("sbl", "oracle"),
        progress=False,
        params=TINY,
    )
    assert "SBL does not need less training than `oracle`" in result.summary.markdown
    assert "| oracle | not within 4 vs 3 | 0/1 vs 1/1 |" in result.summary.markdown
    assert "**no**" in result.summary.markdown
    check = next(c for c in result.summary.checks if "than oracle" in c.claim)
    assert check.passed is False


def test_maze_fractions_compare_sbl_with_each_baseline_on_the_same_seeds() -> None:
    def row(agent: str, seed: int, actions: int) -> dict[str, str]:
        return {"agent": agent, "seed": str(seed), "actions": str(actions)}

    fig6a = [row("sbl", 0, 100), row("sbl", 1, 100), row("random", 0, 400), row("random", 1, 400)]
    fig6b = [row("sbl", 0, 300), row("qlearning", 0, 200), row("qlearning", 1, 999)]
    text = maze_fractions({"fig6a": fig6a, "fig6b": fig6b})
    assert "| random | 0.25 | - |" in text
    assert "| qlearning | - | 1.50 |" in text  # seed 1 has no SBL run: left out
    assert "SBL does not win against `qlearning` in fig6b" in text
    assert maze_fractions({"fig6a": fig6a[2:]}) == ""  # no SBL: nothing to compare


def test_all_runs_a_smaller_training_and_says_so() -> None:
    from sbl.experiments.report import ALL_TRAINING_SEEDS, ALL_TRAINING_TRIALS, _training_budget

    params, seeds, note = _training_budget(TrainingParams(), 10)
    assert (params.trials, seeds) == (ALL_TRAINING_TRIALS, ALL_TRAINING_SEEDS)
    assert params.max_actions == TrainingParams().max_actions
    assert f"runs {ALL_TRAINING_TRIALS} trials (not 50)" in note
    assert _training_budget(TrainingParams(), 2)[1] == 2


def _rows(agent: str, seed: int, within: list[bool], actions: int) -> list[dict[str, str]]:
    return [
        {
            "agent": agent,
            "seed": str(seed),
            "trial": str(k),
            "within": "true" if ok else "false",
            "reached": "true" if ok else "false",
            "actions": str(actions),
            "oracle_actions": "7",
        }
        for k, ok in enumerate(within)
    ]


def test_at_a_median_tie_more_seeds_trained_is_less_training() -> None:
    from sbl.experiments.training import EXPERIMENT

    never, late = [False] * 6, [False, False, False, True, True, True]
    rows = [
        *_rows("sbl", 0, late, 50),
        *_rows("sbl", 1, never, 50),
        *_rows("qlearning", 0, never, 40),
        *_rows("qlearning", 1, never, 40),
    ]
    summary = EXPERIMENT.summarize(rows, TrainingParams(trials=6))
    # Both medians are "not within 6"; SBL is trained on one seed, so it needs less training
    # although it spent more actions.
    assert "| sbl | 1/2 | not within 6 (1 trained: 6-6) |" in summary.markdown
    assert "| qlearning | not within 6 vs not within 6 | 1/2 vs 0/2 | 1.25 | 1.25 | yes |" in (
        summary.markdown
    )
    assert [c.passed for c in summary.checks if c.claim.startswith("sbl:")] == [True]


def _verdict(rows: list[dict[str, str]], trials: int = 6) -> tuple[bool | None, str, str]:
    from sbl.experiments.training import EXPERIMENT

    summary = EXPERIMENT.summarize(rows, TrainingParams(trials=trials))
    [check] = [c for c in summary.checks if c.claim.startswith("sbl: needs less training")]
    return check.passed, check.detail, summary.markdown


NEVER, LATE = [False] * 6, [False, False, False, True, True, True]
EARLY = [False, True, True, True, True, True]


def test_neither_trained_is_no_pass_whatever_the_actions() -> None:
    # The report's old PASS: neither trained, SBL spent fewer actions (a tie-break on actions).
    rows = [
        *_rows("sbl", 0, NEVER, 10),
        *_rows("sbl", 1, NEVER, 10),
        *_rows("qlearning", 0, NEVER, 300),
        *_rows("qlearning", 1, NEVER, 300),
    ]
    passed, detail, markdown = _verdict(rows)
    assert passed is False
    assert detail.startswith("trained on 0/2 seeds vs 0/2: neither was trained, so no verdict")
    assert "| qlearning | not within 6 vs not within 6 | 0/2 vs 0/2 | 0.03 | 0.03 | **no** |" in (
        markdown
    )
    assert "SBL does not need less training than `qlearning`: trained on 0/2" in markdown


def test_as_many_seeds_trained_is_decided_by_trials_not_actions() -> None:
    # dynaq-pose in the report: each trained on 1 of 4 seeds, medians both "not within", and a
    # PASS for SBL's fewer actions. Now the trials where each was trained decide.
    rows = [
        *_rows("sbl", 0, LATE, 10),
        *_rows("sbl", 1, NEVER, 10),
        *_rows("dynaq-pose", 0, EARLY, 300),
        *_rows("dynaq-pose", 1, NEVER, 300),
    ]
    passed, detail, _ = _verdict(rows)
    assert passed is False  # SBL spent 3 % of the actions, but was trained later: 6 vs 4
    assert detail.startswith(
        "trained on 1/2 seeds vs 1/2, in 6 vs 4 trials to criterion (mean where trained): "
        "in more trials"
    )
    swapped = [dict(r, agent={"sbl": "dynaq-pose", "dynaq-pose": "sbl"}[r["agent"]]) for r in rows]
    passed, detail, _ = _verdict(swapped)
    assert passed is True and detail.startswith(
        "trained on 1/2 seeds vs 1/2, in 4 vs 6 trials to criterion (mean where trained): "
        "in fewer trials"
    )
    same = [*_rows("sbl", 0, LATE, 10), *_rows("dynaq-pose", 0, LATE, 300)]
    passed, detail, _ = _verdict(same)
    assert passed is False and detail.startswith(
        "trained on 1/1 seeds vs 1/1, in 6 vs 6 trials to criterion (mean where trained): "
        "in as many trials"
    )


def test_fewer_seeds_trained_is_no_pass_even_in_fewer_trials() -> None:
    rows = [
        *_rows("sbl", 0, EARLY, 10),
        *_rows("sbl", 1, NEVER, 10),
        *_rows("qlearning", 0, LATE, 300),
        *_rows("qlearning", 1, LATE, 300),
    ]
    passed, detail, _ = _verdict(rows)
    assert passed is False
    assert detail.startswith("trained on 1/2 seeds vs 2/2: on fewer seeds")


def test_maze_floor_says_where_a_baseline_is_worse_than_random() -> None:
    from sbl.experiments.maze_comparison import maze_floor

    def row(agent: str, seed: int, actions: int) -> dict[str, str]:
        return {"agent": agent, "seed": str(seed), "actions": str(actions)}

    fig6a = [row("random", s, 100) for s in range(3)] + [
        row("qlearning", 0, 110),
        row("qlearning", 1, 120),
        row("qlearning", 2, 130),
        *(row("dynaq-pose", s, 50) for s in range(3)),
    ]
    text = maze_floor({"fig6a": fig6a})
    # Three seeds: the mean difference, no interval (fewer than 5 seeds).
    assert "| dynaq-pose | 0.50 (-50, n=3) |" in text
    assert "`qlearning` took more actions than `random` in fig6a: 1.20 (+20, n=3)." in text
    assert "a view stands for many places" in text
    assert maze_floor({"fig6a": fig6a[3:]}) == ""  # no random: no floor to compare with


def test_stored_runs_are_keyed_on_a_baselines_values() -> None:
    # A stored qlearning run of other values (before its tuning, say) is recomputed, not reused.
    import dataclasses

    from sbl.baselines.qlearning import QLEARNING
    from sbl.experiments.cache import key
    from sbl.experiments.spec import Job
    from sbl.experiments.training import EXPERIMENT

    tuned = key(EXPERIMENT, Job("training", "platform-fixed", "qlearning", 0))
    assert tuned["agent_values"] == dataclasses.asdict(QLEARNING)
    assert "agent_values" not in key(EXPERIMENT, Job("training", "platform-fixed", "random", 0))
    assert "agent_values" not in key(EXPERIMENT, Job("training", "platform-fixed", "sbl", 0))
