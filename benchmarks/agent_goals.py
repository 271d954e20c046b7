"""How well the SBL agent reaches its goals: visible, hidden, and hidden after the platform moved.

Usage::

    python benchmarks/agent_goals.py [--seeds 10] [--jobs 2] [--out FILE]

Prints, over ``--seeds`` seeds (0, 1, …):

1. visible goal from scratch (4 trials, cap 300): seeds reaching the goal in trial 1; for trials
   2..4 the median of actions / oracle actions (an unreached trial counts the cap) and how many
   were reached;
2. hidden platform (3 trials, cap 300): actions per trial, whether trials 2 and 3 each took
   fewer actions than trial 1, and the median ratio to the oracle on trials 2-3;
3. moved platform: 6 hidden trials, the platform moved after trial 3: actions per trial, the
   agent's goal counters, and whether trials 4..6 were reached;
4. steps per second of the whole loop (agent, arena and runner), per worker process.

A benchmark, not a test: nothing is asserted. ``--out`` also writes the figures as JSON.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from joblib import Parallel, delayed

from sbl.agent import build_agent
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.io import atomic_write_json
from sbl.runner import TrialResult, run_trial
from sbl.session import DWELL, run_session

CAP = 300
PLATFORMS = ((1.5, 1.5), (0.5, 1.5))  # before and after the move (the water maze's first two)


def _trials(results: tuple[TrialResult, ...] | list[TrialResult]) -> list[dict[str, Any]]:
    return [
        {"reached": t.reached, "actions": t.actions, "oracle_actions": t.oracle_actions}
        for t in results
    ]


def _ratio(trial: dict[str, Any]) -> float | None:
    oracle = trial["oracle_actions"]
    return None if not oracle else trial["actions"] / oracle


def _median(values: list[float]) -> float | None:
    return round(statistics.median(values), 2) if values else None


def visible_job(seed: int) -> dict[str, Any]:
    started = time.perf_counter()
    result = run_session(seed=seed, goal="visible", trials=4, max_actions=CAP)
    trials = _trials(result.trials)
    return {"seed": seed, "trials": trials, "seconds": time.perf_counter() - started}


def hidden_job(seed: int) -> dict[str, Any]:
    started = time.perf_counter()
    result = run_session(seed=seed, goal="hidden", trials=3, max_actions=CAP)
    trials = _trials(result.trials)
    return {"seed": seed, "trials": trials, "seconds": time.perf_counter() - started}


def moved_job(seed: int) -> dict[str, Any]:
    """Six hidden trials from the default start; the platform moves before trial 4."""
    started = time.perf_counter()
    config = ArenaConfig()
    env = ArenaEnv(config)
    agent = build_agent(env.action_names, seed=seed, preset="arena")  # as run_session's
    oracle = arena_oracle(config)
    results = []
    for k in range(6):
        options = {"platform": PLATFORMS[1]} if k == 3 else None
        results.append(
            run_trial(
                env,
                agent,
                max_actions=CAP,
                visible=False,
                options=options,
                seed=seed if k == 0 else None,
                oracle=oracle,
                dwell=DWELL,
            )
        )
    return {
        "seed": seed,
        "trials": _trials(results),
        "platforms": [t.platform for t in results],
        "counters": asdict(agent.counters),
        "seconds": time.perf_counter() - started,
    }


def _actions(job: dict[str, Any]) -> int:
    return sum(int(t["actions"]) for t in job["trials"])


def summarise(
    visible: list[dict[str, Any]], hidden: list[dict[str, Any]], moved: list[dict[str, Any]]
) -> dict[str, Any]:
    later = [t for job in visible for t in job["trials"][1:]]
    hidden_later = [t for job in hidden for t in job["trials"][1:]]
    jobs = visible + hidden + moved
    seconds = sum(job["seconds"] for job in jobs)
    steps = sum(_actions(job) for job in jobs)
    return {
        "seeds": len(visible),
        "cap": CAP,
        "visible": {
            "trial1_reached": sum(job["trials"][0]["reached"] for job in visible),
            "later_median_ratio": _median([r for t in later if (r := _ratio(t)) is not None]),
            "later_reached": sum(t["reached"] for t in later),
            "later_trials": len(later),
            "runs": visible,
        },
        "hidden": {
            "trial2_fewer_than_trial1": sum(
                j["trials"][1]["actions"] < j["trials"][0]["actions"] for j in hidden
            ),
            "trial3_fewer_than_trial1": sum(
                j["trials"][2]["actions"] < j["trials"][0]["actions"] for j in hidden
            ),
            "later_median_ratio": _median(
                [r for t in hidden_later if (r := _ratio(t)) is not None]
            ),
            "later_reached": sum(t["reached"] for t in hidden_later),
            "later_trials": len(hidden_later),
            "runs": hidden,
        },
        "moved": {
            "after_move_reached": sum(t["reached"] for j in moved for t in j["trials"][3:]),
            "after_move_trials": sum(len(j["trials"][3:]) for j in moved),
            "runs": moved,
        },
        "speed": {
            "steps": steps,
            "seconds": round(seconds, 2),
            "steps_per_second": round(steps / seconds, 1) if seconds else None,
        },
    }


def _row(job: dict[str, Any]) -> str:
    cells = [f"{t['actions']:>3}{'' if t['reached'] else '*'}" for t in job["trials"]]
    oracle = [str(t["oracle_actions"]) for t in job["trials"]]
    return f"  seed {job['seed']:>2}: actions {' '.join(cells)}   (oracle {' '.join(oracle)})"


def report(figures: dict[str, Any]) -> str:
    v, h, m, s = figures["visible"], figures["hidden"], figures["moved"], figures["speed"]
    n = figures["seeds"]
    lines = [
        f"agent goals over {n} seeds, cap {figures['cap']} actions a trial "
        "(* = not reached, counted at the cap)",
        "",
        "1. visible goal from scratch, 4 trials",
        *(_row(job) for job in v["runs"]),
        f"  trial 1 reached: {v['trial1_reached']}/{n} seeds",
        f"  trials 2-4: median actions/oracle {v['later_median_ratio']}, "
        f"reached {v['later_reached']}/{v['later_trials']}",
        "",
        "2. hidden platform, 3 trials",
        *(_row(job) for job in h["runs"]),
        f"  trial 2 fewer actions than trial 1: {h['trial2_fewer_than_trial1']}/{n} seeds; "
        f"trial 3 fewer than trial 1: {h['trial3_fewer_than_trial1']}/{n} seeds",
        f"  trials 2-3: median actions/oracle {h['later_median_ratio']}, "
        f"reached {h['later_reached']}/{h['later_trials']}",
        "",
        f"3. moved platform, 6 hidden trials: platform {PLATFORMS[0]} then {PLATFORMS[1]} "
        "from trial 4",
    ]
    for job in m["runs"]:
        c = job["counters"]
        after = "".join("y" if t["reached"] else "n" for t in job["trials"][3:])
        lines.append(
            f"{_row(job)}   trials 4-6 reached {after}; goal signals {c['goal_signals']}, "
            f"failures {c['goal_failures']}, moves noticed {c['goal_moves_noticed']}, "
            f"planned {c['planned']}/{c['actions']}"
        )
    lines += [
        f"  trials 4-6 reached: {m['after_move_reached']}/{m['after_move_trials']}",
        "",
        f"4. speed: {s['steps']} steps in {s['seconds']} s of worker time: "
        f"{s['steps_per_second']} steps/s per process",
    ]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    parser.add_argument("--jobs", type=int, default=2, help="joblib worker processes (default 2)")
    parser.add_argument("--out", type=Path, default=None, help="also write the figures as JSON")
    args = parser.parse_args()
    seeds = range(args.seeds)
    started = time.perf_counter()
    tasks = [(kind, seed) for kind in ("visible", "hidden", "moved") for seed in seeds]
    jobs = {"visible": visible_job, "hidden": hidden_job, "moved": moved_job}
    done = Parallel(n_jobs=args.jobs)(delayed(jobs[kind])(seed) for kind, seed in tasks)
    by_kind: dict[str, list[dict[str, Any]]] = {kind: [] for kind in jobs}
    for (kind, _), result in zip(tasks, done, strict=True):
        by_kind[kind].append(result)
    figures = summarise(by_kind["visible"], by_kind["hidden"], by_kind["moved"])
    figures["wall_seconds"] = round(time.perf_counter() - started, 2)
    figures["jobs"] = args.jobs
    print(report(figures))
    print(f"   wall time {figures['wall_seconds']} s on {args.jobs} jobs")
    if args.out is not None:
        print(f"figures: {atomic_write_json(args.out, figures)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
