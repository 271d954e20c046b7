"""The SBL agent on MiniGrid, against a random walk: does the idea travel beyond the arena?

Usage::

    python benchmarks/minigrid_transfer.py [--seeds 10] [--trials 8] [--jobs 2] [--out FILE]
        [--envs MiniGrid-Empty-8x8-v0,...] [--set explorer.kind="sweep"]

For each environment (``MiniGrid-Empty-6x6-v0``, ``-8x8-v0`` and ``-16x16-v0``: a fixed start
and goal; ``MiniGrid-FourRooms-v0``: start, goal and doors drawn anew each episode;
``MiniGrid-Empty-Random-6x6-v0``: a random start each episode) and each seed 0, 1, …, one agent
runs ``--trials`` episodes in a row through :class:`sbl.adapters.SceneAdapter` (the 7×7 grid
codes as a palette found by looking, scaled ×7; ``direction`` as a sensor; the actions ``left``,
``right``, ``forward``), keeping what it learned. The goal is hidden: MiniGrid's reward (> 0 on
the goal square) is the only goal signal, so trial 1 is exploration and the later trials show
what was learned. MiniGrid ends an episode after its own step limit (144 on 6×6, 256 on 8×8, 100
on FourRooms; 16×16's 1,024 is cut at 500 here): an unreached trial counts the actions it spent.

Prints per environment and agent: trials reached, the median actions of trial 1 and of trials
2.. (all trials, unreached ones included), the median over reached later trials, how many later
trials were reached, and their mean actions, with the ratio of their total to the random walk's.
The shortest path of the fixed 6×6 task is 7 actions. ``random`` picks uniformly among the same
actions.

A benchmark, not a test: nothing is asserted. ``--out`` writes every trial as JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
from joblib import Parallel, delayed

from sbl.adapters import SceneAdapter, make_env
from sbl.agent import AgentConfig, build_agent, preset, with_overrides
from sbl.baselines import make_agent
from sbl.contracts import Agent
from sbl.io import atomic_write_json
from sbl.runner import run_trial

ENVS = (
    "MiniGrid-Empty-6x6-v0",
    "MiniGrid-Empty-8x8-v0",
    "MiniGrid-Empty-16x16-v0",
    "MiniGrid-FourRooms-v0",
    "MiniGrid-Empty-Random-6x6-v0",
)
AGENTS = ("sbl", "random")
ACTIONS = ("left", "right", "forward")
CAP = 500  # above MiniGrid's own 144-step episodes: the environment's limit rules


def job(
    env_id: str, agent_name: str, seed: int, trials: int, settings: tuple[str, ...] = ()
) -> dict[str, Any]:
    started = time.perf_counter()
    env: gym.Env[Any, Any] = SceneAdapter(make_env(env_id), actions=ACTIONS)
    names = env.get_wrapper_attr("action_names")
    agent: Agent = (
        build_agent(names, seed=seed, preset=_config(settings))
        if agent_name == "sbl"
        else make_agent(agent_name, names, seed=seed, env_config=None)
    )
    results = [
        run_trial(env, agent, max_actions=CAP, seed=seed if k == 0 else None) for k in range(trials)
    ]
    env.close()
    return {
        "env": env_id,
        "agent": agent_name,
        "seed": seed,
        "trials": [{"reached": r.reached, "actions": r.actions} for r in results],
        "seconds": round(time.perf_counter() - started, 2),
    }


def _config(settings: tuple[str, ...]) -> AgentConfig:
    """The general preset with ``path=value`` overrides (values in JSON)."""
    overrides = {}
    for item in settings:
        key, _, text = item.partition("=")
        overrides[key] = json.loads(text)
    return with_overrides(preset("general"), overrides)


def _median(values: list[int]) -> float | None:
    return round(float(statistics.median(values)), 1) if values else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--trials", type=int, default=8)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--envs", default=",".join(ENVS), help="MiniGrid ids, comma-separated")
    parser.add_argument("--set", action="append", default=[], help="agent config override")
    args = parser.parse_args()
    envs = args.envs.split(",")
    runs = Parallel(n_jobs=args.jobs)(
        delayed(job)(env_id, agent, seed, args.trials, tuple(args.set))
        for env_id in envs
        for agent in AGENTS
        for seed in range(args.seeds)
    )
    print(f"{args.seeds} seeds × {args.trials} trials; actions {', '.join(ACTIONS)}")
    for env_id in envs:
        print(f"\n{env_id}")
        print(
            "  agent   reached   trial 1 median   trials 2.. median   reached later median"
            "   later reached   later mean (x random's)"
        )
        random_later = [
            t["actions"]
            for r in runs
            if r["env"] == env_id and r["agent"] == "random"
            for t in r["trials"][1:]
        ]
        for agent in AGENTS:
            mine = [r for r in runs if r["env"] == env_id and r["agent"] == agent]
            trials = [t for r in mine for t in r["trials"]]
            first = [r["trials"][0]["actions"] for r in mine]
            later = [t for r in mine for t in r["trials"][1:]]
            reached = sum(t["reached"] for t in trials)
            print(
                f"  {agent:<7} {reached:>3}/{len(trials):<5} {_median(first)!s:>14}   "
                f"{_median([t['actions'] for t in later])!s:>17}   "
                f"{_median([t['actions'] for t in later if t['reached']])!s:>20}"
                f"   {sum(t['reached'] for t in later):>5}/{len(later):<7}"
                f"{statistics.mean(t['actions'] for t in later):>10.1f}"
                f" ({sum(t['actions'] for t in later) / max(1, sum(random_later)):.2f}x)"
            )
    if args.out is not None:
        atomic_write_json(args.out, {"seeds": args.seeds, "trials": args.trials, "runs": runs})


if __name__ == "__main__":
    main()
