"""Every name the experiments share, re-exported from the module that owns it.

Kept so that ``from sbl.experiments.common import …`` goes on working (benchmarks and older
code use it); new code imports from the owners:

* :mod:`~sbl.experiments.spec` -- :class:`Experiment`, :class:`Job`, :class:`Check`,
  :class:`Summary`, :class:`ExperimentResult`;
* :mod:`~sbl.experiments.sweep` -- :func:`run_experiment` (jobs, resume, CSV, plots, marker);
* :mod:`~sbl.experiments.backends` -- :data:`BACKENDS` and :data:`RAY_MISSING`;
* :mod:`~sbl.experiments.cache` -- the stored runs;
* :mod:`~sbl.experiments.outputs` -- the output folder: checks, completion marker, temporaries;
* :mod:`~sbl.experiments.rows` -- :data:`TRIAL_COLUMNS`, :func:`trial_row`, :func:`step_row`;
* :mod:`~sbl.experiments.worlds` -- :func:`arena_config`, :func:`build`, :func:`pose_rad`,
  :func:`seeds_for`;
* :mod:`~sbl.experiments.csvio` -- :func:`write_csv`, :func:`read_csv`, :func:`as_float`,
  :func:`as_bool`, :func:`group_by`;
* :mod:`~sbl.experiments.stats` -- :func:`mean_ci`, :func:`median`;
* :mod:`~sbl.experiments.plots` -- :func:`plot_lines`;
* :mod:`~sbl.experiments.tables` -- :func:`markdown_table`, :func:`fmt`, :func:`fmt_ci`.
"""

from __future__ import annotations

from sbl.experiments.backends import BACKENDS, RAY_MISSING
from sbl.experiments.csvio import as_bool, as_float, group_by, read_csv, write_csv
from sbl.experiments.plots import plot_lines
from sbl.experiments.rows import TRIAL_COLUMNS, step_row, trial_row
from sbl.experiments.spec import Check, Experiment, ExperimentResult, Job, Summary
from sbl.experiments.stats import mean_ci, median
from sbl.experiments.sweep import run_experiment
from sbl.experiments.tables import fmt, fmt_ci, markdown_table
from sbl.experiments.worlds import arena_config, build, pose_rad, seeds_for

__all__ = [
    "BACKENDS",
    "RAY_MISSING",
    "TRIAL_COLUMNS",
    "Check",
    "Experiment",
    "ExperimentResult",
    "Job",
    "Summary",
    "arena_config",
    "as_bool",
    "as_float",
    "build",
    "fmt",
    "fmt_ci",
    "group_by",
    "markdown_table",
    "mean_ci",
    "median",
    "plot_lines",
    "pose_rad",
    "read_csv",
    "run_experiment",
    "seeds_for",
    "step_row",
    "trial_row",
    "write_csv",
]
