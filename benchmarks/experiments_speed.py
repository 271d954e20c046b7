"""Time ``sbl experiment all`` from scratch, and say where the time goes: the budget is 10 minutes
for 10 seeds on 2 jobs.

Usage::

    python benchmarks/experiments_speed.py [--seeds 10] [--jobs 2] [--out DIR] [--agents LIST]
    python benchmarks/experiments_speed.py --breakdown DIR [--seeds 10] [--jobs 2] [--agents LIST]

Runs the command line exactly as a user would (a fresh output folder, so nothing is reused),
prints the wall time and whether it is within the budget (and the CPU time, which on a shared
machine tells what the run would take alone), then where the time went, per experiment and per
agent, and writes ``speed.json`` beside the report. ``--breakdown DIR`` prints the breakdown of a
finished run in ``DIR`` without running anything.

Where the time goes is read from the files the run leaves, so the timing changes nothing in
what is run: each job (one configuration, agent and seed) is stored by its worker the moment it
ends, and an experiment's ``summary.md`` is its last output (only the ``INCOMPLETE`` marker's
removal comes after it). An experiment's wall time runs from
the previous one's ``summary.md`` (the command's start for the first) to its own; of that, the
tail after its last job is writing its CSV and plots. Within an experiment the ``J`` workers take
the jobs in order as they come free, so job ``k`` starts at the start (``k < J``) or when the
``(k-J+1)``-th earliest of the jobs before it ended: its time is from then to its file's time.
Job times are worker-seconds: an agent's share of an experiment is its jobs' share of them.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbl.baselines import parse_agents
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.outputs import INCOMPLETE
from sbl.io import atomic_write_json

LIMIT_S = 600.0


@dataclass(frozen=True)
class JobTime:
    """One job's reconstructed time."""

    experiment: str
    config: str
    agent: str
    seed: int
    seconds: float


@dataclass(frozen=True)
class ExperimentTime:
    """One experiment's wall time, the part spent writing after its last job, and its jobs."""

    name: str
    seconds: float
    writing: float
    jobs: tuple[JobTime, ...]


def _mtime(path: Path) -> float | None:
    try:
        return path.stat().st_mtime
    except OSError:
        return None


def breakdown(
    out: Path, *, seeds: int, jobs: int, agents: list[str] | None, started: float
) -> list[ExperimentTime]:
    """Each experiment's time in the finished run in ``out`` (see the module docstring)."""
    timed: list[ExperimentTime] = []
    previous_end = started
    for name in EXPERIMENT_NAMES:
        experiment = get_experiment(name)
        chosen = experiment.select_agents(agents)
        end = _mtime(out / name / "summary.md")
        if not chosen or end is None:
            continue
        order = [
            (config, agent, seed)
            for config in experiment.configs
            for agent in chosen
            for seed in experiment.seeds_used(seeds)
        ]
        done = [
            _mtime(out / name / "runs" / config / agent / f"seed-{seed}.json")
            for config, agent, seed in order
        ]
        known = [(key, when) for key, when in zip(order, done, strict=True) if when is not None]
        ends_in_order = sorted(when for _, when in known)
        job_times = []
        for k, ((config, agent, seed), when) in enumerate(known):
            begin = previous_end if k < jobs else ends_in_order[k - jobs]
            job_times.append(JobTime(name, config, agent, seed, max(0.0, when - begin)))
        last = max((when for _, when in known), default=previous_end)
        timed.append(ExperimentTime(name, end - previous_end, end - last, tuple(job_times)))
        previous_end = end
    return timed


