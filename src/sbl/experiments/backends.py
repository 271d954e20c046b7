"""Where the jobs run (:data:`BACKENDS`): this process, joblib's worker processes, or Ray tasks.

A job is a pure function of its experiment, parameters and seed (:func:`compute`), so every
backend computes the same rows, and whoever computed a stored run, its file is the same.
joblib's workers store their own results the moment they end (:func:`run_job`) and end
themselves when the command that started them is gone (:func:`watch_parent`): a killed command
leaves no workers running. Ray's tasks return their rows and the command stores them.
"""

from __future__ import annotations

import dataclasses
import os
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from sbl.errors import ConfigError
from sbl.experiments.cache import part_path, store_part
from sbl.experiments.progress import Sink, reporting
from sbl.experiments.spec import Experiment, Job, Row

__all__ = [
    "BACKENDS",
    "RAY_MISSING",
    "RaySink",
    "compute",
    "connect_ray",
    "import_ray",
    "progress_actor",
    "run_job",
    "run_on_joblib",
    "run_on_ray",
    "watch_parent",
]

#: The ways :func:`~sbl.experiments.sweep.run_experiment` can run its jobs.
BACKENDS: tuple[str, ...] = ("joblib", "ray")

#: The one line said when ``--backend ray`` is asked for without Ray installed.
RAY_MISSING = 'the ray backend needs Ray, an optional extra: pip install -e ".[ray]"'

#: Seconds between a worker's checks that the command that started it is still there.
WATCH_INTERVAL_S = 0.5

_watched: set[int] = set()
_watch_lock = threading.Lock()


def watch_parent(parent: int) -> bool:
    """In a worker process of ``parent``: end this process once ``parent`` is gone.

    Installed as the workers' initializer, so it runs before their first job. A daemon thread
    checks every :data:`WATCH_INTERVAL_S` seconds whether this process's parent is still
    ``parent`` (a process whose parent dies is handed to another one) and, when not, ends the
    process at once (``os._exit``; a store in progress leaves only a temporary file, which the
    next run removes). A worker that is no longer ``parent``'s child when it starts ends at once
    (workers are the parent's children, so the parent is gone; a killed parent may linger as a
    zombie, so its pid says nothing). Idempotent; does nothing in ``parent`` itself.

    Returns:
        Whether this process is watched (False only in ``parent`` itself).
    """
    with _watch_lock:
        if parent in _watched:
            return True
        if os.getpid() == parent:
            return False
        if os.getppid() != parent:  # the workers are the parent's children: it is gone
            os._exit(3)
        _watched.add(parent)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCH_INTERVAL_S)
        os._exit(3)

    threading.Thread(target=watch, name="sbl-parent-watch", daemon=True).start()
    return True


def compute(name: str, params: Any, job: Job, sink: Sink | None = None) -> list[Row]:
    """The rows of ``job`` of experiment ``name`` with ``params`` (a pure function).

    Runs in a worker (a process, or a Ray task on any node): the experiment is looked up by name,
    as functions pickle by reference. The job's actions so far go to ``sink``
    (:mod:`sbl.experiments.progress`); they change nothing in its rows.
    """
    from sbl.experiments import get_experiment

    with reporting(sink):
        return get_experiment(name).run(job, params)


def run_job(
    name: str,
    params: Any,
    job: Job,
    part: str,
    parent: int | None = None,
    sink: Sink | None = None,
) -> list[Row]:
    """Compute ``job`` and store its rows at ``part``.

    In a worker of ``parent``, :func:`watch_parent` is called first (a no-op where the workers'
    initializer has run it).
    """
    from sbl.experiments import get_experiment

    if parent is not None:
        watch_parent(parent)
    rows = compute(name, params, job, sink)
    store_part(dataclasses.replace(get_experiment(name), params=params), job, rows, part)
    return rows


def run_on_joblib(
    experiment: Experiment,
    todo: Sequence[Job],
    *,
    jobs: int,
    out_dir: Any,
    done: Callable[[Job, list[Row]], None],
    sinks: Callable[[int], Sink | None] = lambda index: None,
) -> None:
    """Run ``todo`` on ``jobs`` joblib worker processes (here with 1), calling ``done`` in order.

    Each job's rows are stored under ``out_dir`` by the process that computed them;
    ``sinks(index)`` is where job ``index`` of ``todo`` reports its progress (it must pickle for
    a worker: a :class:`~sbl.experiments.progress.FileSink`).
    """
    if jobs == 1:
        for index, job in enumerate(todo):
            part = str(part_path(out_dir, job))
            rows = run_job(experiment.name, experiment.params, job, part, sink=sinks(index))
            done(job, rows)
        return
    from joblib import Parallel, delayed

    parent = os.getpid()
    tasks = (
        delayed(run_job)(
            experiment.name,
            experiment.params,
            job,
            str(part_path(out_dir, job)),
            parent,
            sinks(index),
        )
        for index, job in enumerate(todo)
    )
    parallel = Parallel(
        n_jobs=min(jobs, len(todo)),
        return_as="generator",
        initializer=watch_parent,
        initargs=(parent,),
    )
    results = parallel(tasks)
    for job, rows in zip(todo, results, strict=True):
        done(job, rows)


