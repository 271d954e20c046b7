"""``training``: how much training each learner needs for the hidden platform -- the paper's claim.

§V.C ends: SBL solves the water maze "with faster goal transfer and far less training than most
model-less learning algorithms such as reinforcement learning", with no numbers. This experiment
gives them. Every agent gets the same task: the hidden platform fixed at ``platform``, the start
moved every trial, up to ``trials`` trials of at most ``max_actions`` actions. The starts are drawn
per seed from a stream of their own (:func:`starts`), the same for every agent of a seed: at least
``min_distance`` metres from the platform's centre and never facing it within ``facing_margin_deg``
of the heading, so that no trial is won by driving straight ahead.

An agent is **trained** once it reaches the platform within ``criterion_ratio`` times the oracle's
actions (the noise-free shortest path from that trial's start) on ``criterion_run`` trials in a
row. The summary reports, per agent, the trials and the total actions spent until then (or "not
within N"), the learning curves (actions per trial, mean and 95% bootstrap interval over
seeds), and SBL's actions as a fraction of each baseline's on the same seeds; where SBL does not
win, it says so.

CSV columns: ``config, agent, seed, trial, start_x, start_y, start_heading_deg, platform_x,
platform_y, within`` (reached within ``criterion_ratio`` times the oracle), then the shared trial
columns (:data:`~sbl.experiments.rows.TRIAL_COLUMNS`).

The module is longer than the others (about 420 lines): the run, the criterion and the summary
that ranks the learners by it read as one; the water-maze comparisons that close the report's
training section are in :mod:`~sbl.experiments.maze_comparison`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbl.arena.oracle import arena_oracle
from sbl.arena.starts import draw_pose
from sbl.experiments.csvio import as_bool, as_float, group_by
from sbl.experiments.plots import plot_lines
from sbl.experiments.progress import counting
from sbl.experiments.rows import TRIAL_COLUMNS, trial_row
from sbl.experiments.spec import Check, Experiment, Job, Summary
from sbl.experiments.stats import median
from sbl.experiments.tables import fmt, fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, seeds_for
from sbl.runner import run_trials

__all__ = [
    "COLUMNS",
    "EXPERIMENT",
    "LEARNERS",
    "RunOutcome",
    "TrainingParams",
    "less_training",
    "outcomes",
    "starts",
    "trials_to_criterion",
]

#: The agents compared, SBL first; ``random`` is the floor every learner must beat.
LEARNERS: tuple[str, ...] = ("sbl", "qlearning", "qlearning-pose", "dynaq", "dynaq-pose", "random")


@dataclass(frozen=True, slots=True)
class TrainingParams:
    """Parameters of the training experiment."""

    trials: int = 50
    """Trials per run (the most an agent gets to reach the criterion)."""
    max_actions: int = 300
    """Action cap per trial, as in the water maze (an unreached trial counts this many)."""
    platform: tuple[float, float] = (1.5, 1.5)
    """The hidden platform's centre, fixed over the run (the water maze's first platform)."""
    min_distance: float = 0.6
    """Metres between a start and the platform's centre, at least."""
    facing_margin_deg: float = 30.0
    """A start's heading is never within this many degrees of the bearing to the platform."""
    margin: float = 0.2
    """Metres between a start and every wall, at least."""
    criterion_ratio: float = 3.0
    """A trial counts towards the criterion when reached within this many times the oracle's
    actions."""
    criterion_run: int = 3
    """Trials in a row that must count for the agent to be trained."""


def starts(seed: int, params: TrainingParams, size: float) -> list[tuple[float, float, float]]:
    """The start poses ``(x, y, heading_rad)`` of run ``seed``'s trials, one per trial.

    Drawn from the seed's own ``"starts"`` stream (so the same for every agent of a seed) by
    rejection (:func:`sbl.arena.starts.draw_pose`, the place first): uniform in the square
    ``margin`` inside the walls, at least ``min_distance`` from the platform, the heading uniform
    and at least ``facing_margin_deg`` off the bearing to it.

    >>> params = TrainingParams(trials=4)
    >>> poses = starts(0, params, 2.0)
    >>> len(poses), poses == starts(0, params, 2.0), poses != starts(1, params, 2.0)
    (4, True, True)
    >>> px, py = params.platform
    >>> all(math.hypot(x - px, y - py) >= params.min_distance for x, y, _ in poses)
    True
    >>> def off(x, y, h):  # radians between the heading and the bearing to the platform
    ...     return abs((h - math.atan2(py - y, px - x) + math.pi) % math.tau - math.pi)
    >>> all(math.degrees(off(*pose)) > params.facing_margin_deg for pose in poses)
    True
    """
    rng = np.random.default_rng(seeds_for(seed, "starts"))
    return [
        draw_pose(
            rng,
            size=size,
            margin=params.margin,
            platforms=[params.platform],
            min_distance=params.min_distance,
            min_angle_deg=params.facing_margin_deg,
            place_first=True,
        )
        for _ in range(params.trials)
    ]


