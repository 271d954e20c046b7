"""Fig. 5a: the model's size against the number of available actions (SBL only).

Each configuration offers the first N of ``forward, backward, left, right, left-big, right-big,
forward-big, stay`` (N = 4…8, the four defaults, then one more at a time). As in Fig. 5b, the
robot executes a fixed sequence of ``steps`` actions, drawn uniformly from the N available ones
with the seed's ``"actions-N"`` stream, and SBL learns from what they do (its planner does not
choose them: the model is what is measured, and planning over many rules is the costly part of a
visible-goal trial). The arena has no platform. A run's **rules max** is the largest active-rule
count over its steps, its **rules avg** the mean over its steps. Baselines have no rules.

CSV columns: ``config, n_actions, agent, seed, step, action, rules, rejected, surprises`` (one
row per step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbl.arena.config import ACTION_NAMES
from sbl.experiments.csvio import as_float, group_by
from sbl.experiments.fig5b import ScriptedActions, scripted_rows
from sbl.experiments.plots import plot_lines
from sbl.experiments.spec import Experiment, Job, Summary
from sbl.experiments.tables import fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, seeds_for

__all__ = ["EXPERIMENT", "Fig5aParams", "run_rows_summary"]


@dataclass(frozen=True, slots=True)
class Fig5aParams:
    """Parameters of Fig. 5a."""

    steps: int = 200
    """Length of each run's fixed action sequence."""


def _n(config: str) -> int:
    return int(config.split("-")[1])


def action_sequence(seed: int, n: int, steps: int) -> list[str]:
    """The fixed action sequence of ``seed`` over the first ``n`` actions."""
    rng = np.random.default_rng(seeds_for(seed, f"actions-{n}"))
    return [ACTION_NAMES[int(i)] for i in rng.integers(n, size=steps)]


def _run(job: Job, params: Fig5aParams) -> list[dict[str, Any]]:
    n = _n(job.config)
    config = arena_config(actions=ACTION_NAMES[:n], platform=None)
    env, inner = build(config, "", job.agent, job.seed, job.agent_settings)
    agent = ScriptedActions(inner, action_sequence(job.seed, n, params.steps))
    return scripted_rows(job, env, agent, params.steps, n_actions=n)


def run_rows_summary(rows: list[dict[str, str]]) -> tuple[float, float]:
    """A run's (rules max, rules avg) from its step rows (NaN without rules)."""
    counts = [as_float(r["rules"]) for r in rows if r["rules"] != ""]
    if not counts:
        return math.nan, math.nan
    return max(counts), sum(counts) / len(counts)


def _per_run(rows: list[dict[str, str]]) -> dict[str, dict[float, list[tuple[float, float]]]]:
    out: dict[str, dict[float, list[tuple[float, float]]]] = {}
    for (agent, n, _seed), run in group_by(rows, "agent", "n_actions", "seed").items():
        out.setdefault(agent, {}).setdefault(float(n), []).append(run_rows_summary(run))
    return out


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    runs = _per_run(rows)
    series: dict[str, dict[float, list[float]]] = {}
    for agent, by_n in runs.items():
        series[f"{agent} rules max"] = {n: [r[0] for r in v] for n, v in by_n.items()}
        series[f"{agent} rules avg"] = {n: [r[1] for r in v] for n, v in by_n.items()}
    path = plot_lines(
        out_dir / "fig5a.png",
        series,
        title="Fig. 5a: model size against the number of actions",
        xlabel="available actions",
        ylabel="active rules",
        xticks=range(4, len(ACTION_NAMES) + 1),
    )
    return [path]


def _slope(xs: list[float], ys: list[float]) -> tuple[float, float]:
    # Least-squares slope and R² of a line through the means.
    n = len(xs)
    if n < 2:
        return math.nan, math.nan
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True))
    syy = sum((y - my) ** 2 for y in ys)
    slope = sxy / sxx if sxx else math.nan
    r2 = (sxy * sxy) / (sxx * syy) if sxx and syy else math.nan
    return slope, r2


def _summarize(rows: list[dict[str, str]], params: Fig5aParams) -> Summary:
    runs = _per_run(rows)
    lines = [
        f"Model size against the number of available actions, over a fixed sequence of "
        f"{params.steps} random actions per run."
    ]
    for agent, by_n in runs.items():
        table = [
            [int(n), len(v), fmt_ci([r[0] for r in v]), fmt_ci([r[1] for r in v])]
            for n, v in sorted(by_n.items())
        ]
        lines += ["", f"**{agent}**", ""]
        lines.append(markdown_table(["actions", "seeds", "rules max", "rules avg"], table))
        xs = sorted(by_n)
        means = [sum(r[0] for r in by_n[x]) / len(by_n[x]) for x in xs]
        slope, r2 = _slope(xs, means)
        lines.append(
            f"\nRules max grows by {slope:.1f} a new action (least squares over the means, "
            f"R² = {r2:.2f}); the paper reports linear growth (Fig. 5a, no numbers)."
        )
    return Summary("\n".join(lines))


EXPERIMENT = Experiment(
    name="fig5a",
    title="Fig. 5a: scalability to the number of actions",
    version=3,
    columns=(
        "config",
        "n_actions",
        "agent",
        "seed",
        "step",
        "action",
        "rules",
        "rejected",
        "surprises",
    ),
    configs=tuple(f"actions-{n}" for n in range(4, len(ACTION_NAMES) + 1)),
    default_agents=("sbl",),
    allowed_agents=("sbl",),
    actions_planned=lambda params: params.steps,
    params=Fig5aParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
)