def print_breakdown(timed: list[ExperimentTime], total: float | None) -> dict[str, Any]:
    """Print per-experiment and per-agent tables; return them for ``speed.json``."""
    print(f"\n{'experiment':<10} {'wall s':>7} {'share':>6} {'writing s':>9}   worker-s by agent")
    wall_sum = sum(e.seconds for e in timed)
    denominator = total if total else wall_sum
    per_agent: dict[str, float] = defaultdict(float)
    agent_jobs: dict[str, int] = defaultdict(int)
    experiments: list[dict[str, Any]] = []
    for e in timed:
        by_agent: dict[str, list[float]] = defaultdict(list)
        for job in e.jobs:
            by_agent[job.agent].append(job.seconds)
        work = sum(sum(v) for v in by_agent.values()) or 1.0
        parts = ", ".join(
            f"{agent} {sum(v):.0f} ({100 * sum(v) / work:.0f}%)"
            for agent, v in sorted(by_agent.items(), key=lambda item: -sum(item[1]))
        )
        print(
            f"{e.name:<10} {e.seconds:>7.1f} {100 * e.seconds / denominator:>5.0f}% "
            f"{e.writing:>9.1f}   {parts}"
        )
        for agent, values in by_agent.items():
            per_agent[agent] += sum(values)
            agent_jobs[agent] += len(values)
        experiments.append(
            {
                "name": e.name,
                "seconds": round(e.seconds, 1),
                "writing_seconds": round(e.writing, 1),
                "agents": {
                    agent: {
                        "jobs": len(v),
                        "worker_seconds": round(sum(v), 1),
                        "mean_job_seconds": round(sum(v) / len(v), 2),
                        "max_job_seconds": round(max(v), 2),
                    }
                    for agent, v in sorted(by_agent.items())
                },
            }
        )
    if total is not None:
        report = total - wall_sum
        print(
            f"{'(rest)':<10} {report:>7.1f} {100 * report / denominator:>5.0f}%"
            "   start-up and REPORT.md"
        )
    work_total = sum(per_agent.values()) or 1.0
    print(f"\n{'agent':<16} {'jobs':>5} {'worker-s':>9} {'share':>6} {'s/job':>7}")
    for agent, seconds in sorted(per_agent.items(), key=lambda item: -item[1]):
        print(
            f"{agent:<16} {agent_jobs[agent]:>5} {seconds:>9.0f} "
            f"{100 * seconds / work_total:>5.0f}% {seconds / agent_jobs[agent]:>7.2f}"
        )
    slowest = sorted((job for e in timed for job in e.jobs), key=lambda j: -j.seconds)[:5]
    if slowest:
        print(
            "slowest jobs: "
            + "; ".join(
                f"{j.experiment}/{j.config}/{j.agent}/seed-{j.seed} {j.seconds:.1f} s"
                for j in slowest
            )
        )
    return {
        "experiments": experiments,
        "agents": {
            agent: {"jobs": agent_jobs[agent], "worker_seconds": round(seconds, 1)}
            for agent, seconds in sorted(per_agent.items())
        },
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="default: a temporary folder")
    parser.add_argument("--agents", default=None)
    parser.add_argument(
        "--breakdown", type=Path, default=None, help="only print the breakdown of a finished run"
    )
    args = parser.parse_args()
    agents = list(parse_agents(args.agents)) if args.agents else None
    if args.breakdown is not None:
        # Without the command's start time, the first experiment starts at its first job's end.
        first = min(
            (p.stat().st_mtime for p in args.breakdown.glob("*/runs/**/*.json")), default=0.0
        )
        timed = breakdown(
            args.breakdown, seeds=args.seeds, jobs=args.jobs, agents=agents, started=first
        )
        print_breakdown(timed, None)
        return 0
    out = args.out or Path(tempfile.mkdtemp(prefix="sbl-speed-"))
    if out.exists() and any(out.iterdir()):
        print(f"{out}: not empty; give a fresh folder so nothing is reused", file=sys.stderr)
        return 2
    command = [
        sys.executable,
        "-m",
        "sbl",
        "experiment",
        "all",
        "--seeds",
        str(args.seeds),
        "--jobs",
        str(args.jobs),
        "--out",
        str(out),
        "--no-progress",
    ]
    if args.agents:
        command += ["--agents", args.agents]
    started_at = time.time()
    started = time.perf_counter()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(command, check=False)
    seconds = time.perf_counter() - started
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # CPU time of the command and the worker processes it waited for: on a machine shared with
    # other work, cpu / jobs estimates the wall time the run would take alone.
    cpu = (cpu_after.ru_utime - cpu_before.ru_utime) + (cpu_after.ru_stime - cpu_before.ru_stime)
    verdict = "PASS" if done.returncode == 0 and seconds < LIMIT_S else "FAIL"
    if done.returncode != 0:
        ended = f"signal {-done.returncode}" if done.returncode < 0 else f"status {done.returncode}"
        print(f"the command ended with {ended}: the breakdown covers the finished experiments")
    print(
        f"{verdict}: {seconds:.0f} s wall (limit {LIMIT_S:.0f} s), {cpu:.0f} s CPU "
        f"(~{cpu / max(1, args.jobs):.0f} s on {args.jobs} idle cores; this machine has "
        f"{os.cpu_count()}); report in {out / 'REPORT.md'}"
    )
    incomplete = sorted(p.parent.name for p in out.glob(f"*/{INCOMPLETE}"))
    if incomplete:
        print(f"not finished (marked {INCOMPLETE}): {', '.join(incomplete)}")
    timed = breakdown(out, seeds=args.seeds, jobs=args.jobs, agents=agents, started=started_at)
    where = print_breakdown(timed, seconds)
    result = {
        "command": command[2:],
        "seconds": round(seconds, 1),
        "cpu_seconds": round(cpu, 1),
        "cores": os.cpu_count(),
        "limit_seconds": LIMIT_S,
        "exit_status": done.returncode,
        "verdict": verdict,
        "incomplete": incomplete,
        **where,
    }
    atomic_write_json(out / "speed.json", result)
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