def _run(job: Job, params: TrainingParams) -> list[dict[str, Any]]:
    config = arena_config()
    env, agent = build(config, "", job.agent, job.seed, job.agent_settings)
    platform = (float(params.platform[0]), float(params.platform[1]))
    poses = starts(job.seed, params, float(config.arena.size))
    results = run_trials(
        env,
        agent,
        trials=params.trials,
        max_actions=params.max_actions,
        seed=job.seed,  # the run's seed, as sbl run resets its world
        schedule=[{"start": pose, "platform": platform} for pose in poses],
        oracle=arena_oracle(config),
        on_step=counting(params.max_actions),
    )
    rows = []
    for k, result in enumerate(results):
        x, y, heading = result.start
        oracle = result.oracle_actions
        within = (
            result.reached
            and oracle is not None
            and result.actions <= params.criterion_ratio * max(1, oracle)
        )
        rows.append(
            {
                "config": job.config,
                "agent": job.agent,
                "seed": job.seed,
                "trial": k,
                "start_x": x,
                "start_y": y,
                "start_heading_deg": math.degrees(heading),
                "platform_x": platform[0],
                "platform_y": platform[1],
                "within": within,
            }
            | trial_row(result)
        )
    return rows


COLUMNS: tuple[str, ...] = (
    "config",
    "agent",
    "seed",
    "trial",
    "start_x",
    "start_y",
    "start_heading_deg",
    "platform_x",
    "platform_y",
    "within",
    *TRIAL_COLUMNS,
)


def trials_to_criterion(within: Sequence[bool], run: int) -> int | None:
    """The number of trials until the first ``run`` in a row are within, or None.

    >>> trials_to_criterion([False, True, True, False, True, True, True, False], 3)
    7
    >>> trials_to_criterion([True, True, False], 3) is None
    True
    """
    streak = 0
    for k, ok in enumerate(within):
        streak = streak + 1 if ok else 0
        if streak >= run:
            return k + 1
    return None


@dataclass(frozen=True, slots=True)
class RunOutcome:
    """What one run (one agent, one seed) needed to be trained."""

    trials: int | None
    """Trials until the criterion, None when it was not met within the run."""
    actions: float
    """Actions until the criterion; all the run's actions when it was not met (a lower bound)."""
    total: float
    """Actions over every trial of the run."""
    trials_run: int
    """Trials in the run."""


def outcomes(rows: Sequence[dict[str, str]], run: int) -> dict[str, dict[int, RunOutcome]]:
    """``agent -> seed -> RunOutcome`` from the CSV's rows (criterion: ``run`` in a row)."""
    result: dict[str, dict[int, RunOutcome]] = {}
    for (agent, seed), trials in group_by(list(rows), "agent", "seed").items():
        ordered = sorted(trials, key=lambda r: int(r["trial"]))
        actions = [as_float(r["actions"]) for r in ordered]
        needed = trials_to_criterion([as_bool(r["within"]) for r in ordered], run)
        spent = sum(actions[: needed if needed is not None else len(actions)])
        result.setdefault(agent, {})[int(seed)] = RunOutcome(
            needed, spent, sum(actions), len(ordered)
        )
    return result


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    series: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        series.setdefault(row["agent"], {}).setdefault(float(row["trial"]) + 1, []).append(
            as_float(row["actions"])
        )
    ratio: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        if row["oracle_actions"]:
            ratio.setdefault(row["agent"], {}).setdefault(float(row["trial"]) + 1, []).append(
                as_float(row["actions"]) / max(1.0, as_float(row["oracle_actions"]))
            )
    return [
        plot_lines(
            out_dir / "training.png",
            series,
            title="Training: hidden platform fixed, start moved every trial",
            xlabel="trial",
            ylabel="actions to the platform",
            cap=TrainingParams().max_actions,
        ),
        plot_lines(
            out_dir / "training-ratio.png",
            ratio,
            title="Training: actions over the oracle's, per trial",
            xlabel="trial",
            ylabel="actions / oracle's actions",
        ),
    ]


