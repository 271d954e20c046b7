"""What an experiment is: its definition, its units of work, its checks and where its outputs went.

An experiment is an :class:`Experiment`: a name, its configurations, the agents it accepts, a
frozen parameter dataclass, and three functions -- ``run(job, params) -> rows`` (pure: it builds
its own environment and agent from the job's seed), ``plot(rows, out_dir) -> paths`` (drawn from
the CSV's rows, never from memory), and ``summarize(rows, params) -> Summary`` (the report
section and its pass/fail checks). :func:`sbl.experiments.sweep.run_experiment` runs one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Check", "Experiment", "ExperimentResult", "Job", "Row", "Summary"]

#: One CSV row as an experiment's ``run`` returns it: column -> value.
Row = dict[str, Any]


@dataclass(frozen=True, slots=True)
class Job:
    """One unit of work: one configuration, one agent, one seed."""

    experiment: str
    config: str
    agent: str
    seed: int
    agent_settings: tuple[tuple[str, Any], ...] = ()
    """Settings of the SBL agent by dotted key (``sbl experiment --set``); () for the others."""


@dataclass(frozen=True, slots=True)
class Check:
    """A measured claim: what it says, whether it held, and the numbers behind it."""

    claim: str
    passed: bool | None
    """True / False, or None when the run could not measure it (stated as NOT MEASURED)."""
    detail: str

    @property
    def verdict(self) -> str:
        """``PASS``, ``FAIL`` or ``NOT MEASURED``."""
        return "NOT MEASURED" if self.passed is None else "PASS" if self.passed else "FAIL"

    def line(self) -> str:
        """One markdown list item: ``- **PASS** claim: numbers``."""
        return f"- **{self.verdict}** {self.claim}: {self.detail}"


@dataclass(frozen=True, slots=True)
class Summary:
    """The report's section of one experiment."""

    markdown: str
    checks: tuple[Check, ...] = ()


def _every_seed(seeds: int) -> tuple[int, ...]:
    return tuple(range(seeds))


@dataclass(frozen=True)
class Experiment:
    """The definition of one experiment (see the module docstring)."""

    name: str
    title: str
    version: int
    """Bump when the meaning of results changes: stored results of older versions are re-run."""
    columns: tuple[str, ...]
    configs: tuple[str, ...]
    default_agents: tuple[str, ...]
    params: Any
    """A frozen dataclass of the experiment's parameters (part of every job's key)."""
    run: Callable[[Job, Any], list[Row]]
    plot: Callable[[list[dict[str, str]], Path], list[Path]]
    summarize: Callable[[list[dict[str, str]], Any], Summary]
    allowed_agents: tuple[str, ...] | None = None
    """Agents this experiment can measure (None: every agent)."""
    seeds_used: Callable[[int], tuple[int, ...]] = field(default=_every_seed)
    """The seeds run for ``--seeds K`` (fig7 draws one seed only)."""
    actions_planned: Callable[[Any], int] | None = None
    """Actions one job plans, from the parameters (its trials times their cap): the progress
    bar's unit (:mod:`sbl.experiments.progress`). None: the bar counts runs."""

    def select_agents(self, agents: Sequence[str] | None) -> tuple[str, ...]:
        """The agents to run: the given ones this experiment can measure, or its defaults."""
        if agents is None:
            return self.default_agents
        if self.allowed_agents is None:
            return tuple(agents)
        return tuple(a for a in agents if a in self.allowed_agents)


@dataclass(frozen=True, slots=True)
class ExperimentResult:
    """Where one experiment's outputs went."""

    name: str
    csv: Path
    plots: tuple[Path, ...]
    ran: int
    reused: int
    summary: Summary
    seconds: float = 0.0
    """Wall time of this call (running, writing, plotting)."""
