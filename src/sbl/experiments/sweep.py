"""Run one experiment over its seeds: the jobs, the stored runs, then the CSV, plots and summary.

:func:`run_experiment` checks its options and the output folder before any work
(:func:`sbl.experiments.outputs.prepare`), splits the work into one :class:`~.spec.Job` per
(configuration, agent, seed), reuses every stored run of the same key
(:mod:`sbl.experiments.cache`) and runs the missing ones ``jobs`` at a time
(:mod:`sbl.experiments.backends`), so an interrupted run resumes where it stopped. Then it writes
``DIR/NAME/NAME.csv`` (one row per configuration, agent, seed and trial or step, in job order
whatever the order results arrive in, so both backends write the same bytes), the plots drawn
from that CSV and ``summary.md``, all three staged and put in place together once the last is
written (:class:`sbl.io.Staging`: a failure, a full disk, leaves the previous ones byte for
byte). The folder holds the marker
:data:`~sbl.experiments.outputs.INCOMPLETE` from before its first file until after its last.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import os
import shutil
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from sbl.errors import ConfigError
from sbl.experiments.backends import (
    BACKENDS,
    RaySink,
    connect_ray,
    import_ray,
    progress_actor,
    run_on_joblib,
    run_on_ray,
)
from sbl.experiments.cache import load_part, part_path, store_part
from sbl.experiments.csvio import csv_rows, csv_text
from sbl.experiments.outputs import (
    is_complete,
    mark_complete,
    mark_incomplete,
    prepare,
    shown,
    sweep_temporaries,
    writing,
)
from sbl.experiments.plots import FigureFormat, figure_format, staged_plots
from sbl.experiments.progress import REPORT_INTERVAL_S, FileSink, SweepBar, read_file_sinks
from sbl.experiments.spec import Experiment, ExperimentResult, Job, Row, Summary
from sbl.experiments.stats import too_few_seeds
from sbl.io import Staging

__all__ = ["MAX_JOBS", "MAX_SEEDS", "check_counts", "run_experiment"]

#: Most seeds of one run (``--seeds``): ten thousand runs per configuration and agent is more
#: than any interval needs, and the job list stays a few megabytes.
MAX_SEEDS = 10_000

#: Most runs at once (``--jobs``): worker processes, or tasks on a Ray cluster.
MAX_JOBS = 1024


def check_counts(seeds: int, jobs: int) -> None:
    """Refuse ``--seeds`` outside ``1..MAX_SEEDS`` and ``--jobs`` outside ``1..MAX_JOBS``.

    Raises:
        ConfigError: either is out of its range (the message states the range).
    """
    if not 1 <= seeds <= MAX_SEEDS:
        raise ConfigError(f"--seeds must be at least 1 and at most {MAX_SEEDS}, got {seeds}")
    if not 1 <= jobs <= MAX_JOBS:
        raise ConfigError(f"--jobs must be at least 1 and at most {MAX_JOBS}, got {jobs}")


def run_experiment(
    experiment: Experiment,
    *,
    seeds: int,
    out: str | os.PathLike[str],
    jobs: int = 1,
    agents: Sequence[str] | None = None,
    progress: bool = True,
    params: Any = None,
    fresh: bool = False,
    backend: str = "joblib",
    address: str | None = None,
    formats: Sequence[str] = ("png",),
    dpi: int = 110,
    agent_settings: Mapping[str, Any] | None = None,
) -> ExperimentResult:
    """Run (or resume) ``experiment`` over ``seeds`` seeds and write its CSV and plots.

    Args:
        experiment: what to run.
        seeds: the number of seeds (seeds ``0 … seeds-1``), 1 to :data:`MAX_SEEDS`.
        out: the output folder; this experiment writes into ``out/NAME/``.
        jobs: runs at once, 1 to :data:`MAX_JOBS`: joblib's worker processes (1: run in this
            process), or Ray tasks.
        agents: the agents to compare (None: the experiment's defaults).
        progress: show a progress bar on standard error.
        params: parameters replacing the experiment's own (tests use tiny ones).
        fresh: recompute every job even where a stored result matches (stored results know the
            experiment's parameters and version, not the agents' code: use this after changing
            an agent).
        backend: ``"joblib"`` (local processes) or ``"ray"`` (a Ray cluster); see
            :data:`~sbl.experiments.backends.BACKENDS`. Both write the same files, and each
            reuses the other's runs.
        address: the Ray cluster to run on: ``"auto"`` (the one this machine belongs to),
            ``"host:port"`` or ``"ray://host:port"`` (Ray Client); None starts a local one.
        formats: the figures' file formats (``png``, ``pdf``, ``svg``), the first one's paths
            returned; see :mod:`sbl.experiments.plots`.
        dpi: the figures' resolution (raster formats, and images inside vector ones).
        agent_settings: settings of the SBL agent by dotted key (``{"explorer.random.rate": 0.1}``,
            :func:`sbl.agent.with_overrides` over its preset), given to every ``sbl`` job and
            part of its stored run's key (the other agents' runs are reused as they are).

    Returns:
        The :class:`~sbl.experiments.spec.ExperimentResult`.

    Raises:
        ConfigError: ``seeds`` or ``jobs`` is out of range, none of ``agents`` fits the
            experiment, the backend is unknown, ``address`` is given without Ray, a format or
            the dpi is not one figures can be written in, ``agent_settings`` without ``sbl``
            among the agents, Ray is not
            installed, ``out`` cannot be written (before any work, or on the way: a full disk),
            or a stored run of this experiment is not a valid one.
    """
    check_counts(seeds, jobs)
    look = FigureFormat(tuple(formats), dpi)
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r} (known: {', '.join(BACKENDS)})")
    if address is not None and backend != "ray":
        raise ConfigError("--address is the address of a Ray cluster: use it with --backend ray")
    if backend == "ray":
        import_ray()
    started = time.perf_counter()
    if params is not None:
        experiment = dataclasses.replace(experiment, params=params)
    chosen = experiment.select_agents(agents)
    if not chosen:
        allowed = ", ".join(experiment.allowed_agents or ())
        raise ConfigError(f"experiment {experiment.name}: measures only agents {allowed}")
    settings = tuple((agent_settings or {}).items())
    if settings and "sbl" not in chosen:
        raise ConfigError(
            f"experiment {experiment.name}: the agent settings (--set, --agent-config) are the "
            f"SBL agent's, and it runs only {', '.join(chosen)}"
        )
    out_dir = prepare(out, experiment.name, files=(f"{experiment.name}.csv", "summary.md"))
    mark_incomplete(
        out_dir,
        f"`sbl experiment {experiment.name}` is writing this folder, or it stopped before it "
        "finished: the CSV, the plots and summary.md are not all there, or not up to date. "
        "Run the command again to resume from the runs stored in runs/.",
    )
    root = out_dir.parent
    if (root / "REPORT.md").exists() and is_complete(root):
        mark_incomplete(
            root,
            f"{experiment.name} was run again after REPORT.md was written: the report may no "
            "longer match its CSV. `sbl experiment all` with the same --out brings it up to date.",
        )
    all_jobs = [
        Job(experiment.name, config, agent, seed, settings if agent == "sbl" else ())
        for config in experiment.configs
        for agent in chosen
        for seed in experiment.seeds_used(seeds)
    ]
    rows_of: dict[Job, list[Row]] = {}
    todo: list[Job] = []
    for job in all_jobs:
        stored = None if fresh else load_part(part_path(out_dir, job), experiment, job)
        if stored is None:
            todo.append(job)
        else:
            rows_of[job] = stored
    stored_any = len(todo) < len(all_jobs)
    stage: Staging | None = None
    try:
        if todo:
            _run(experiment, todo, rows_of, out_dir, jobs, progress, backend, address)
        ordered = [row for job in all_jobs for row in rows_of[job]]
        csv_path = out_dir / f"{experiment.name}.csv"
        # The CSV, the plots and the summary are staged and put in place together, once the
        # last is written: a failure (a full disk) leaves the previous ones exactly as they were.
        stage = Staging()
        text = csv_text(csv_path, ordered, experiment.columns)
        with writing("the CSV", csv_path):
            stage.write_text(csv_path, text)
        table = csv_rows(text)  # what read_csv would read back from it
        try:
            with writing("a plot", out_dir), figure_format(look), staged_plots(stage):
                plots = experiment.plot(table, out_dir)
            summary = experiment.summarize(table, experiment.params)
            if len(experiment.seeds_used(seeds)) == seeds:  # fig7 draws one seed's traces
                summary = _with_seed_note(summary, table)
        except (ValueError, TypeError) as exc:
            if not stored_any or isinstance(exc, ConfigError):
                raise
            # Stored runs are checked for their columns, not for each cell's meaning.
            raise ConfigError(
                f"{shown(csv_path)}: a value from the stored runs in {shown(out_dir / 'runs')} "
                f"cannot be read ({exc}); run with --fresh to recompute them"
            ) from None
        summary_path = out_dir / "summary.md"
        with writing("the summary", summary_path):
            stage.write_text(summary_path, summary.markdown + "\n")
        with writing("the outputs", out_dir):
            stage.commit()
        mark_complete(out_dir)
    finally:
        if stage is not None:
            stage.discard()  # what was staged and not put in place (a failure)
        # After a failure or an interruption: the temporaries of killed workers' stores.
        sweep_temporaries(out_dir)
    return ExperimentResult(
        experiment.name,
        csv_path,
        tuple(plots),
        ran=len(todo),
        reused=len(all_jobs) - len(todo),
        summary=summary,
        seconds=time.perf_counter() - started,
    )


def _with_seed_note(summary: Summary, table: Sequence[dict[str, str]]) -> Summary:
    """``summary`` and, where some agent ran on fewer seeds than an interval needs, why not."""
    seeds: dict[tuple[str, str], set[str]] = {}
    for row in table:
        seeds.setdefault((row.get("config", ""), row.get("agent", "")), set()).add(
            row.get("seed", "")
        )
    note = too_few_seeds([len(s) for s in seeds.values()])
    if not note:
        return summary
    return dataclasses.replace(summary, markdown=f"{summary.markdown}\n\n{note}")


def _planned(experiment: Experiment) -> int:
    """Actions one job of ``experiment`` plans (1 where it does not say: runs are counted)."""
    if experiment.actions_planned is None:
        return 1
    return max(1, int(experiment.actions_planned(experiment.params)))


def _run(
    experiment: Experiment,
    todo: Sequence[Job],
    rows_of: dict[Job, list[Row]],
    out_dir: Path,
    jobs: int,
    progress: bool,
    backend: str,
    address: str | None,
) -> None:
    """Compute ``todo`` on ``backend``, storing each job's rows and putting them in ``rows_of``.

    The bar counts units (actions, or runs) done of planned (:mod:`sbl.experiments.progress`):
    joblib's workers report through small files under ``runs/.progress`` that a thread of this
    process reads, Ray's tasks through an actor, a run in this process directly.
    """
    ray = connect_ray(address, jobs, log_file=out_dir / "ray.log") if backend == "ray" else None
    unit = "runs" if experiment.actions_planned is None else "actions"
    bar = SweepBar(experiment.name, [_planned(experiment)] * len(todo), enabled=progress, unit=unit)
    index_of = {job: index for index, job in enumerate(todo)}

    def done(job: Job, rows: list[Row]) -> None:
        rows_of[job] = rows
        bar.finish(index_of[job])

    try:
        if ray is not None:
            board = progress_actor(ray)

            def stored(job: Job, rows: list[Row]) -> None:
                store_part(experiment, job, rows, part_path(out_dir, job))
                done(job, rows)

            def poll() -> None:
                for index, count in ray.get(board.read.remote()).items():
                    bar.report(index, count)

            run_on_ray(
                ray,
                experiment,
                todo,
                jobs=jobs,
                done=stored,
                sinks=lambda index: RaySink(board, index) if progress else None,
                poll=poll,
            )
            return
        if jobs == 1:
            run_on_joblib(
                experiment,
                todo,
                jobs=1,
                out_dir=out_dir,
                done=done,
                sinks=lambda index: functools.partial(bar.report, index) if progress else None,
            )
            return
        folder = out_dir / "runs" / PROGRESS_FOLDER
        with _reading_files(folder, bar, enabled=progress):
            run_on_joblib(
                experiment,
                todo,
                jobs=jobs,
                out_dir=out_dir,
                done=done,
                sinks=lambda index: FileSink(str(folder / str(index))) if progress else None,
            )
    finally:
        bar.close()


#: The folder (under ``runs/``) where joblib's workers leave their jobs' progress.
PROGRESS_FOLDER = ".progress"


@contextlib.contextmanager
def _reading_files(folder: Path, bar: SweepBar, *, enabled: bool) -> Iterator[None]:
    """Read the workers' progress files in ``folder`` into ``bar`` while the block runs."""
    if not enabled:
        yield
        return
    folder.mkdir(parents=True, exist_ok=True)
    stop = threading.Event()

    def read() -> None:
        while not stop.wait(REPORT_INTERVAL_S):
            for index, count in read_file_sinks(folder).items():
                bar.report(index, count)

    reader = threading.Thread(target=read, name="sbl-progress", daemon=True)
    reader.start()
    try:
        yield
    finally:
        stop.set()
        reader.join()
        shutil.rmtree(folder, ignore_errors=True)
