"""The water maze of Fig. 6 and Fig. 7: a hidden platform, 9 trials, something moved every 3.

Shared by :mod:`~sbl.experiments.fig6a` (fixed platform, the start moved every ``block`` trials),
:mod:`~sbl.experiments.fig6b` (fixed start, the platform moved every ``block`` trials) and
:mod:`~sbl.experiments.fig7` (fig6b's traces). The goal is hidden: the agent gets no goal scene,
only the platform's reward when it stands on it. Unreached trials count ``max_actions``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from sbl.arena.oracle import arena_oracle
from sbl.arena.starts import platform_places, start_pose
from sbl.experiments.csvio import as_float, group_by
from sbl.experiments.plots import plot_lines
from sbl.experiments.progress import counting
from sbl.experiments.rows import TRIAL_COLUMNS, trial_row
from sbl.experiments.spec import Check, Experiment, Job, Summary
from sbl.experiments.stats import median
from sbl.experiments.tables import fmt, fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, pose_rad, seeds_for
from sbl.runner import TrialResult, run_trials

__all__ = [
    "COLUMNS",
    "WaterMazeParams",
    "maze_experiment",
    "plot_actions",
    "run_maze",
    "schedule",
    "summarize_maze",
    "trial_rows",
]


@dataclass(frozen=True, slots=True)
class WaterMazeParams:
    """Parameters of the water maze (Fig. 6a, 6b, 7)."""

    trials: int = 9
    """Trials per run (the paper: 9)."""
    block: int = 3
    """Trials between two relocations (the paper: 3)."""
    max_actions: int = 300
    """Action cap per trial (an unreached trial counts this many actions)."""
    starts: tuple[tuple[float, float, float], ...] = (
        (0.5, 0.5, 45.0),
        (1.6, 0.4, 90.0),
        (0.4, 1.6, 0.0),
    )
    """Start poses ``(x, y, heading_deg)``: block k of fig6a uses start k; fig6b the first."""
    platforms: tuple[tuple[float, float], ...] = ((1.5, 1.5), (0.5, 1.5), (1.5, 0.5))
    """Platform centres: block k of fig6b uses platform k; fig6a the first."""
    dwell: int = 15
    """Actions the SBL agent stays on the platform once found, looking around (not counted).
    The baselines end a trial on arrival, as before: a Q-learner's update there is terminal."""
    random_layout: bool = True
    """Draw each seed's starts and platforms (no first start of a block facing its platform
    within ±30°, platforms apart); ``False`` uses ``starts`` and ``platforms`` as given (their
    starts face the platform: a robot driving straight ahead finds it)."""
    ratio_limit: float = 6.0
    """Check: from trial 2 of each block on, SBL's median actions / oracle actions at most this."""
    qlearning_fraction: float = 1.0 / 3.0
    """Check: SBL's actions over all trials at most this fraction of ``qlearning``'s."""


