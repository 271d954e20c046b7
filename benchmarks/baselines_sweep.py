"""The Q-learning baselines' values, chosen by a small sweep on seeds the report does not use.

Usage::

    python benchmarks/baselines_sweep.py [--seeds 100-104] [--trials 30] [--jobs 1] [--out FILE]
                                         [--cache FILE] [--grid first|traces] [--only POINT ...]

``qlearning`` (percepts) and ``qlearning-pose`` (the true pose) each run the training experiment
(``sbl experiment training``: the hidden platform fixed at (1.5, 1.5), the start moved every trial,
300 actions a trial at most) with every combination of

* the learning rate ``alpha``: 0.1 and 0.5 (the value before this sweep);
* the exploration schedule (ε at the first step → ε after the decay, over that many steps):
  ``flat 0.3`` (throughout: ``qlearning``'s before this sweep), ``flat 0.5``, ``0.3→0.05/2000``
  (``qlearning-pose``'s before this sweep) and ``1.0→0.1/3000`` (uniformly random at first);
* the start of every Q-value ``q_init``: 0 (only the step cost's optimism) and 0.5 (an optimistic
  start: an untried action looks worth half the platform's reward);

on ``--seeds`` (100-104 by default: the report uses 0 … N-1, so the values are not chosen on the
seeds they are judged on), the same starts and world per seed as ``random``'s run. For each it
prints the total actions over the trials as a multiple of random's (summed over seeds), on how
many seeds it took fewer actions than random, and how many trials it reached. The values picked
for each agent are, of those that beat random on most seeds, the ones with the fewest actions in
all (where none does, those that beat it on the most seeds). This first stage's grid is one-step
Q-learning (no traces).

A second stage reruns a few points on more seeds: ``--seeds 100-109 --only
"qlearning/0.1/flat 0.5/0" ...`` (``AGENT/ALPHA/SCHEDULE/Q_INIT[/TRACES]``; ``flat 0.7`` is a
schedule of the second stage only). A third, ``--grid traces`` (seeds 100-107), tries Q(λ)'s
eligibility traces (``watkins 0.9``: Watkins's Q(λ) at λ 0.9; ``naive 0.9``: traces never cut)
at α 0.1 with ε 0.5 throughout or 0.3→0.05/2000 and ``q_init`` 0 or 0.5 (:data:`TRACE_GRID`);
its picks are what :data:`sbl.baselines.qlearning.QLEARNING` and ``QLEARNING_POSE`` hold, and a
fourth reruns them, and the values before, on seeds
100-115. ``--cache FILE`` keeps every finished run and reuses it; ``docs/experiments.md`` has
every command and figure.

The discount stays each agent's (0.95 on percepts, 0.9 on the pose: the module's docstring
says why), and so do the state discretisations. A benchmark, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

from joblib import Parallel, delayed

from sbl.arena.oracle import arena_oracle
from sbl.baselines import make_agent, percept_states, pose_states
from sbl.baselines.qlearning import QLEARNING, QLEARNING_POSE, QLearningAgent, QLearningConfig
from sbl.contracts import Agent
from sbl.experiments.training import TrainingParams, starts
from sbl.experiments.worlds import arena_config, build
from sbl.io import atomic_write_json
from sbl.runner import run_trials

ALPHAS = (0.1, 0.5)
#: name -> (epsilon_start, epsilon_end, epsilon_decay_steps)
SCHEDULES = {
    "flat 0.3": (0.3, 0.3, 2000),
    "flat 0.5": (0.5, 0.5, 2000),
    "flat 0.7": (0.7, 0.7, 2000),
    "0.3→0.05/2000": (0.3, 0.05, 2000),
    "1.0→0.1/3000": (1.0, 0.1, 3000),
}
#: Schedules tried only in the second stage (``--only``), not in the grid.
SECOND_STAGE = ("flat 0.7",)
Q_INITS = (0.0, 0.5)
#: name -> (trace_decay, cut_traces): one-step Q-learning, Watkins's Q(λ), "naive" Q(λ)
TRACES = {"none": (0.0, True), "watkins 0.9": (0.9, True), "naive 0.9": (0.9, False)}
#: The third stage's grid (``--grid traces``): eligibility traces, with the stage-one values
#: they are tried with.
TRACE_GRID = {
    "alpha": (0.1,),
    "schedule": ("flat 0.5", "0.3→0.05/2000"),
    "q_init": (0.0, 0.5),
    "traces": ("watkins 0.9", "naive 0.9"),
}
#: Each agent's values outside the sweep: its discount (and, for both, the default bins).
BASES = {"qlearning": QLearningConfig(gamma=0.95), "qlearning-pose": QLearningConfig(gamma=0.9)}


Point = tuple[str, float, str, float, str]


def candidates(grid: str = "first") -> list[Point]:
    """Every (agent, alpha, schedule, q_init, traces) of a grid: ``first`` or ``traces``."""
    if grid == "traces":
        g = TRACE_GRID
        return [
            (agent, *values)  # type: ignore[misc]
            for agent in BASES
            for values in itertools.product(g["alpha"], g["schedule"], g["q_init"], g["traces"])
        ]
    return [
        (agent, alpha, schedule, q_init, "none")
        for agent in BASES
        for alpha, schedule, q_init in itertools.product(ALPHAS, SCHEDULES, Q_INITS)
        if schedule not in SECOND_STAGE
    ]


def config_of(
    agent: str, alpha: float, schedule: str, q_init: float, traces: str = "none"
) -> QLearningConfig:
    """The agent's :class:`QLearningConfig` for one point of the sweep."""
    start, end, steps = SCHEDULES[schedule]
    trace_decay, cut = TRACES[traces]
    return dataclasses.replace(
        BASES[agent],
        alpha=alpha,
        epsilon_start=start,
        epsilon_end=end,
        epsilon_decay_steps=steps,
        q_init=q_init,
        trace_decay=trace_decay,
        cut_traces=cut,
    )


