"""Fig. 7: the robot's traces in fig6b's trials, on the top-down view (one panel per trial).

The run is fig6b's run of the first seed (the same job, so the same trajectory: runs are
deterministic for a seed). One CSV row per pose: the start of each trial (``step`` 0), then one
per action.

CSV columns: ``config, agent, seed, trial, step, x, y, heading_deg, platform_x, platform_y,
reached``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from sbl.experiments.csvio import as_bool, as_float, group_by
from sbl.experiments.plots import figure, save_figure
from sbl.experiments.spec import Experiment, Job, Summary
from sbl.experiments.tables import markdown_table
from sbl.experiments.watermaze import WaterMazeParams, run_maze
from sbl.experiments.worlds import arena_config

__all__ = ["EXPERIMENT"]

COLUMNS = (
    "config",
    "agent",
    "seed",
    "trial",
    "step",
    "x",
    "y",
    "heading_deg",
    "platform_x",
    "platform_y",
    "reached",
)


def _run(job: Job, params: WaterMazeParams) -> list[dict[str, Any]]:
    rows = []
    for k, result in enumerate(run_maze(job, params, "platform")):
        px, py = result.platform if result.platform is not None else (None, None)
        for step, (x, y, heading) in enumerate(result.poses):
            rows.append(
                {
                    "config": job.config,
                    "agent": job.agent,
                    "seed": job.seed,
                    "trial": k,
                    "step": step,
                    "x": x,
                    "y": y,
                    "heading_deg": math.degrees(heading),
                    "platform_x": px,
                    "platform_y": py,
                    "reached": result.reached,
                }
            )
    return rows


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    from sbl.arena.topdown import draw_arena

    config = arena_config()
    radius = config.platform_radius
    paths = []
    for (agent,), agent_rows in group_by(rows, "agent").items():
        trials = group_by(agent_rows, "trial")
        columns = 3
        lines = math.ceil(len(trials) / columns)
        fig = figure(3.0 * columns, 3.0 * lines)
        axes = fig.subplots(lines, columns, squeeze=False)
        for ax in axes.flat:
            ax.axis("off")
        for index, ((trial,), poses) in enumerate(trials.items()):
            ax = axes.flat[index]
            ax.axis("on")
            trace = [(as_float(p["x"]), as_float(p["y"])) for p in poses]
            platform = (as_float(poses[0]["platform_x"]), as_float(poses[0]["platform_y"]), radius)
            draw_arena(ax, config, [trace], [platform])
            reached = "reached" if as_bool(poses[0]["reached"]) else "not reached"
            ax.set_title(f"trial {int(trial) + 1}: {len(poses) - 1} actions, {reached}", fontsize=8)
        fig.suptitle(
            f"Fig. 7: {agent}'s traces, platform moved every 3 trials (seed {rows[0]['seed']})"
        )
        paths.append(save_figure(fig, out_dir / f"fig7-{agent}.png"))
    return paths


def _summarize(rows: list[dict[str, str]], params: WaterMazeParams) -> Summary:
    table = []
    for (agent, trial), poses in group_by(rows, "agent", "trial").items():
        table.append([agent, int(trial) + 1, len(poses) - 1, poses[0]["reached"]])
    lines = [
        "The traces of fig6b's first seed, one panel per trial (start: circle, end: cross, "
        "platform: dashed).",
        "",
        markdown_table(["agent", "trial", "actions", "reached"], table),
    ]
    return Summary("\n".join(lines))


EXPERIMENT = Experiment(
    name="fig7",
    title="Fig. 7: traces on the top-down view",
    version=2,
    columns=COLUMNS,
    configs=("platform-moves",),
    default_agents=("sbl",),
    params=WaterMazeParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
    actions_planned=lambda params: params.trials * params.max_actions,
    seeds_used=lambda seeds: (0,),
)
