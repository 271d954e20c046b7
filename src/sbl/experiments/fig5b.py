"""Fig. 5b: rules over a fixed sequence of 50 actions with constant and random sensors (SBL only).

Seven configurations: no extra sensor, 1, 2, 3 constant sensors, 1, 2, 3 random sensors (the
arena's ``constant-sensors=N`` / ``random-sensors=N`` faults, active from the first step). The
robot executes the SAME sequence of ``steps`` actions in every configuration of a seed (drawn
uniformly from the four default actions with the seed's ``"actions"`` stream); the agent does not
choose them, it only learns from what they do. The arena has no platform, so nothing ends early.
One CSV row per step.

CSV columns: ``config, kind, n_sensors, agent, seed, step, action, rules, rejected, surprises``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbl.arena import ArenaEnv
from sbl.arena.config import DEFAULT_ACTIONS
from sbl.contracts import Agent
from sbl.experiments.csvio import as_float, group_by
from sbl.experiments.plots import figure, interval_note, save_figure
from sbl.experiments.progress import counting
from sbl.experiments.rows import step_row
from sbl.experiments.spec import Check, Experiment, Job, Summary
from sbl.experiments.stats import mean_ci
from sbl.experiments.tables import fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, seeds_for
from sbl.percepts import Scene
from sbl.runner import StepRecord, run_trial

__all__ = ["EXPERIMENT", "Fig5bParams", "ScriptedActions", "action_sequence", "scripted_rows"]

CONFIGS = {
    "none": "",
    "const-1": "constant-sensors=1",
    "const-2": "constant-sensors=2",
    "const-3": "constant-sensors=3",
    "random-1": "random-sensors=1",
    "random-2": "random-sensors=2",
    "random-3": "random-sensors=3",
}


@dataclass(frozen=True, slots=True)
class Fig5bParams:
    """Parameters of Fig. 5b."""

    steps: int = 50
    """Length of the fixed action sequence (the paper: 50)."""
    tolerance: float = 0.10
    """The check: final rule counts within this fraction of the run without extra sensors."""


def action_sequence(seed: int, steps: int) -> list[str]:
    """The fixed action sequence of ``seed`` (the same for every configuration)."""
    rng = np.random.default_rng(seeds_for(seed, "actions"))
    return [DEFAULT_ACTIONS[int(i)] for i in rng.integers(len(DEFAULT_ACTIONS), size=steps)]


class ScriptedActions:
    """An agent that plays a fixed script and lets ``inner`` learn from every transition."""

    def __init__(self, inner: Agent, script: Sequence[str]) -> None:
        self.inner = inner
        self.name = inner.name
        self.script = list(script)
        self.learner = getattr(inner, "learner", None)

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start ``inner``'s trial."""
        self.inner.begin_trial(scene, info, goal)

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """The script's next action, whatever the scene."""
        return self.script.pop(0)

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Let ``inner`` learn from the transition."""
        self.inner.observe(before, action, after, reward, info)

    def end_trial(self, reached: bool) -> None:
        """End ``inner``'s trial."""
        self.inner.end_trial(reached)


def _run(job: Job, params: Fig5bParams) -> list[dict[str, Any]]:
    config = arena_config(platform=None)
    env, inner = build(config, CONFIGS[job.config], job.agent, job.seed, job.agent_settings)
    agent = ScriptedActions(inner, action_sequence(job.seed, params.steps))
    kind, _, count = job.config.partition("-")
    return scripted_rows(job, env, agent, params.steps, kind=kind, n_sensors=int(count or 0))


def scripted_rows(
    job: Job, env: ArenaEnv, agent: Agent, steps: int, **columns: Any
) -> list[dict[str, Any]]:
    """One trial of ``steps`` actions of ``job``'s scripted ``agent``: a step row each.

    Args:
        job: The run (its seed seeds the arena).
        env: The arena.
        agent: The agent, acting by its script.
        steps: How many actions.
        **columns: The figure's own columns of each row (:func:`~sbl.experiments.rows.step_row`).

    Returns:
        The rows, in step order.
    """
    rows: list[dict[str, Any]] = []

    def record(step: StepRecord) -> None:
        rows.append(step_row(job, step, **columns))

    run_trial(
        env,
        agent,
        max_actions=steps,
        seed=job.seed,  # the run's seed, as sbl run resets its world
        on_step=counting(steps, record),
    )
    return rows


def _series(rows: list[dict[str, str]]) -> dict[str, dict[float, list[float]]]:
    series: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        label = row["config"] if row["agent"] == "sbl" else f"{row['agent']} {row['config']}"
        series.setdefault(label, {}).setdefault(float(row["step"]), []).append(
            as_float(row["rules"])
        )
    return series