def _key(point: Point) -> tuple[Any, ...]:
    # The cache's key of a point: without its traces when it has none (the keys before them).
    return point[:4] if point[4] == "none" else point


def _agent(agent: str, config: QLearningConfig | None, seed: int, env: Any) -> Agent:
    env_config = env.config
    if config is None:  # the random walk, as the experiment builds it
        return make_agent(agent, env.action_names, seed=seed, env_config=env_config)
    states = (percept_states if agent == "qlearning" else pose_states)(config, env_config)
    return QLearningAgent(env.action_names, seed=seed, states=states, config=config, name=agent)


def run(agent: str, config: QLearningConfig | None, seed: int, trials: int) -> list[int | bool]:
    """The training experiment's run of ``agent`` (``config``) on ``seed``: [actions, reached]."""
    params = TrainingParams(trials=trials)
    env_config = arena_config()
    env, _ = build(env_config, "", "random", seed)
    learner = _agent(agent, config, seed, env)
    poses = starts(seed, params, float(env_config.arena.size))
    results = run_trials(
        env,
        learner,
        trials=params.trials,
        max_actions=params.max_actions,
        seed=seed,
        schedule=[{"start": pose, "platform": params.platform} for pose in poses],
        oracle=arena_oracle(env_config),
    )
    return [sum(r.actions for r in results), sum(r.reached for r in results)]


def _cached(path: str | None, trials: int) -> dict[tuple[Any, ...], list[int | bool]]:
    """The runs a ``--cache`` file holds for ``trials`` trials, by key."""
    if path is None or not os.path.exists(path):
        return {}
    found = {}
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            item = json.loads(line)
            if item["trials"] == trials:
                found[tuple(item["key"])] = item["value"]
    return found


