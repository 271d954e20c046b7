"""Table 1: fault tolerance -- five configurations, rules max / avg, average actions to the goal.

Each run is ``trials`` visible-goal trials (the goal scene: the noise-free view from the platform
centre facing ``goal_heading_deg``, as the robot's current sensors would see it), the start
cycling through ``starts`` trial by trial, the platform fixed. The configurations follow the
paper's rows:

1. ``none`` -- blobs and range only;
2. ``constant`` -- plus an irrelevant constant sensor;
3. ``random`` -- plus a constant and a random sensor;
4. ``rotate-camera`` -- as 3, and the camera is rotated by 90° from trial ``fault_trial`` on;
5. ``swap-left-right`` -- as 3, and left and right are switched from trial ``fault_trial`` on.

A fault "starting in a later trial" is made by giving the agent, from that trial on, a new arena
with the fault active from its first step (the same room, the same sensors; its noise from the
run's ``"env-after-fault"`` stream); the agent is not told and keeps everything it learned.

CSV columns: ``config, agent, seed, trial, after_fault, start_x, start_y, start_heading_deg``
and the shared trial columns (:data:`~sbl.experiments.rows.TRIAL_COLUMNS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbl.arena import ArenaEnv, parse_faults
from sbl.experiments.csvio import as_bool, as_float, group_by
from sbl.experiments.plots import plot_lines
from sbl.experiments.progress import counting
from sbl.experiments.rows import TRIAL_COLUMNS, trial_row
from sbl.experiments.spec import Check, Experiment, Job, Summary
from sbl.experiments.tables import fmt, fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, pose_rad, seeds_for
from sbl.runner import run_trial

__all__ = ["CONFIGS", "EXPERIMENT", "PAPER", "Table1Params"]

BASE = "constant-sensors=1,random-sensors=1"
#: configuration -> (features, fault text, faults from the start, fault from ``fault_trial``)
CONFIGS: dict[str, tuple[str, str, str, str]] = {
    "none": ("Exist, Size, Loc., Range", "None", "", ""),
    "constant": (
        "Exist, Size, Loc., Range, Const",
        "Add irrelevant (constant) sensor",
        "constant-sensors=1",
        "",
    ),
    "random": ("Exist, Size, Loc., Range, Const, Rnd", "Add irrelevant (random) sensor", BASE, ""),
    "rotate-camera": (
        "Exist, Size, Loc., Range, Const, Rnd",
        "Rotate camera after a while",
        BASE,
        "rotate-camera=90",
    ),
    "swap-left-right": (
        "Exist, Size, Loc., Range, Const, Rnd",
        "Switch left and right actions",
        BASE,
        "swap-left-right",
    ),
}
#: The paper's Table 1: rules max, rules avg, average actions.
PAPER: dict[str, tuple[int, int, int]] = {
    "none": (420, 148, 88),
    "constant": (426, 152, 92),
    "random": (512, 155, 103),
    "rotate-camera": (600, 144, 136),
    "swap-left-right": (740, 139, 152),
}


@dataclass(frozen=True, slots=True)
class Table1Params:
    """Parameters of Table 1."""

    trials: int = 4
    """Visible-goal trials per run (2 before the fault of rows 4-5, 2 after)."""
    fault_trial: int = 2
    """The first trial (0-based) with the fault of configurations 4 and 5."""
    max_actions: int = 150
    """Action cap per trial (a trial that hits it counts as not reached, with this many actions)."""
    goal_heading_deg: float = 45.0
    """The goal view faces this way from the platform centre (45: the north-east corner, the
    nearest one, as ``sbl run`` chooses: two walls in view tell poses apart, one wall does not)."""
    platform: tuple[float, float] = (1.5, 1.5)
    """Platform (goal region) centre, metres."""
    starts: tuple[tuple[float, float, float], ...] = (
        (0.5, 0.5, 45.0),
        (1.6, 0.4, 90.0),
        (0.4, 1.6, 0.0),
    )
    """Start poses ``(x, y, heading_deg)``, used in turn."""


def _run(job: Job, params: Table1Params) -> list[dict[str, Any]]:
    _features, _text, base, later = CONFIGS[job.config]
    config = arena_config()
    env, agent = build(config, base, job.agent, job.seed, job.agent_settings)
    env_seed: int | None = job.seed  # the run's seed, as sbl run resets its world
    rows: list[dict[str, Any]] = []
    count = counting(params.max_actions)
    for k in range(params.trials):
        after_fault = bool(later) and k >= params.fault_trial
        if later and k == params.fault_trial:
            env = ArenaEnv(config, faults=parse_faults(",".join(f for f in (base, later) if f)))
            env_seed = seeds_for(job.seed, "env-after-fault")
        start = params.starts[k % len(params.starts)]
        result = run_trial(
            env,
            agent,
            max_actions=params.max_actions,
            visible=True,
            goal_heading=math.radians(params.goal_heading_deg),
            options={"start": pose_rad(start), "platform": params.platform},
            seed=env_seed,
            on_step=count,
        )
        env_seed = None
        rows.append(
            {
                "config": job.config,
                "agent": job.agent,
                "seed": job.seed,
                "trial": k,
                "after_fault": after_fault,
                "start_x": start[0],
                "start_y": start[1],
                "start_heading_deg": start[2],
            }
            | trial_row(result)
        )
    return rows


def _run_rules(rows: list[dict[str, str]]) -> tuple[float, float]:
    # A run's (rules max, step-weighted rules avg) from its trial rows (NaN without rules).
    maxima = [as_float(r["rules_max"]) for r in rows if r["rules_max"] != ""]
    weights = [(as_float(r["rules_mean"]), as_float(r["actions"])) for r in rows if r["rules_mean"]]
    total = sum(w for _, w in weights)
    mean = sum(m * w for m, w in weights) / total if total else math.nan
    return (max(maxima) if maxima else math.nan), mean


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    # Trials are numbered from 1, as the summary does; the fault's first trial is marked.
    paths = []
    for config in CONFIGS:
        series: dict[str, dict[float, list[float]]] = {}
        mine = [row for row in rows if row["config"] == config]
        for row in mine:
            series.setdefault(row["agent"], {}).setdefault(float(row["trial"]) + 1, []).append(
                as_float(row["actions"])
            )
        if not series:
            continue
        faulted = [int(row["trial"]) + 1 for row in mine if as_bool(row["after_fault"])]
        fault = CONFIGS[config][3]
        marks = [(min(faulted) - 0.5, f"{fault} from here")] if faulted else []
        paths.append(
            plot_lines(
                out_dir / f"table1-{config}.png",
                series,
                title=f"Table 1, {config}: actions per visible-goal trial",
                xlabel="trial",
                ylabel="actions to the goal",
                xticks=sorted({int(row["trial"]) + 1 for row in mine}),
                marks=marks,
                cap=Table1Params().max_actions,
            )
        )
    return paths


def _summarize(rows: list[dict[str, str]], params: Table1Params) -> Summary:
    runs = group_by(rows, "agent", "config", "seed")
    header = [
        "#",
        "features",
        "fault",
        "agent",
        "seeds",
        "rules max",
        "rules avg",
        "avg actions",
        "reached",
        "paper max/avg/actions",
    ]
    table = []
    checks: list[Check] = []
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    for number, (config, (features, text, _b, later)) in enumerate(CONFIGS.items(), start=1):
        for agent in agents:
            mine = {s: run for (a, c, s), run in runs.items() if a == agent and c == config}
            if not mine:
                continue
            per_run = [_run_rules(run) for run in mine.values()]
            actions = [sum(as_float(r["actions"]) for r in run) / len(run) for run in mine.values()]
            reached = [as_bool(r["reached"]) for run in mine.values() for r in run]
            paper = "/".join(str(v) for v in PAPER[config]) if agent == "sbl" else ""
            table.append(
                [
                    number,
                    features,
                    text,
                    agent,
                    len(mine),
                    fmt_ci([p[0] for p in per_run]),
                    fmt_ci([p[1] for p in per_run]),
                    fmt_ci(actions),
                    f"{sum(reached)}/{len(reached)}",
                    paper,
                ]
            )
            if later and agent == "sbl":
                after = [[r for r in run if as_bool(r["after_fault"])] for run in mine.values()]
                recovered = [any(as_bool(r["reached"]) for r in run) for run in after]
                first = [
                    min((int(r["trial"]) for r in run if as_bool(r["reached"])), default=-1)
                    for run in after
                ]
                waits = [f - params.fault_trial for f in first if f >= 0]
                first_actions = [as_float(run[0]["actions"]) for run in after if run]
                checks.append(
                    Check(
                        f"{agent}: after the fault of row {number} ({config}) the goal is reached "
                        "again on every seed",
                        all(recovered),
                        f"{sum(recovered)}/{len(recovered)} seeds reach it in a post-fault trial; "
                        f"first reached {fmt(sum(waits) / len(waits) if waits else math.nan)} "
                        f"trials after the fault on average; first post-fault trial took "
                        f"{fmt_ci(first_actions)} actions",
                    )
                )
    lines = [
        f"{params.trials} visible-goal trials per seed, cap {params.max_actions} actions "
        f"(a capped trial counts {params.max_actions}); faults of rows 4-5 from trial "
        f"{params.fault_trial}. Rules max: the largest active-rule count of a run; rules avg: "
        "its step-weighted mean; both mean [95% bootstrap interval] over seeds. The paper's "
        "figures (one robot, real hardware) are beside ours.",
        "",
        markdown_table(header, table),
    ]
    return Summary("\n".join(lines), tuple(checks))


EXPERIMENT = Experiment(
    name="table1",
    title="Table 1: fault tolerance",
    version=5,
    columns=(
        "config",
        "agent",
        "seed",
        "trial",
        "after_fault",
        "start_x",
        "start_y",
        "start_heading_deg",
        *TRIAL_COLUMNS,
    ),
    configs=tuple(CONFIGS),
    default_agents=("sbl", "random", "qlearning", "oracle"),
    params=Table1Params(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
    actions_planned=lambda params: params.trials * params.max_actions,
)
