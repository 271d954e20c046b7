"""Fig. 6a: the water maze with a fixed platform, the start moved every 3 trials.

CSV columns: :data:`~sbl.experiments.watermaze.COLUMNS` (one row per configuration, agent, seed
and trial).
"""

from sbl.experiments.watermaze import maze_experiment

__all__ = ["EXPERIMENT"]

EXPERIMENT = maze_experiment(
    "fig6a",
    "Fig. 6a: water maze, fixed goal, changing start",
    moving="start",
    plot_title="Fig. 6a: fixed goal, changing start",
    what="Fixed platform, start moved every 3",
    peaks=False,
)
