"""Are the baselines sound? Known-answer figures to check before comparing SBL with them.

Usage::

    python benchmarks/baselines_soundness.py [--seeds 5] [--trials 300] [--maze-seeds 10]
                                             [--jobs 1] [--out FILE]

Prints:

1. **learning** -- ``qlearning-pose`` and ``dynaq-pose`` from one fixed start (the water maze's
   first, (0.5, 0.5) facing 45°) to one fixed hidden platform ((1.5, 1.5)), ``--trials`` trials,
   cap 300, over ``--seeds`` seeds: mean actions per tenth of the run, and over its last fifth the
   mean and the median of actions / oracle actions and the share of trials within 3× the oracle.
   Target: the late mean at most 3× the oracle's (the late trials approach the oracle).
2. **the floor** -- every learning baseline against ``random`` over the water maze of
   ``results/``: fig6a and fig6b with their default parameters (9 trials, cap 300) and seeds
   ``0 … --maze-seeds - 1``, the very runs ``sbl experiment fig6a`` / ``fig6b`` make. Target: total
   actions at most random's, in each panel; with the mean difference per seed against random
   (paired: the same seed is the same layout and world) and its 95% bootstrap interval (none
   below 5 seeds: nan).
3. **why the percept learners cannot do much better** -- the percept states of ``qlearning`` and
   ``dynaq`` over a grid of poses (every 5 cm, every 15°, noise-free views): how many states there
   are, the share of the poses sharing a state with a pose on the platform that are on it, and how
   many poses more than 0.5 m from the platform share a state with one on it.

A benchmark, not a test: nothing is asserted (the targets are printed as PASS / FAIL). ``--out``
also writes every figure, per seed and trial, as JSON.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from joblib import Parallel, delayed

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.baselines import make_agent
from sbl.experiments.common import Job, build, mean_ci, pose_rad, seeds_for
from sbl.experiments.watermaze import WaterMazeParams, run_maze
from sbl.io import atomic_write_json
from sbl.runner import run_trials

CAP = 300
START = (0.5, 0.5, 45.0)
PLATFORM = (1.5, 1.5)
LEARNING = ("qlearning-pose", "dynaq-pose")
LEARNERS = ("qlearning", "qlearning-pose", "dynaq", "dynaq-pose")
LATE_RATIO_TARGET = 3.0


def learning_job(agent: str, seed: int, trials: int) -> dict[str, Any]:
    """One run of ``agent`` from the fixed start to the fixed platform."""
    started = time.perf_counter()
    config = ArenaConfig()
    env, learner = build(config, "", agent, seed)
    results = run_trials(
        env,
        learner,
        trials=trials,
        max_actions=CAP,
        seed=seeds_for(seed, "env"),
        schedule=[{"start": pose_rad(START), "platform": PLATFORM}] * trials,
        oracle=arena_oracle(config),
    )
    return {
        "agent": agent,
        "seed": seed,
        "actions": [r.actions for r in results],
        "reached": [r.reached for r in results],
        "oracle_actions": results[0].oracle_actions,
        "seconds": time.perf_counter() - started,
    }


def maze_job(agent: str, seed: int, moving: str) -> dict[str, Any]:
    """fig6a's (``moving="start"``) or fig6b's (``"platform"``) run of ``agent`` and ``seed``."""
    results = run_maze(
        Job(f"fig6{'a' if moving == 'start' else 'b'}", "", agent, seed), WaterMazeParams(), moving
    )
    return {
        "agent": agent,
        "seed": seed,
        "moving": moving,
        "actions": [r.actions for r in results],
        "reached": [r.reached for r in results],
    }


def aliasing() -> dict[str, Any]:
    """How far the percept states of ``qlearning`` / ``dynaq`` tell where the platform is."""
    config = ArenaConfig()
    env = ArenaEnv(config)
    env.reset(seed=0)
    agent = make_agent("qlearning", env.action_names, seed=0, env_config=config)
    states = agent.states  # type: ignore[attr-defined]
    px, py = PLATFORM
    radius = config.platform.radius if config.platform is not None else 0.15
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    grid = np.arange(low, high + 1e-9, 0.05)
    keys, on, far = [], [], []
    for x in grid:
        for y in grid:
            distance = math.hypot(float(x) - px, float(y) - py)
            for heading in range(0, 360, 15):
                pose = (float(x), float(y), math.radians(heading))
                keys.append(states(env.scene_at(pose), {"pose": pose}))
                on.append(distance <= radius)
                far.append(distance > 0.5)
    count = Counter(keys)
    count_on = Counter(k for k, o in zip(keys, on, strict=True) if o)
    share = [count_on[k] / count[k] for k, o in zip(keys, on, strict=True) if o]
    sharing_far = sum(1 for k, f in zip(keys, far, strict=True) if f and k in count_on)
    return {
        "poses": len(keys),
        "states": len(count),
        "platform_poses": sum(on),
        "platform_states": len(count_on),
        "share_on_platform": statistics.fmean(share),
        "platform_area_share": sum(on) / len(on),
        "far_poses": sum(far),
        "far_poses_sharing_a_platform_state": sharing_far,
    }


def _late(run: dict[str, Any], trials: int) -> list[int]:
    return list(run["actions"][-max(1, trials // 5) :])


def learning_figures(runs: Sequence[dict[str, Any]], trials: int) -> dict[str, Any]:
    figures: dict[str, Any] = {}
    for agent in LEARNING:
        mine = [r for r in runs if r["agent"] == agent]
        oracle = max(1, int(mine[0]["oracle_actions"] or 1))
        tenth = max(1, trials // 10)
        blocks = [
            statistics.fmean(a for r in mine for a in r["actions"][k : k + tenth])
            for k in range(0, trials, tenth)
        ]
        late = [a for r in mine for a in _late(r, trials)]
        figures[agent] = {
            "oracle_actions": oracle,
            "tenths": blocks,
            "late_mean_ratio": statistics.fmean(late) / oracle,
            "late_median_ratio": statistics.median(late) / oracle,
            "late_within_3x": sum(a <= 3 * oracle for a in late) / len(late),
            "late_trials": len(late),
        }
    return figures


def maze_figures(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    figures: dict[str, Any] = {}
    for moving, panel in (("start", "fig6a"), ("platform", "fig6b")):
        per_seed = {
            agent: {
                r["seed"]: sum(r["actions"])
                for r in runs
                if r["agent"] == agent and r["moving"] == moving
            }
            for agent in ("random", *LEARNERS)
        }
        totals = {agent: sum(seeds.values()) for agent, seeds in per_seed.items()}
        # Paired over seeds: the agent's total minus random's on the same seed (same layout).
        differences = {
            agent: mean_ci([float(per_seed[agent][s] - per_seed["random"][s]) for s in seeds])
            for agent, seeds in per_seed.items()
            if agent != "random"
        }
        reached = {
            agent: sum(
                sum(r["reached"]) for r in runs if r["agent"] == agent and r["moving"] == moving
            )
            for agent in ("random", *LEARNERS)
        }
        figures[panel] = {"totals": totals, "reached": reached, "differences": differences}
    return figures


def report(learning: dict[str, Any], maze: dict[str, Any], alias: dict[str, Any], args: Any) -> str:
    lines = [
        f"1. learning: fixed start {START}, fixed platform {PLATFORM}, {args.trials} trials, "
        f"cap {CAP}, {args.seeds} seeds",
    ]
    for agent, f in learning.items():
        verdict = "PASS" if f["late_mean_ratio"] <= LATE_RATIO_TARGET else "FAIL"
        lines += [
            f"  {agent}: mean actions per tenth of the run "
            + " ".join(f"{b:.0f}" for b in f["tenths"]),
            f"    last {f['late_trials'] // args.seeds} trials: mean {f['late_mean_ratio']:.2f}× "
            f"the oracle's {f['oracle_actions']} actions, median {f['late_median_ratio']:.2f}×, "
            f"{100 * f['late_within_3x']:.0f}% within 3×  "
            f"[{verdict}: mean at most {LATE_RATIO_TARGET:g}×]",
        ]
    lines += [
        "",
        f"2. the floor: total actions over the water maze of results/ (9 trials, cap {CAP}, "
        f"seeds 0-{args.maze_seeds - 1})",
    ]
    for panel, f in maze.items():
        floor = f["totals"]["random"]
        lines.append(f"  {panel}: random {floor} actions, {f['reached']['random']} trials reached")
        for agent in LEARNERS:
            mine = f["totals"][agent]
            verdict = "PASS" if mine <= floor else "FAIL"
            mean, lo, hi = f["differences"][agent]
            lines.append(
                f"    {agent:15s} {mine:6d} actions ({mine / floor:.2f}× random's), "
                f"{f['reached'][agent]} reached; per seed {mean:+.0f} [{lo:+.0f}, {hi:+.0f}] "
                f"against random  [{verdict}: at most random's]"
            )
    a = alias
    lines += [
        "",
        f"3. percept states (qlearning, dynaq) over {a['poses']} poses, 5 cm / 15° apart, "
        "noise-free views",
        f"  {a['states']} states; the platform's {a['platform_poses']} poses show "
        f"{a['platform_states']} of them",
        "  of the poses sharing a state with a pose on the platform, "
        f"{100 * a['share_on_platform']:.1f}% are on it (the platform is "
        f"{100 * a['platform_area_share']:.1f}% of the poses)",
        f"  {a['far_poses_sharing_a_platform_state']} of the {a['far_poses']} poses more than "
        "0.5 m from the platform share a state with a pose on it",
    ]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds of part 1 (default 5)")
    parser.add_argument("--trials", type=int, default=300, help="trials of part 1 (default 300)")
    parser.add_argument(
        "--maze-seeds", type=int, default=10, help="seeds of part 2, as results/ (default 10)"
    )
    parser.add_argument("--jobs", type=int, default=1, help="joblib worker processes (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="also write the figures as JSON")
    args = parser.parse_args()
    started = time.perf_counter()
    parallel = Parallel(n_jobs=args.jobs)
    learning_runs = parallel(
        delayed(learning_job)(agent, seed, args.trials)
        for agent in LEARNING
        for seed in range(args.seeds)
    )
    maze_runs = parallel(
        delayed(maze_job)(agent, seed, moving)
        for moving in ("start", "platform")
        for agent in ("random", *LEARNERS)
        for seed in range(args.maze_seeds)
    )
    learning = learning_figures(learning_runs, args.trials)
    maze = maze_figures(maze_runs)
    alias = aliasing()
    print(report(learning, maze, alias, args))
    print(f"\n{time.perf_counter() - started:.0f} s")
    if args.out is not None:
        atomic_write_json(
            args.out,
            {
                "learning": learning,
                "maze": maze,
                "aliasing": alias,
                "learning_runs": learning_runs,
                "maze_runs": maze_runs,
            },
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
