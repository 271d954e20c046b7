"""Fig. 6a: the water maze with a fixed platform, the start moved every 3 trials.

CSV columns: :data:`~sbl.experiments.watermaze.COLUMNS` (one row per configuration, agent, seed
and trial).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sbl.experiments.common import Experiment, Job, Summary
from sbl.experiments.watermaze import (
    COLUMNS,
    WaterMazeParams,
    plot_actions,
    summarize_maze,
    trial_rows,
)

__all__ = ["EXPERIMENT"]


def _run(job: Job, params: WaterMazeParams) -> list[dict[str, Any]]:
    return trial_rows(job, params, "start")


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    return [plot_actions(rows, out_dir / "fig6a.png", "Fig. 6a: fixed goal, changing start")]


def _summarize(rows: list[dict[str, str]], params: WaterMazeParams) -> Summary:
    return summarize_maze(rows, params, peaks=False, what="Fixed platform, start moved every 3")


EXPERIMENT = Experiment(
    name="fig6a",
    title="Fig. 6a: water maze, fixed goal, changing start",
    version=1,
    columns=COLUMNS,
    configs=("start-moves",),
    default_agents=("sbl", "random", "qlearning", "qlearning-pose", "oracle"),
    params=WaterMazeParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
)