def _trials_cell(runs: Sequence[RunOutcome]) -> str:
    """Median trials to the criterion over seeds, and the range over the seeds trained.

    A run not trained counts as beyond its end.
    """
    if not runs:
        return "-"
    most = max(r.trials_run for r in runs)
    values = [r.trials if r.trials is not None else math.inf for r in runs]
    middle = median(values)
    trained = [r.trials for r in runs if r.trials is not None]
    if not trained:
        return f"not within {most}"
    span = f"{min(trained)}-{max(trained)}"
    if math.isinf(middle):
        return f"not within {most} ({len(trained)} trained: {span})"
    return f"{middle:g} ({span})"


def _summarize(rows: list[dict[str, str]], params: TrainingParams) -> Summary:
    runs = outcomes(rows, params.criterion_run)
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    trials = max((int(r["trial"]) + 1 for r in rows), default=0)
    header = [
        "agent",
        "seeds trained",
        "trials to criterion: median (range over seeds trained)",
        "actions to criterion",
        f"actions over {trials} trials",
        f"last {min(10, trials)} trials: actions / oracle",
        "reached",
    ]
    table = []
    for agent in agents:
        mine = [runs[agent][s] for s in sorted(runs[agent])]
        last = [
            as_float(r["actions"]) / max(1.0, as_float(r["oracle_actions"]))
            for r in rows
            if r["agent"] == agent and int(r["trial"]) >= trials - 10 and r["oracle_actions"]
        ]
        reached = sum(as_bool(r["reached"]) for r in rows if r["agent"] == agent)
        n = sum(1 for r in rows if r["agent"] == agent)
        untrained = sum(r.trials is None for r in mine)
        to_criterion = fmt_ci([r.actions for r in mine], 0)
        table.append(
            [
                agent,
                f"{len(mine) - untrained}/{len(mine)}",
                _trials_cell(mine),
                to_criterion + (" (a lower bound)" if untrained else ""),
                fmt_ci([r.total for r in mine], 0),
                fmt(median(last), 1) + " (median)",
                f"{reached}/{n}",
            ]
        )
    lines = [
        f"The hidden platform fixed at ({params.platform[0]:g}, {params.platform[1]:g}), the "
        f"start moved every trial (drawn per seed, the same for every agent; at least "
        f"{params.min_distance:g} m from the platform and never facing it within "
        f"±{params.facing_margin_deg:g}°), up to {trials} trials of at most "
        f"{params.max_actions} actions. An agent is trained once it reaches the platform within "
        f"{params.criterion_ratio:g}× the oracle's actions on {params.criterion_run} trials in a "
        'row; "actions to criterion" adds up every action until then (mean [95% bootstrap '
        "interval] over seeds; a run never trained counts all its actions, so its figure is a "
        "lower bound).",
        "",
        markdown_table(header, table),
    ]
    checks: list[Check] = []
    if "sbl" in runs:
        lines += ["", *_comparison(runs, params, trials, checks)]
    if "random" in runs:
        floor = runs["random"]
        for agent in agents:
            if agent in ("random", "sbl", "oracle"):
                continue
            shared = sorted(set(runs[agent]) & set(floor))
            spent = sum(runs[agent][s].total for s in shared)
            walked = sum(floor[s].total for s in shared)
            fewer = sum(runs[agent][s].total < floor[s].total for s in shared)
            checks.append(
                Check(
                    f"{agent}: over the {trials} trials at most random's actions (a sound "
                    "baseline)",
                    spent <= walked,
                    f"{spent:.0f} vs {walked:.0f} actions over {len(shared)} seeds "
                    f"({spent / walked if walked else math.nan:.2f}×); fewer than random's on "
                    f"{fewer} of them",
                )
            )
    return Summary("\n".join(lines), tuple(checks))


