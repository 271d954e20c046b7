"""What every experiment shares: jobs over seeds (joblib or Ray), stored results, CSV, stats, plots.

An experiment is an :class:`Experiment`: a name, its configurations, the agents it accepts, a
frozen parameter dataclass, and four functions -- ``run(job, params) -> rows`` (pure: it builds its
own environment and agent from the job's seed), ``plot(rows, out_dir) -> paths`` (drawn from the
CSV's rows, never from memory), and ``summarize(rows, params) -> Summary`` (the report section and
its pass/fail checks).

:func:`run_experiment` splits the work into one :class:`Job` per (configuration, agent, seed),
runs the missing ones ``jobs`` at a time, and stores each job's rows atomically in
``DIR/NAME/runs/CONFIG/AGENT/seed-N.json`` with the job's key (experiment, version, configuration,
agent, seed, parameters). A re-run skips every job whose file is there with the same key, so an
interrupted run resumes where it stopped. Then it writes ``DIR/NAME/NAME.csv`` (one row per
configuration, agent, seed and trial or step) and the plots from that CSV.

Two backends run the jobs (:data:`BACKENDS`): ``joblib``, local worker processes, and ``ray``, the
tasks of a Ray cluster (a local one started on the fly, or an existing one at an address). A job is
a pure function of its experiment, parameters and seed, its stored file is the same whoever
computed it, and the CSV is put in job order whatever the order results arrive in: so both
backends write the same bytes, and either resumes the other's runs.

Intervals are 95% Student-t intervals of the mean over seeds (:func:`mean_ci`): each seed is one
independent run, so the seeds are the sample.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sbl.arena import ArenaConfig, ArenaEnv, parse_faults
from sbl.baselines import make_agent
from sbl.contracts import Agent as AgentProtocol
from sbl.errors import ConfigError
from sbl.io import atomic_write_json, atomic_write_text
from sbl.runner import StepRecord, TrialResult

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
    "plot_lines",
    "pose_rad",
    "read_csv",
    "run_experiment",
    "seeds_for",
    "step_row",
    "trial_row",
    "write_csv",
]

Row = dict[str, Any]


@dataclass(frozen=True, slots=True)
class Job:
    """One unit of work: one configuration, one agent, one seed."""

    experiment: str
    config: str
    agent: str
    seed: int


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
    seeds_used: Callable[[int], tuple[int, ...]] = field(default=lambda seeds: tuple(range(seeds)))
    """The seeds run for ``--seeds K`` (fig7 draws one seed only)."""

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


def _key(experiment: Experiment, job: Job) -> dict[str, Any]:
    return {
        "experiment": experiment.name,
        "version": experiment.version,
        "config": job.config,
        "agent": job.agent,
        "seed": job.seed,
        "params": asdict(experiment.params),
    }


def _part_path(out_dir: Path, job: Job) -> Path:
    return out_dir / "runs" / job.config / job.agent / f"seed-{job.seed}.json"


def _load_part(path: Path, key: Mapping[str, Any]) -> list[Row] | None:
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    # JSON turns tuples into lists: compare through a JSON round trip of the key.
    if not isinstance(stored, dict) or stored.get("key") != json.loads(json.dumps(key)):
        return None
    rows = stored.get("rows")
    return rows if isinstance(rows, list) else None


def _store(experiment: Experiment, job: Job, rows: list[Row], part: str | Path) -> None:
    atomic_write_json(part, {"key": _key(experiment, job), "rows": rows}, indent=None)


def _compute(name: str, params: Any, job: Job) -> list[Row]:
    # Runs in a worker (a process, or a Ray task on any node): look the experiment up by name
    # (functions pickle by reference). A pure function of its arguments.
    from sbl.experiments import get_experiment

    return get_experiment(name).run(job, params)


def _run_job(name: str, params: Any, job: Job, part: str) -> list[Row]:
    # A joblib worker stores its own result as soon as it is done.
    from sbl.experiments import get_experiment

    rows = _compute(name, params, job)
    _store(dataclasses.replace(get_experiment(name), params=params), job, rows, part)
    return rows


#: The ways :func:`run_experiment` can run its jobs.
BACKENDS: tuple[str, ...] = ("joblib", "ray")

#: The one line said when ``--backend ray`` is asked for without Ray installed.
RAY_MISSING = 'the ray backend needs Ray, an optional extra: pip install -e ".[ray]"'


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ConfigError(RAY_MISSING) from None
    return ray


def _connect_ray(address: str | None, jobs: int) -> Any:
    """The ``ray`` module, connected to a cluster.

    Connects to ``address`` (``"auto"``, ``"host:port"``, ``"ray://host:port"``), or with none
    starts a local Ray instance of ``jobs`` CPUs; a connection already open in this process is
    used as it is, and Ray ends what it started when the process exits.
    """
    import logging

    ray = _import_ray()
    if ray.is_initialized():
        return ray
    if address is None:
        ray.init(
            address="local", num_cpus=jobs, include_dashboard=False, logging_level=logging.WARNING
        )
        return ray
    try:
        ray.init(address=address, logging_level=logging.WARNING)
    except ConnectionError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"no Ray cluster at --address {address}: {first}") from None
    return ray


def _run_on_ray(
    ray: Any,
    experiment: Experiment,
    todo: Sequence[Job],
    *,
    jobs: int,
    done: Callable[[Job, list[Row]], None],
) -> None:
    """Run ``todo`` as Ray tasks, at most ``jobs`` at once, calling ``done`` as each one ends.

    Tasks, not ``ray.util.joblib``: its joblib backend returns every result at the end only (no
    ``return_as="generator"``), so nothing would be stored, and no progress shown, until the whole
    sweep is over; and with one job it runs in this process instead of on the cluster.
    """
    task = ray.remote(num_cpus=1)(_compute)
    waiting = iter(todo)
    running: dict[Any, Job] = {}
    try:
        while True:
            while len(running) < jobs and (job := next(waiting, None)) is not None:
                running[task.remote(experiment.name, experiment.params, job)] = job
            if not running:
                return
            finished, _ = ray.wait(list(running), num_returns=1)
            for ref in finished:
                done(running.pop(ref), ray.get(ref))
    finally:
        for ref in running:  # only after a failure: free the cluster from the sweep's leftovers
            ray.cancel(ref)


def run_experiment(
    experiment: Experiment,
    *,
    seeds: int,
    out: Path,
    jobs: int = 1,
    agents: Sequence[str] | None = None,
    progress: bool = True,
    params: Any = None,
    fresh: bool = False,
    backend: str = "joblib",
    address: str | None = None,
) -> ExperimentResult:
    """Run (or resume) ``experiment`` over ``seeds`` seeds and write its CSV and plots.

    Args:
        experiment: what to run.
        seeds: the number of seeds (seeds ``0 … seeds-1``).
        out: the output folder; this experiment writes into ``out/NAME/``.
        jobs: runs at once: joblib's worker processes (1: run in this process), or Ray tasks.
        agents: the agents to compare (None: the experiment's defaults).
        progress: show a progress bar on standard error.
        params: parameters replacing the experiment's own (tests use tiny ones).
        fresh: recompute every job even where a stored result matches (stored results know the
            experiment's parameters and version, not the agents' code: use this after changing
            an agent).
        backend: ``"joblib"`` (local processes) or ``"ray"`` (a Ray cluster); see
            :data:`BACKENDS`. Both write the same files, and each reuses the other's runs.
        address: the Ray cluster to run on: ``"auto"`` (the one this machine belongs to),
            ``"host:port"`` or ``"ray://host:port"`` (Ray Client); None starts a local one.

    Returns:
        The :class:`ExperimentResult`.

    Raises:
        ConfigError: ``seeds`` or ``jobs`` is below 1, none of ``agents`` fits the experiment,
            the backend is unknown, ``address`` is given without Ray, or Ray is not installed.
    """
    if seeds < 1:
        raise ConfigError(f"--seeds must be at least 1, got {seeds}")
    if jobs < 1:
        raise ConfigError(f"--jobs must be at least 1, got {jobs}")
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r} (known: {', '.join(BACKENDS)})")
    if address is not None and backend != "ray":
        raise ConfigError("--address is the address of a Ray cluster: use it with --backend ray")
    if backend == "ray":
        _import_ray()
    started = time.perf_counter()
    if params is not None:
        experiment = dataclasses.replace(experiment, params=params)
    chosen = experiment.select_agents(agents)
    if not chosen:
        allowed = ", ".join(experiment.allowed_agents or ())
        raise ConfigError(f"experiment {experiment.name}: measures only agents {allowed}")
    out_dir = Path(out) / experiment.name
    all_jobs = [
        Job(experiment.name, config, agent, seed)
        for config in experiment.configs
        for agent in chosen
        for seed in experiment.seeds_used(seeds)
    ]
    rows_of: dict[Job, list[Row]] = {}
    todo: list[Job] = []
    for job in all_jobs:
        stored = None if fresh else _load_part(_part_path(out_dir, job), _key(experiment, job))
        if stored is None:
            todo.append(job)
        else:
            rows_of[job] = stored
    if todo:
        from joblib import Parallel, delayed
        from tqdm import tqdm

        ray = _connect_ray(address, jobs) if backend == "ray" else None

        bar = tqdm(
            total=len(todo),
            desc=experiment.name,
            unit="run",
            file=sys.stderr,
            disable=not progress,
        )
        with bar:
            if ray is not None:

                def done(job: Job, rows: list[Row]) -> None:
                    _store(experiment, job, rows, _part_path(out_dir, job))
                    rows_of[job] = rows
                    bar.update()

                _run_on_ray(ray, experiment, todo, jobs=jobs, done=done)
            elif jobs == 1:
                for job in todo:
                    part = str(_part_path(out_dir, job))
                    rows_of[job] = _run_job(experiment.name, experiment.params, job, part)
                    bar.update()
            else:
                tasks = (
                    delayed(_run_job)(
                        experiment.name, experiment.params, job, str(_part_path(out_dir, job))
                    )
                    for job in todo
                )
                results = Parallel(n_jobs=jobs, return_as="generator")(tasks)
                for job, rows in zip(todo, results, strict=True):
                    rows_of[job] = rows
                    bar.update()
    ordered = [row for job in all_jobs for row in rows_of[job]]
    csv_path = write_csv(out_dir / f"{experiment.name}.csv", ordered, experiment.columns)
    table = read_csv(csv_path)
    plots = experiment.plot(table, out_dir)
    summary = experiment.summarize(table, experiment.params)
    atomic_write_text(out_dir / "summary.md", summary.markdown + "\n")
    return ExperimentResult(
        experiment.name,
        csv_path,
        tuple(plots),
        ran=len(todo),
        reused=len(all_jobs) - len(todo),
        summary=summary,
        seconds=time.perf_counter() - started,
    )


def trial_row(result: TrialResult) -> Row:
    """The per-trial columns every trial-based experiment shares.

    ``rules_max`` / ``rules_mean`` / ``rules_end`` are the active rule count's maximum, mean and
    last value over the trial's steps (empty for agents without rules), ``steps`` the number of
    steps they were taken over (so run-level means can be weighted).
    """
    rules = result.rules
    return {
        "reached": result.reached,
        "actions": result.actions,
        "oracle_actions": result.oracle_actions,
        "rules_max": max(rules) if rules else None,
        "rules_mean": sum(rules) / len(rules) if rules else None,
        "rules_end": rules[-1] if rules else None,
        "rejected_end": result.rejected[-1] if result.rejected else None,
        "surprises_end": result.surprises[-1] if result.surprises else None,
    }


def step_row(job: Job, step: StepRecord, **columns: Any) -> Row:
    """One CSV row of a step-based experiment: the job's keys, ``columns``, the step's counts."""
    return {
        "config": job.config,
        **columns,
        "agent": job.agent,
        "seed": job.seed,
        "step": step.index,
        "action": step.action,
        "rules": step.rules,
        "rejected": step.rejected,
        "surprises": step.surprises,
    }


TRIAL_COLUMNS: tuple[str, ...] = (
    "reached",
    "actions",
    "oracle_actions",
    "rules_max",
    "rules_mean",
    "rules_end",
    "rejected_end",
    "surprises_end",
)


# -- worlds and agents ---------------------------------------------------------------------


def seeds_for(seed: int, purpose: str) -> int:
    """An independent seed for one purpose (``"env"``, ``"agent"``, ``"actions"``…) of a run.

    Every run draws its environment, agent and scripted actions from separate streams derived
    from the run's seed, so changing one part never shifts another's random numbers.

    >>> seeds_for(0, "env") == seeds_for(0, "env") != seeds_for(0, "agent")
    True
    """
    import zlib

    import numpy as np

    sequence = np.random.SeedSequence([seed, zlib.crc32(purpose.encode("utf-8"))])
    return int(sequence.generate_state(1)[0])


def arena_config(**changes: Any) -> ArenaConfig:
    """The experiments' arena: the defaults of :class:`ArenaConfig` with ``changes`` applied."""
    import dataclasses

    return dataclasses.replace(ArenaConfig(), **changes)


def pose_rad(pose_deg: Sequence[float]) -> tuple[float, float, float]:
    """``(x, y, heading_deg)`` -> ``(x, y, heading_rad)`` as the environment takes it."""
    x, y, heading = pose_deg
    return (float(x), float(y), math.radians(float(heading)))


def build(
    config: ArenaConfig, faults: str, agent: str, seed: int
) -> tuple[ArenaEnv, AgentProtocol]:
    """A fresh environment with ``faults`` and a fresh ``agent`` for run ``seed``."""
    env = ArenaEnv(config, faults=parse_faults(faults))
    return env, make_agent(
        agent, env.action_names, seed=seeds_for(seed, "agent"), env_config=config
    )


# -- CSV -------------------------------------------------------------------------------------


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def write_csv(path: Path, rows: Iterable[Mapping[str, Any]], columns: Sequence[str]) -> Path:
    """Write ``rows`` with exactly ``columns`` (missing values empty; booleans ``true``/``false``).

    Raises:
        ConfigError: a row has a column that is not listed.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        extra = set(row) - set(columns)
        if extra:
            raise ConfigError(f"{path.name}: row has unlisted columns {sorted(extra)}")
        writer.writerow([_cell(row.get(column)) for column in columns])
    return atomic_write_text(path, buffer.getvalue())


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV written by :func:`write_csv`, as strings."""
    with Path(path).open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def as_float(text: str) -> float:
    """A CSV cell as a number (an empty cell is NaN)."""
    return float(text) if text != "" else math.nan


def as_bool(text: str) -> bool:
    """A CSV cell written from a boolean."""
    return text == "true"


def group_by(
    rows: Iterable[dict[str, str]], *columns: str
) -> dict[tuple[str, ...], list[dict[str, str]]]:
    """Rows grouped by the values of ``columns``, groups in first-seen order."""
    groups: dict[tuple[str, ...], list[dict[str, str]]] = {}
    for row in rows:
        groups.setdefault(tuple(row[c] for c in columns), []).append(row)
    return groups


# -- statistics ------------------------------------------------------------------------------


def mean_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and a Student-t confidence interval of the mean; NaNs are dropped.

    >>> mean_ci([1.0, 2.0, 3.0])  # doctest: +ELLIPSIS
    (2.0, -0.484..., 4.484...)
    >>> mean_ci([5.0])
    (5.0, 5.0, 5.0)
    """
    clean = [v for v in values if not math.isnan(v)]
    if not clean:
        return math.nan, math.nan, math.nan
    n = len(clean)
    mean = sum(clean) / n
    if n < 2:
        return mean, mean, mean
    from scipy import stats

    sd = math.sqrt(sum((v - mean) ** 2 for v in clean) / (n - 1))
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * sd / math.sqrt(n)
    return mean, mean - half, mean + half


# -- plots and tables ------------------------------------------------------------------------


def plot_lines(
    path: Path,
    series: Mapping[str, Mapping[float, Sequence[float]]],
    *,
    title: str,
    xlabel: str,
    ylabel: str,
    paper: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    xticks: Sequence[float] | None = None,
) -> Path:
    """Draw one line per series (mean over seeds at each x, shaded 95% t-interval) to a PNG.

    Args:
        path: where the PNG goes.
        series: label -> x -> the values over seeds.
        title: the plot's title.
        xlabel: the x axis' label.
        ylabel: the y axis' label.
        paper: optional reference points (label -> [(x, y)]), drawn as markers.
        xticks: optional x ticks.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for label, points in series.items():
        xs = sorted(points)
        stats = [mean_ci(points[x]) for x in xs]
        (line,) = ax.plot(xs, [s[0] for s in stats], marker="o", markersize=3, label=label)
        ax.fill_between(
            xs, [s[1] for s in stats], [s[2] for s in stats], color=line.get_color(), alpha=0.2
        )
    for label, marks in (paper or {}).items():
        ax.plot([m[0] for m in marks], [m[1] for m in marks], "k*", label=label)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if xticks is not None:
        ax.set_xticks(list(xticks))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    from sbl.io import atomic_write_bytes

    return atomic_write_bytes(path, buffer.getvalue())


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub markdown table.

    >>> print(markdown_table(["a", "b"], [[1, 2.5]]))
    | a | b |
    | --- | --- |
    | 1 | 2.5 |
    """
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines.extend("| " + " | ".join(str(cell) for cell in row) + " |" for row in rows)
    return "\n".join(lines)


def fmt(value: float, digits: int = 1) -> str:
    """A number for a table (``-`` for NaN).

    >>> fmt(2.345), fmt(float("nan"))
    ('2.3', '-')
    """
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


def fmt_ci(values: Sequence[float], digits: int = 1) -> str:
    """``mean [lo, hi]`` over seeds.

    >>> fmt_ci([1.0, 2.0, 3.0])
    '2.0 [-0.5, 4.5]'
    """
    mean, lo, hi = mean_ci(values)
    if math.isnan(mean):
        return "-"
    if lo == hi:
        return fmt(mean, digits)
    return f"{fmt(mean, digits)} [{fmt(lo, digits)}, {fmt(hi, digits)}]"
