"""How efficiently the SBL agent reaches goals, over many seeds, on many worlds.

Usage::

    python benchmarks/agent_quality.py [--goal visible|hidden] [--world default] [--seeds 40]
        [--first-seed 0] [--trials 3] [--model learned|perfect]
        [--set planner.search.expansions=200]
        [--agent-seed-offset 0] [--jobs 2] [--out FILE]

Runs ``sbl run``'s session (``--trials`` trials, cap ``--cap`` actions) for each seed and prints,
over trials 2..T of every seed, the median of actions / oracle actions (an unreached trial counts
the cap) and the SPL (success weighted by path length, Anderson et al. 2018: the mean over trials
of S·oracle/max(actions, oracle)), each with a 95% bootstrap interval over seeds, how many trials
were reached, and the agent's decision time per action. ``--agent-seed-offset 1000`` gives the
agent a second random stream on the same worlds and starts. ``--model perfect`` plugs the true
next scene into the same agent, so that the planner is measured apart from the learned model.
``--world`` names an arena of ``benchmarks/worlds.py``; ``all`` runs each of them. A benchmark:
it prints what it measured.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from joblib import Parallel, delayed

sys.path.insert(0, str(Path(__file__).parent))
from sbl.agent import AgentConfig, SblAgent, build_agent, preset, with_overrides
from sbl.arena import ArenaEnv
from sbl.io import atomic_write_json
from sbl.session import run_session
from worlds import WORLDS, perfect_factory, world


def agent_config(settings: list[str]) -> AgentConfig:
    """The arena preset with ``path=value`` overrides (``planner.search.expansions=200``; JSON)."""
    overrides = {}
    for item in settings:
        key, _, text = item.partition("=")
        overrides[key] = json.loads(text)
    return with_overrides(preset("arena"), overrides)


class TimedAgent:
    """An SBL agent that times its decisions (planning in ``act``, learning in ``observe``).

    It wraps the agent :func:`build_agent` built and hands every other attribute through.
    """

    def __init__(self, agent: SblAgent) -> None:
        self.agent = agent
        self.decision_seconds = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.agent, name)

    def act(self, scene: Any, info: Any) -> str:
        started = time.process_time()
        try:
            return self.agent.act(scene, info)
        finally:
            self.decision_seconds += time.process_time() - started

    def observe(self, *args: Any) -> None:
        started = time.process_time()
        try:
            self.agent.observe(*args)
        finally:
            self.decision_seconds += time.process_time() - started


def job(
    world_name: str,
    seed: int,
    goal: str,
    trials: int,
    cap: int,
    model: str,
    settings: list[str],
    agent_seed_offset: int = 0,
) -> dict[str, Any]:
    config = world(world_name)
    env = ArenaEnv(config)
    factory = perfect_factory(config) if model == "perfect" else None
    agent = TimedAgent(
        build_agent(
            env.action_names,
            seed=seed + agent_seed_offset,
            preset=agent_config(settings),
            predictor=factory,
        )
    )
    started = time.process_time()
    result = run_session(
        config=config, seed=seed, goal=goal, trials=trials, max_actions=cap, agent=agent
    )  # type: ignore[arg-type]
    seconds = time.process_time() - started
    return {
        "seed": seed,
        "trials": [
            {
                "reached": t.reached,
                "actions": t.actions,
                "oracle": t.oracle_actions,
                "dwelt": t.dwelt,
            }
            for t in result.trials
        ],
        "seconds": seconds,
        "decision_seconds": agent.decision_seconds,
        "rules": len(agent.learner.rules),
    }


def ratios(run: dict[str, Any], cap: int) -> list[float]:
    out = []
    for t in run["trials"][1:]:
        if t["oracle"]:
            out.append((t["actions"] if t["reached"] else cap) / t["oracle"])
    return out


def spls(run: dict[str, Any]) -> list[float]:
    """SPL of each later trial with a path to measure (oracle > 0)."""
    return [
        (t["oracle"] / max(t["actions"], t["oracle"]) if t["reached"] else 0.0)
        for t in run["trials"][1:]
        if t["oracle"]
    ]


def bootstrap_mean(per_seed: list[list[float]], draws: int = 2000) -> tuple[float, float, float]:
    """The mean of all values, and a 95% interval from resampling whole seeds."""
    return seed_bootstrap(per_seed, draws, statistic=statistics.fmean)


def bootstrap_median(
    runs: list[dict[str, Any]], cap: int, draws: int = 2000
) -> tuple[float, float, float]:
    return seed_bootstrap([ratios(r, cap) for r in runs], draws)


def seed_bootstrap(
    per_seed: list[list[float]],
    draws: int = 2000,
    statistic: Callable[[list[float]], float] = statistics.median,
) -> tuple[float, float, float]:
    """The statistic (median) of all values, and a 95% interval from resampling whole seeds."""
    pooled = [x for xs in per_seed for x in xs]
    rng = np.random.default_rng(12345)
    values = []
    for _ in range(draws):
        pick = rng.integers(len(per_seed), size=len(per_seed))
        sample = [x for i in pick for x in per_seed[i]]
        if sample:
            values.append(statistic(sample))
    lo, hi = np.percentile(values, [2.5, 97.5])
    return statistic(pooled), float(lo), float(hi)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goal", choices=["visible", "hidden"], default="visible")
    parser.add_argument("--world", default="default", help=f"one of {sorted(WORLDS)} or all")
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--cap", type=int, default=300)
    parser.add_argument("--model", choices=["learned", "perfect"], default="learned")
    parser.add_argument("--set", action="append", default=[], help="agent config override")
    parser.add_argument("--agent-seed-offset", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    names = sorted(WORLDS) if args.world == "all" else [args.world]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    figures: dict[str, Any] = {"args": vars(args) | {"out": str(args.out)}, "worlds": {}}
    for name in names:
        started = time.perf_counter()
        runs = Parallel(n_jobs=args.jobs)(
            delayed(job)(
                name,
                s,
                args.goal,
                args.trials,
                args.cap,
                args.model,
                args.set,
                args.agent_seed_offset,
            )
            for s in seeds
        )
        median, lo, hi = bootstrap_median(runs, args.cap)
        spl, spl_lo, spl_hi = bootstrap_mean([spls(r) for r in runs])
        on_goal = sum(1 for r in runs for t in r["trials"][1:] if not t["oracle"])
        later = [t for r in runs for t in r["trials"][1:]]
        first = [r["trials"][0] for r in runs]
        actions = sum(t["actions"] for r in runs for t in r["trials"])
        ms = 1000 * sum(r["seconds"] for r in runs) / max(1, actions)
        decide = 1000 * sum(r["decision_seconds"] for r in runs) / max(1, actions)
        figures["worlds"][name] = {
            "median_ratio": median,
            "interval": [lo, hi],
            "spl": spl,
            "spl_interval": [spl_lo, spl_hi],
            "later_starts_on_goal": on_goal,
            "later_reached": sum(t["reached"] for t in later),
            "later_trials": len(later),
            "trial1_reached": sum(t["reached"] for t in first),
            "ms_per_action": ms,
            "decision_ms_per_action": decide,
            "runs": runs,
        }
        print(
            f"{args.goal:7} {name:9} {args.model:7} seeds {seeds.start}-{seeds.stop - 1}: "
            f"trials 2-{args.trials} median actions/oracle {median:.2f} [{lo:.2f}, {hi:.2f}], "
            f"reached {sum(t['reached'] for t in later)}/{len(later)}, SPL {spl:.3f} "
            f"[{spl_lo:.3f}, {spl_hi:.3f}], {on_goal} started on the goal; trial 1 reached "
            f"{sum(t['reached'] for t in first)}/{len(first)}; per action {decide:.1f} ms deciding "
            f"(plan + learn), {ms - decide:.1f} ms in the arena and runner (CPU); "
            f"{time.perf_counter() - started:.0f} s",
            flush=True,
        )
    if args.out is not None:
        atomic_write_json(args.out, figures)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