def layout(
    params: WaterMazeParams, moving: str, seed: int
) -> tuple[list[tuple[float, float, float]], list[tuple[float, float]]]:
    """The start poses (radians) and platform centres of a run, one per block."""
    blocks = -(-params.trials // params.block)
    if not params.random_layout:
        return [pose_rad(s) for s in params.starts], list(params.platforms)
    config = arena_config()
    rng = np.random.default_rng(seeds_for(seed, "layout"))
    if moving == "start":
        platforms = platform_places(config, rng, 1)
        starts = [start_pose(config, rng, platforms) for _ in range(blocks)]
    else:
        platforms = platform_places(config, rng, blocks)
        starts = [start_pose(config, rng, platforms)]
    return starts, platforms


def schedule(params: WaterMazeParams, moving: str, seed: int = 0) -> list[dict[str, Any]]:
    """Reset options per trial: ``moving`` is ``"start"`` (fig6a) or ``"platform"`` (fig6b)."""
    starts, platforms = layout(params, moving, seed)
    options = []
    for k in range(params.trials):
        block = k // params.block
        start = starts[block % len(starts)] if moving == "start" else starts[0]
        platform = platforms[block % len(platforms)] if moving == "platform" else platforms[0]
        options.append({"start": start, "platform": platform})
    return options


def run_maze(job: Job, params: WaterMazeParams, moving: str) -> list[TrialResult]:
    """Run one water-maze run of ``job``'s agent and seed."""
    config = arena_config()
    env, agent = build(config, "", job.agent, job.seed, job.agent_settings)
    return run_trials(
        env,
        agent,
        trials=params.trials,
        max_actions=params.max_actions,
        seed=job.seed,  # the run's seed, as sbl run resets its world
        schedule=schedule(params, moving, job.seed),
        dwell=params.dwell if job.agent == "sbl" else 0,
        oracle=arena_oracle(config),
        on_step=counting(params.max_actions),
    )


COLUMNS: tuple[str, ...] = (
    "config",
    "agent",
    "seed",
    "trial",
    "block",
    "start_x",
    "start_y",
    "start_heading_deg",
    "platform_x",
    "platform_y",
    *TRIAL_COLUMNS,
)


def trial_rows(job: Job, params: WaterMazeParams, moving: str) -> list[dict[str, Any]]:
    """One CSV row per trial of one run."""
    rows = []
    for k, result in enumerate(run_maze(job, params, moving)):
        x, y, heading = result.start
        px, py = result.platform if result.platform is not None else (None, None)
        rows.append(
            {
                "config": job.config,
                "agent": job.agent,
                "seed": job.seed,
                "trial": k,
                "block": k // params.block,
                "start_x": x,
                "start_y": y,
                "start_heading_deg": math.degrees(heading),
                "platform_x": px,
                "platform_y": py,
            }
            | trial_row(result)
        )
    return rows


def plot_actions(rows: list[dict[str, str]], path: Path, title: str) -> Path:
    """Actions per trial, one panel per agent (mean and 95% bootstrap interval over seeds).

    A dashed line marks each relocation (the start or the platform moved), a dotted one the cap.
    """
    series: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        series.setdefault(row["agent"], {}).setdefault(float(row["trial"]) + 1, []).append(
            as_float(row["actions"])
        )
    trials = sorted({int(r["trial"]) + 1 for r in rows})
    blocks = {int(r["trial"]): int(r["block"]) for r in rows}
    what = rows[0]["config"].split("-")[0] if rows else "start"  # start-moves, platform-moves
    moved = [k + 1 - 0.5 for k in sorted(blocks) if k > 0 and blocks[k] != blocks.get(k - 1)]
    return plot_lines(
        path,
        series,
        title=title,
        xlabel="trial",
        ylabel="actions to the platform",
        xticks=trials,
        marks=[(x, f"{what} moved") for x in moved],
        cap=WaterMazeParams().max_actions,
    )


def _later(row: dict[str, str], params: WaterMazeParams) -> bool:
    # A trial after the first of its block, with a path to measure.
    return int(row["trial"]) % params.block >= 1 and bool(row["oracle_actions"])


def spl(rows: list[dict[str, str]]) -> float:
    """Success weighted by path length over ``rows`` with an oracle path (NaN for none)."""
    values = [
        (
            as_float(r["oracle_actions"])
            / max(as_float(r["actions"]), as_float(r["oracle_actions"]))
            if r["reached"] == "true"
            else 0.0
        )
        for r in rows
        if r["oracle_actions"] and as_float(r["oracle_actions"]) > 0
    ]
    return sum(values) / len(values) if values else math.nan


def summarize_maze(
    rows: list[dict[str, str]], params: WaterMazeParams, *, peaks: bool, what: str
) -> Summary:
    """The table of actions per trial and agent, and the checks of Fig. 6."""
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    by = group_by(rows, "agent", "trial")
    trials = sorted({int(r["trial"]) for r in rows})
    header = ["agent", *(f"trial {t + 1}" for t in trials), "total", "reached", "SPL, later"]
    table = []
    totals: dict[str, dict[str, float]] = {}
    for agent in agents:
        cells = [fmt_ci([as_float(r["actions"]) for r in by[(agent, str(t))]], 0) for t in trials]
        per_seed = group_by([r for r in rows if r["agent"] == agent], "seed")
        totals[agent] = {
            s[0]: sum(as_float(r["actions"]) for r in run) for s, run in per_seed.items()
        }
        reached = sum(r["reached"] == "true" for r in rows if r["agent"] == agent)
        n = sum(1 for r in rows if r["agent"] == agent)
        later_spl = spl([r for r in rows if r["agent"] == agent and _later(r, params)])
        table.append(
            [
                agent,
                *cells,
                fmt_ci(list(totals[agent].values()), 0),
                f"{reached}/{n}",
                fmt(later_spl, 3),
            ]
        )
    lines = [
        f"{what}; hidden platform, {params.trials} trials, cap {params.max_actions} actions "
        "(an unreached trial counts the cap). Actions per trial, mean [95% bootstrap interval] "
        "over seeds. SPL, later: success weighted by path length (Anderson et al. 2018), the "
        "mean of reached·oracle/max(actions, oracle) over the trials after the first of each "
        "block. The paper shows 3 runs per panel, no table.",
        "",
        markdown_table(header, table),
    ]
    checks: list[Check] = []
    if "sbl" in agents:
        sbl = [r for r in rows if r["agent"] == "sbl"]
        later = [r for r in sbl if _later(r, params)]
        ratios = [as_float(r["actions"]) / max(1.0, as_float(r["oracle_actions"])) for r in later]
        middle = median(ratios)
        reached_later = sum(r["reached"] == "true" for r in later)
        checks.append(
            Check(
                f"sbl: from trial 2 of each block on, median actions at most "
                f"{params.ratio_limit:g}× the oracle's",
                middle <= params.ratio_limit,
                f"median ratio {fmt(middle, 2)} over {len(ratios)} trials; reached "
                f"{reached_later}/{len(later)}, SPL {fmt(spl(later), 3)}",
            )
        )
        if "qlearning" in totals:
            shared = sorted(set(totals["sbl"]) & set(totals["qlearning"]))
            mine = sum(totals["sbl"][s] for s in shared)
            theirs = sum(totals["qlearning"][s] for s in shared)
            checks.append(
                Check(
                    f"sbl: over the {params.trials} trials at most "
                    f"{params.qlearning_fraction:.2g} of qlearning's actions (same seeds)",
                    theirs > 0 and mine <= params.qlearning_fraction * theirs,
                    f"{mine:.0f} vs {theirs:.0f} actions over {len(shared)} seeds "
                    f"({mine / theirs if theirs else math.nan:.2f}×; qlearning capped at "
                    f"{params.max_actions} a trial)",
                )
            )
        if peaks:
            mean = {
                t: sum(as_float(r["actions"]) for r in by[("sbl", str(t))])
                / len(by[("sbl", str(t))])
                for t in trials
            }
            parts, ok = [], True
            for first in range(params.block, params.trials, params.block):
                last = min(first + params.block - 1, params.trials - 1)
                if first not in mean or last not in mean or first - 1 not in mean:
                    continue
                peak = mean[first] > mean[first - 1]
                fall = mean[last] < mean[first]
                ok = ok and peak and fall
                parts.append(
                    f"trial {first}→{first + 1}: {mean[first - 1]:.0f}→{mean[first]:.0f} "
                    f"(peak {'yes' if peak else 'no'}), then {mean[last]:.0f} at trial "
                    f"{last + 1} (fall {'yes' if fall else 'no'})"
                )
            checks.append(
                Check(
                    "sbl: after the platform moves there is a peak, then a fall",
                    ok and bool(parts),
                    "; ".join(parts) or "no relocation in the run",
                )
            )
    return Summary("\n".join(lines), tuple(checks))


def _plot_maze(rows: list[dict[str, str]], out_dir: Path, *, name: str, title: str) -> list[Path]:
    return [plot_actions(rows, out_dir / f"{name}.png", title)]


def maze_experiment(
    name: str, title: str, *, moving: str, plot_title: str, what: str, peaks: bool
) -> Experiment:
    """A water-maze experiment in which ``moving`` ("start" or "platform") moves every block.

    Fig. 6a and Fig. 6b differ only in what moves, how they are titled and whether the checks
    look for a peak after each move.
    """
    return Experiment(
        name=name,
        title=title,
        version=3,
        columns=COLUMNS,
        configs=(f"{moving}-moves",),
        default_agents=("sbl", "random", "qlearning", "qlearning-pose", "oracle"),
        params=WaterMazeParams(),
        run=partial(trial_rows, moving=moving),
        plot=partial(_plot_maze, name=name, title=plot_title),
        summarize=partial(summarize_maze, peaks=peaks, what=what),
        actions_planned=lambda params: params.trials * params.max_actions,
    )
