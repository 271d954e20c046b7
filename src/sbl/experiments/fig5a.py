"""Fig. 5a: the model's size against the number of available actions (SBL only).

Each configuration offers the first N of ``forward, backward, left, right, left-big, right-big,
forward-big, stay`` (N = 4…8, the four defaults, then one more at a time). In each, the SBL agent
runs ``trials`` visible-goal trials from the default start to the default platform; the row of a
trial holds its rule counts. A run's **rules max** is the largest active-rule count over all its
steps, its **rules avg** the step-weighted mean. Baselines have no rules and are not run.

CSV columns: ``config, n_actions, agent, seed, trial`` and the shared trial columns
(:data:`~sbl.experiments.common.TRIAL_COLUMNS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbl.arena.config import ACTION_NAMES
from sbl.experiments.common import (
    TRIAL_COLUMNS,
    Experiment,
    Job,
    Summary,
    arena_config,
    as_float,
    build,
    fmt_ci,
    group_by,
    markdown_table,
    plot_lines,
    seeds_for,
    trial_row,
)
from sbl.runner import run_trials

__all__ = ["EXPERIMENT", "Fig5aParams", "run_rows_summary"]


@dataclass(frozen=True, slots=True)
class Fig5aParams:
    """Parameters of Fig. 5a."""

    trials: int = 3
    """Visible-goal trials per run."""
    max_actions: int = 100
    """Action cap per trial."""
    goal_heading_deg: float = 90.0
    """The visible goal: the view from the platform centre facing this way (90: north)."""


def _n(config: str) -> int:
    return int(config.split("-")[1])


def _run(job: Job, params: Fig5aParams) -> list[dict[str, Any]]:
    n = _n(job.config)
    config = arena_config(actions=ACTION_NAMES[:n])
    env, agent = build(config, "", job.agent, job.seed)
    results = run_trials(
        env,
        agent,
        trials=params.trials,
        max_actions=params.max_actions,
        seed=seeds_for(job.seed, "env"),
        visible=True,
        goal_heading=math.radians(params.goal_heading_deg),
    )
    return [
        {"config": job.config, "n_actions": n, "agent": job.agent, "seed": job.seed, "trial": k}
        | trial_row(result)
        for k, result in enumerate(results)
    ]


def run_rows_summary(rows: list[dict[str, str]]) -> tuple[float, float]:
    """A run's (rules max, step-weighted rules avg) from its trial rows (NaN without rules)."""
    maxima = [as_float(r["rules_max"]) for r in rows if r["rules_max"] != ""]
    weights = [(as_float(r["rules_mean"]), as_float(r["actions"])) for r in rows if r["rules_mean"]]
    total = sum(w for _, w in weights)
    mean = sum(m * w for m, w in weights) / total if total else math.nan
    return (max(maxima) if maxima else math.nan), mean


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
        ylabel="active rules (mean, 95% t-interval over seeds)",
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
    lines = ["Model size against the number of available actions (visible-goal trials)."]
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
    version=1,
    columns=("config", "n_actions", "agent", "seed", "trial", *TRIAL_COLUMNS),
    configs=tuple(f"actions-{n}" for n in range(4, len(ACTION_NAMES) + 1)),
    default_agents=("sbl",),
    allowed_agents=("sbl",),
    params=Fig5aParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
)
