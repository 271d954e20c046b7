"""The paper's experiments (§V), each a module defining one :class:`~.spec.Experiment`.

* ``fig5a`` -- model size against the number of available actions;
* ``fig5b`` -- rules over a fixed sequence of 50 actions with constant and random sensors;
* ``table1`` -- the five fault-tolerance configurations of Table 1;
* ``fig6a`` / ``fig6b`` -- the water maze: start moved / platform moved every 3 trials;
* ``fig7`` -- the traces of fig6b's trials on the top-down view;
* ``training`` -- how much training each learner needs for the hidden platform (§V.C's claim);
* ``all`` -- every one of them and ``REPORT.md`` (:mod:`sbl.experiments.report`).
"""

from __future__ import annotations

import importlib
from typing import Final

from sbl.errors import ConfigError
from sbl.experiments.spec import Experiment

__all__ = ["EXPERIMENT_NAMES", "get_experiment"]

#: Every experiment, in the order ``all`` runs them.
EXPERIMENT_NAMES: Final[tuple[str, ...]] = (
    "fig5a",
    "fig5b",
    "table1",
    "fig6a",
    "fig6b",
    "fig7",
    "training",
)


def get_experiment(name: str) -> Experiment:
    """The experiment called ``name``.

    Raises:
        ConfigError: there is no such experiment.
    """
    if name not in EXPERIMENT_NAMES:
        known = ", ".join((*EXPERIMENT_NAMES, "all"))
        raise ConfigError(f"unknown experiment {name!r} (known: {known})")
    experiment = importlib.import_module(f"sbl.experiments.{name}").EXPERIMENT
    assert isinstance(experiment, Experiment)
    return experiment