def coincident(
    series: Mapping[str, Mapping[float, Sequence[float]]],
) -> list[tuple[list[str], Mapping[float, Sequence[float]]]]:
    """Series grouped where they are the same on every seed at every step, first label first.

    >>> coincident({"a": {1: [2.0]}, "b": {1: [3.0]}, "c": {1: [2.0]}})
    [(['a', 'c'], {1: [2.0]}), (['b'], {1: [3.0]})]
    """
    groups: list[tuple[list[str], Mapping[float, Sequence[float]]]] = []
    for label, points in series.items():
        for labels, shared in groups:
            if {x: list(v) for x, v in shared.items()} == {x: list(v) for x, v in points.items()}:
                labels.append(label)
                break
        else:
            groups.append(([label], points))
    return groups


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    # Curves that are one and the same (the constant sensors change nothing) are drawn once and
    # labelled with every name; bands are bootstrap intervals, inside the counts' own range.
    fig = figure(8.4, 4.4)
    ax = fig.subplots()
    styles = ["-", "--", "-.", ":"]
    series = _series(rows)
    for index, (labels, points) in enumerate(coincident(series)):
        xs = sorted(points)
        stats = [mean_ci(points[x]) for x in xs]
        label = labels[0] if len(labels) == 1 else " = ".join(labels) + " (identical)"
        (line,) = ax.plot(
            xs,
            [m for m, _, _ in stats],
            linestyle=styles[index % len(styles)],
            marker="o",
            markersize=2.5,
            label=label,
        )
        pairs = zip(xs, stats, strict=True)
        banded = [(x, lo, hi) for x, (_, lo, hi) in pairs if not math.isnan(lo)]
        if banded:
            ax.fill_between(
                [b[0] for b in banded],
                [b[1] for b in banded],
                [b[2] for b in banded],
                color=line.get_color(),
                alpha=0.15,
                linewidth=0,
            )
    ax.set_title("Fig. 5b: rules over a fixed action sequence, extra sensors")
    ax.set_xlabel("step (actions taken)")
    ax.set_ylabel("active rules")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.supxlabel(interval_note(series), fontsize="small", color="0.3")
    return [save_figure(fig, out_dir / "fig5b.png")]


def _finals(rows: list[dict[str, str]]) -> dict[tuple[str, str], dict[str, float]]:
    # (agent, config) -> seed -> rules at the last step
    finals: dict[tuple[str, str], dict[str, float]] = {}
    for (agent, config, seed), run in group_by(rows, "agent", "config", "seed").items():
        last = max(run, key=lambda r: int(r["step"]))
        finals.setdefault((agent, config), {})[seed] = as_float(last["rules"])
    return finals


def _summarize(rows: list[dict[str, str]], params: Fig5bParams) -> Summary:
    finals = _finals(rows)
    peaks: dict[tuple[str, str], list[float]] = {}
    for (agent, config, _seed), run in group_by(rows, "agent", "config", "seed").items():
        peaks.setdefault((agent, config), []).append(max(as_float(r["rules"]) for r in run))
    table = [
        [
            agent,
            config,
            len(seeds),
            fmt_ci(peaks[(agent, config)]),
            fmt_ci(list(seeds.values())),
        ]
        for (agent, config), seeds in finals.items()
    ]
    lines = [
        f"Active rules over the same {params.steps} actions per seed, with extra sensors. "
        "Extra sensors do not change the world: constant ones draw no random numbers and random "
        "ones draw from a generator of their own, so every run of a seed sees the same slips and "
        "noise, and only the extra sensors differ.",
        "",
        markdown_table(["agent", "sensors", "seeds", "rules max", "rules at the end"], table),
    ]
    checks: list[Check] = []
    for (agent, config), by_seed in finals.items():
        base = finals.get((agent, "none"))
        if config == "none" or base is None:
            continue
        shared = sorted(set(base) & set(by_seed))
        mean_base = sum(base[s] for s in shared) / len(shared)
        mean_here = sum(by_seed[s] for s in shared) / len(shared)
        ratio = mean_here / mean_base if mean_base else float("nan")
        same = sum(by_seed[s] == base[s] for s in shared)
        within = abs(ratio - 1.0) <= params.tolerance
        if config.startswith("const"):
            claim = f"{agent}: {config} changes nothing in the final model"
            detail = (
                f"final rules {mean_here:.1f} vs {mean_base:.1f} without ({ratio:.2f}×); "
                f"identical on {same}/{len(shared)} seeds"
            )
        else:
            claim = (
                f"{agent}: {config}'s rules are forgotten "
                f"(final count within {params.tolerance:.0%} of none)"
            )
            detail = f"final rules {mean_here:.1f} vs {mean_base:.1f} without ({ratio:.2f}×)"
        checks.append(Check(claim, within, detail))
    return Summary("\n".join(lines), tuple(checks))


EXPERIMENT = Experiment(
    name="fig5b",
    title="Fig. 5b: scalability to constant and random sensors",
    version=3,
    columns=(
        "config",
        "kind",
        "n_sensors",
        "agent",
        "seed",
        "step",
        "action",
        "rules",
        "rejected",
        "surprises",
    ),
    configs=tuple(CONFIGS),
    default_agents=("sbl",),
    allowed_agents=("sbl",),
    actions_planned=lambda params: params.steps,
    params=Fig5bParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
)
