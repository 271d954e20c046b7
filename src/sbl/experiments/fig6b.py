"""Fig. 6b: the water maze with a fixed start, the platform moved every 3 trials.

CSV columns: :data:`~sbl.experiments.watermaze.COLUMNS` (one row per configuration, agent, seed
and trial).
"""

from sbl.experiments.watermaze import maze_experiment

__all__ = ["EXPERIMENT"]

EXPERIMENT = maze_experiment(
    "fig6b",
    "Fig. 6b: water maze, fixed start, changing goal",
    moving="platform",
    plot_title="Fig. 6b: fixed start, changing goal",
    what="Fixed start, platform moved every 3",
    peaks=True,
)
