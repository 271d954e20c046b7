"""Fig. 6b: the water maze with a fixed start, the platform moved every 3 trials.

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
    return trial_rows(job, params, "platform")


def _plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
    return [plot_actions(rows, out_dir / "fig6b.png", "Fig. 6b: fixed start, changing goal")]


def _summarize(rows: list[dict[str, str]], params: WaterMazeParams) -> Summary:
    return summarize_maze(rows, params, peaks=True, what="Fixed start, platform moved every 3")


EXPERIMENT = Experiment(
    name="fig6b",
    title="Fig. 6b: water maze, fixed start, changing goal",
    version=1,
    columns=COLUMNS,
    configs=("platform-moves",),
    default_agents=("sbl", "random", "qlearning", "qlearning-pose", "oracle"),
    params=WaterMazeParams(),
    run=_run,
    plot=_plot,
    summarize=_summarize,
)