def _point(text: str) -> Point:
    """A point from ``AGENT/ALPHA/SCHEDULE/Q_INIT[/TRACES]`` (a schedule may hold a slash)."""
    agent, alpha, rest = text.split("/", 2)
    traces = "none"
    head, _, last = rest.rpartition("/")
    if last in TRACES:
        rest, traces = head, last
    schedule, q_init = rest.rsplit("/", 1)
    assert agent in BASES and schedule in SCHEDULES, text
    return (agent, float(alpha), schedule, float(q_init), traces)


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def summarize(
    points: Sequence[Point],
    totals: dict[tuple[Any, ...], list[int | bool]],
    seeds: Sequence[int],
) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]]]:
    """One row per point of the sweep, and each agent's pick."""
    floor = {seed: int(totals[("random", seed)][0]) for seed in seeds}
    walked = sum(floor.values())
    rows = []
    for point in points:
        mine = {seed: totals[(*_key(point), seed)] for seed in seeds}
        spent = sum(int(v[0]) for v in mine.values())
        rows.append(
            {
                "agent": point[0],
                "alpha": point[1],
                "schedule": point[2],
                "q_init": point[3],
                "traces": point[4],
                "ratio": spent / walked,
                "seeds_beating_random": sum(int(mine[s][0]) < floor[s] for s in seeds),
                "reached": sum(int(v[1]) for v in mine.values()),
                "per_seed": {s: int(mine[s][0]) for s in seeds},
            }
        )
    picks = {}
    for agent in BASES:
        mine = [r for r in rows if r["agent"] == agent]
        if not mine:
            continue
        # Of the values that beat random on most seeds, the fewest actions in all; where none
        # does, the values that beat it on the most seeds.
        most = [r for r in mine if 2 * r["seeds_beating_random"] > len(seeds)]
        picks[agent] = (
            min(most, key=lambda r: r["ratio"])
            if most
            else min(mine, key=lambda r: (-r["seeds_beating_random"], r["ratio"]))
        )
    return rows, picks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="100-104", help="seeds LO-HI (default 100-104)")
    parser.add_argument("--trials", type=int, default=30, help="trials a run (default 30)")
    parser.add_argument("--jobs", type=int, default=1, help="joblib worker processes (default 1)")
    parser.add_argument("--out", default=None, help="also write every figure as JSON")
    parser.add_argument(
        "--cache", default=None, help="a JSON-lines file of finished runs: kept, and reused"
    )
    parser.add_argument(
        "--only",
        action="append",
        default=None,
        help="run only this point, AGENT/ALPHA/SCHEDULE/Q_INIT[/TRACES] (may be repeated)",
    )
    parser.add_argument(
        "--grid",
        choices=("first", "traces"),
        default="first",
        help="the grid run without --only: the first stage's, or the traces' (third stage)",
    )
    args = parser.parse_args()
    seeds = _seeds(args.seeds)
    started = time.perf_counter()
    points = candidates(args.grid)
    if args.only:
        points = [_point(text) for text in args.only]
    keys: list[tuple[Any, ...]] = [("random", seed) for seed in seeds]
    keys += [(*_key(point), seed) for point in points for seed in seeds]
    totals = _cached(args.cache, args.trials)
    todo = [key for key in keys if key not in totals]
    for chunk in range(0, len(todo), 10):  # ten runs at a time, each batch kept as it ends
        batch = todo[chunk : chunk + 10]
        values = Parallel(n_jobs=args.jobs)(
            delayed(run)(
                key[0], None if key[0] == "random" else config_of(*key[:-1]), key[-1], args.trials
            )
            for key in batch
        )
        totals.update(zip(batch, values, strict=True))
        if args.cache is not None:
            with open(args.cache, "a", encoding="utf-8") as handle:
                for key, value in zip(batch, values, strict=True):
                    handle.write(json.dumps({"trials": args.trials, "key": key, "value": value}))
                    handle.write("\n")
        done = sum(key in totals for key in keys)
        print(f"{done} runs of {len(keys)}", file=sys.stderr, flush=True)
    rows, picks = summarize(points, totals, seeds)
    walked = sum(int(totals[("random", s)][0]) for s in seeds)
    reached = sum(int(totals[("random", s)][1]) for s in seeds)
    print(
        f"training experiment, {args.trials} trials, seeds {seeds[0]}-{seeds[-1]}: random "
        f"{walked} actions, {reached}/{args.trials * len(seeds)} reached"
    )
    print(
        f"{'agent':15s} {'alpha':>5s} {'schedule':>14s} {'q_init':>6s} {'traces':>11s}  "
        "×random  beats  reached"
    )
    for r in rows:
        print(
            f"{r['agent']:15s} {r['alpha']:5g} {r['schedule']:>14s} {r['q_init']:6g} "
            f"{r['traces']:>11s}  {r['ratio']:6.2f}×  {r['seeds_beating_random']}/{len(seeds)}  "
            f"{r['reached']:5d}"
        )
    for agent, pick in picks.items():
        current = QLEARNING if agent == "qlearning" else QLEARNING_POSE
        print(
            f"pick {agent}: alpha {pick['alpha']:g}, {pick['schedule']}, q_init "
            f"{pick['q_init']:g}, traces {pick['traces']}: {pick['ratio']:.2f}× random's "
            "actions, beats it on "
            f"{pick['seeds_beating_random']}/{len(seeds)} seeds (now: alpha {current.alpha:g}, "
            f"ε {current.epsilon_start:g}→{current.epsilon_end:g}/{current.epsilon_decay_steps}, "
            f"q_init {current.q_init:g}, λ {current.trace_decay:g}"
            f"{'' if current.cut_traces else ' naive'})"
        )
    print(f"{time.perf_counter() - started:.0f} s")
    if args.out is not None:
        atomic_write_json(args.out, {"seeds": seeds, "trials": args.trials, "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