def import_ray() -> Any:
    """The ``ray`` module.

    Raises:
        ConfigError: Ray is not installed (:data:`RAY_MISSING`).
    """
    try:
        import ray
    except ImportError:
        raise ConfigError(RAY_MISSING) from None
    return ray


def _ray_log_to(log_file: Any) -> None:
    """Send Ray's own log lines to ``log_file`` (appended), none to the terminal.

    Ray logs through the ``ray`` logger with a handler of its own on standard error (set up by
    ``ray.init``); its lines would break the progress bar, so they go to the file instead.
    """
    import logging

    logger = logging.getLogger("ray")
    for handler in list(logger.handlers):
        if isinstance(handler, logging.StreamHandler) and not isinstance(
            handler, logging.FileHandler
        ):
            logger.removeHandler(handler)
    if log_file is not None and not any(
        isinstance(h, logging.FileHandler) and h.baseFilename == str(Path(log_file).resolve())
        for h in logger.handlers
    ):
        handler = logging.FileHandler(log_file, encoding="utf-8", delay=True)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        logger.addHandler(handler)
    logger.propagate = False


def connect_ray(address: str | None, jobs: int, *, log_file: Any = None) -> Any:
    """The ``ray`` module, connected to a cluster.

    Connects to ``address`` (``"auto"``, ``"host:port"``, ``"ray://host:port"``), or with none
    starts a local Ray instance of ``jobs`` CPUs; a connection already open in this process is
    used as it is, and Ray ends what it started when the process exits. Ray's log lines go to
    ``log_file`` (None: nowhere), and the tasks' output is not sent to this terminal.

    Raises:
        ConfigError: Ray is not installed, or there is no cluster at ``address``.
    """
    import logging

    ray = import_ray()
    if ray.is_initialized():
        _ray_log_to(log_file)
        return ray
    _ray_log_to(log_file)  # before init too: what it logs while starting goes to the file
    quiet = {"logging_level": logging.WARNING, "log_to_driver": False}
    if address is None:
        ray.init(address="local", num_cpus=jobs, include_dashboard=False, **quiet)
        _ray_log_to(log_file)
        return ray
    try:
        ray.init(address=address, **quiet)
        _ray_log_to(log_file)
    except ConnectionError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"no Ray cluster at --address {address}: {first}") from None
    return ray


class RaySink:
    """A job's progress sent to a Ray actor of :func:`progress_actor` (from any node)."""

    def __init__(self, actor: Any, index: int) -> None:
        self.actor = actor
        self.index = index

    def __call__(self, done: int) -> None:
        """Send ``done``, the job's actions so far."""
        self.actor.report.remote(self.index, done)  # not waited for: progress never slows a job


class _ProgressBoard:
    """The counts of a sweep's running jobs, kept by one Ray actor for the command to read."""

    def __init__(self) -> None:
        self.counts: dict[int, int] = {}

    def report(self, index: int, done: int) -> None:
        self.counts[index] = max(done, self.counts.get(index, 0))

    def read(self) -> dict[int, int]:
        return dict(self.counts)


def progress_actor(ray: Any) -> Any:
    """A new Ray actor collecting the progress of a sweep's tasks (``report``, ``read``)."""
    return ray.remote(num_cpus=0)(_ProgressBoard).remote()


def run_on_ray(
    ray: Any,
    experiment: Experiment,
    todo: Sequence[Job],
    *,
    jobs: int,
    done: Callable[[Job, list[Row]], None],
    sinks: Callable[[int], Sink | None] = lambda index: None,
    poll: Callable[[], None] = lambda: None,
) -> None:
    """Run ``todo`` as Ray tasks, at most ``jobs`` at once, calling ``done`` as each one ends.

    Job ``index`` of ``todo`` reports its progress to ``sinks(index)`` (a :class:`RaySink`);
    ``poll`` is called at least every second while the tasks run (to read the progress).

    Tasks, not ``ray.util.joblib``: its joblib backend returns every result at the end only (no
    ``return_as="generator"``), so nothing would be stored, and no progress shown, until the whole
    sweep is over; and with one job it runs in this process instead of on the cluster.
    """
    task = ray.remote(num_cpus=1)(compute)
    waiting = iter(enumerate(todo))
    running: dict[Any, Job] = {}
    try:
        while True:
            while len(running) < jobs and (item := next(waiting, None)) is not None:
                index, job = item
                ref = task.remote(experiment.name, experiment.params, job, sinks(index))
                running[ref] = job
            if not running:
                return
            finished, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            poll()
            for ref in finished:
                done(running.pop(ref), ray.get(ref))
    finally:
        for ref in running:  # only after a failure: free the cluster from the sweep's leftovers
            ray.cancel(ref)