def _comparison(
    runs: dict[str, dict[int, RunOutcome]], params: TrainingParams, trials: int, checks: list[Check]
) -> list[str]:
    """SBL against each baseline on the same seeds: the table, the plain words, the checks.

    The verdict is :func:`less_training`'s: more seeds trained, or as many in fewer trials.
    """
    sbl = runs["sbl"]
    header = [
        "baseline",
        "trials to criterion (median): sbl vs baseline",
        "seeds trained: sbl vs baseline",
        "sbl's actions to criterion / baseline's",
        f"sbl's actions over {trials} trials / baseline's",
        "sbl needs less training",
    ]
    table, words = [], []
    for agent, theirs_by_seed in runs.items():
        if agent == "sbl":
            continue
        shared = sorted(set(sbl) & set(theirs_by_seed))
        mine = [sbl[s] for s in shared]
        theirs = [theirs_by_seed[s] for s in shared]
        spent = sum(r.actions for r in mine) / max(1.0, sum(r.actions for r in theirs))
        total = sum(r.total for r in mine) / max(1.0, sum(r.total for r in theirs))
        my_key, their_key = _training_needed(mine), _training_needed(theirs)
        wins, seen = less_training(mine, theirs)
        trials_text = f"{_trials_text(my_key[0], trials)} vs {_trials_text(their_key[0], trials)}"
        trained_text = f"{-my_key[1]}/{len(mine)} vs {-their_key[1]}/{len(theirs)}"
        table.append(
            [
                agent,
                trials_text,
                trained_text,
                f"{spent:.2f}",
                f"{total:.2f}",
                "yes" if wins else "**no**",
            ]
        )
        if not wins:
            words.append(f"SBL does not need less training than `{agent}`: {seen}.")
        if agent != "random":
            checks.append(
                Check(
                    f"sbl: needs less training than {agent} (trained on more seeds, or on as "
                    "many in fewer trials; same seeds)",
                    wins,
                    f"{seen}; median trials {trials_text}, "
                    f"{sum(r.actions for r in mine):.0f} vs {sum(r.actions for r in theirs):.0f} "
                    f"actions to criterion ({spent:.2f}×)",
                )
            )
    lines = [
        "SBL against each baseline over the same seeds. SBL needs less training when it is "
        "trained on more seeds, or on as many in fewer trials (their mean over the seeds each "
        "was trained on); never by its actions when neither was trained. Fractions below 1: "
        "SBL spent fewer actions.",
        "",
        markdown_table(header, table),
    ]
    if words:
        lines += ["", *words]
    else:
        lines += ["", "SBL needs less training than every baseline."]
    return lines


def less_training(mine: Sequence[RunOutcome], theirs: Sequence[RunOutcome]) -> tuple[bool, str]:
    """Whether runs ``mine`` needed less training than ``theirs`` (same seeds), and what was seen.

    Less training is the criterion reached on more seeds, or on as many (at least one) in fewer
    trials: their mean over the seeds each was trained on. Neither trained on any seed is no
    win, whatever the actions spent: a run never trained only shows how long it was.

    >>> done, never = RunOutcome(5, 100.0, 900.0, 30), RunOutcome(None, 900.0, 900.0, 30)
    >>> less_training([done, never], [never, never])
    (True, 'trained on 1/2 seeds vs 0/2: on more seeds')
    >>> less_training([never], [RunOutcome(None, 1e6, 1e6, 30)])
    (False, 'trained on 0/1 seeds vs 0/1: neither was trained, so no verdict (not by actions)')
    """
    a = [r.trials for r in mine if r.trials is not None]
    b = [r.trials for r in theirs if r.trials is not None]
    seen = f"trained on {len(a)}/{len(mine)} seeds vs {len(b)}/{len(theirs)}"
    if len(a) != len(b):
        return len(a) > len(b), f"{seen}: on {'more' if len(a) > len(b) else 'fewer'} seeds"
    if not a:
        return False, f"{seen}: neither was trained, so no verdict (not by actions)"
    mine_mean, their_mean = sum(a) / len(a), sum(b) / len(b)
    seen += f", in {mine_mean:.3g} vs {their_mean:.3g} trials to criterion (mean where trained)"
    if mine_mean < their_mean:
        return True, f"{seen}: in fewer trials"
    return False, f"{seen}: in {'as many' if mine_mean == their_mean else 'more'} trials"


def _training_needed(runs: Sequence[RunOutcome]) -> tuple[float, int]:
    """(median trials to criterion, minus the seeds trained): smaller is less training."""
    needed = [r.trials if r.trials is not None else math.inf for r in runs]
    return median(needed), -sum(r.trials is not None for r in runs)


def _trials_text(value: float, trials: int) -> str:
    return f"not within {trials}" if math.isinf(value) else f"{value:g}"


EXPERIMENT = Experiment(
    name="training",
    title="Training: how much each learner needs for the hidden platform (§V.C's claim)",
    version=2,
    columns=COLUMNS,
    configs=("platform-fixed",),
    default_agents=LEARNERS,
    params=TrainingParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
    actions_planned=lambda params: params.trials * params.max_actions,
)
