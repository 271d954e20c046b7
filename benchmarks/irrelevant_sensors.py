"""Irrelevant sensors cost nothing: forgotten in the model, free in time (issue 24).

Usage::

    python benchmarks/irrelevant_sensors.py [--seeds 10] [--worlds default,colours]
        [--steps 1300] [--warmup 300] [--part speed,predict,forget,accuracy]

Three measurements, each on every seed of every world, printed as a table with its target:

* **speed**: one random walk in the arena per seed (random actions, ``--steps`` of them) is
  learned three times, as it is, with 100 extra random sensors (uniform [0, 1], their own
  generator) and with 100 constant sensors (0.5). The CPU time of ``Learner.observe`` on the
  steps after the first ``--warmup`` is summed over seeds: steps a second side by side, and the
  ratios to the walk without extra sensors (targets: random at most 3x, constant at most 1.3x).
  The three runs of a seed follow each other, so a loaded machine slows all three alike.
* **predict**: after learning the walk with 0, 10 and 100 random sensors, the planner's
  prediction of the next scene for one action (``CompiledModel(learner).predict``, one compiled
  model for all calls as a plan uses it) is timed on every scene of the walk's last part, each
  action: microseconds a call, and the rules the model has.
* **forget**: the fig5b protocol (the SBL agent learning from a fixed random action sequence in
  the arena, extra sensors from the arena's own faults) with 1, 2, 3 random sensors after 50 and
  300 actions, and 10 random sensors after 300: mean final rules over seeds against the run
  without (targets: within 10% after 50, 5% after 300, 20% for 10 sensors after 300).
* **accuracy**: the model learned from the walk (``--steps`` actions) with 0, 3 and 10 random
  sensors predicts, without learning further, a held-out walk of 1,000 actions (another seed's
  walk, its own random readings): the share of the matching rules' predictions that come true,
  pooled over seeds, and how many predictions a step the model made (issue 31: no lower than
  before forgetting what feature relevance rules out).

Prints what it measured and PASS/FAIL beside each target; exits 0 either way.

Where the time goes (``cProfile`` of ``Learner.observe`` on seed 0's walk, steps 300-1,300, with
100 random sensors; cumulative shares of the profiled time, which the profiler itself inflates):
before issue 31 (5db5815) 4.24 s against 1.04 s without the sensors, surprise analysis
(``Learner._surprise``) 42.6 % of it and the candidate causes it weighs
(``analysis.difference_candidates``) 27.3 %; after it 2.99 s against 0.95 s, surprise analysis
29.4 % and its candidates 22.1 %: a sensor judged irrelevant takes its rules with it, so fewer
rules are surprised by it. What is left grows with the sensors because every step still reads
them: finding what changed (``analysis.observed_changes``, 14.0 %) and each sensor's range
(``Learner._note_ranges``, 10.1 %).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.experiments import fig5b
from sbl.experiments.worlds import seeds_for
from sbl.learner import Learner
from sbl.percepts import Scene, Sensor
from sbl.planner.compiled import CompiledModel
from sbl.runner import StepRecord, run_trial
from worlds import Walk, random_walk, world


def arena_walk(config: ArenaConfig, steps: int, seed: int) -> Walk:
    """A seeded random walk of ``steps`` actions; the last scene has no action."""
    return random_walk(ArenaEnv(config), steps, seed, np.random.default_rng([seed, 24]))


def with_sensors(walk: Walk, count: int, kind: str, seed: int) -> Walk:
    """The walk with ``count`` extra ``kind`` ("random" or "constant") sensors in every scene.

    Consecutive entries share the scene object, as the runner passes them to an agent.
    """
    if count == 0:
        return walk
    rng = np.random.default_rng([seed, 2424])
    out: Walk = []
    for scene, action in walk:
        if kind == "random":
            extra = {f"rand{k + 1}": Sensor(float(v)) for k, v in enumerate(rng.random(count))}
        else:
            extra = {f"const{k + 1}": Sensor(0.5) for k in range(count)}
        out.append((Scene({**scene, **extra}), action))
    return out


def learn_timed(walk: Walk, warmup: int) -> tuple[Learner, float, int]:
    """Learn the walk; CPU seconds and steps of ``observe`` after the first ``warmup``."""
    learner = Learner()
    seconds, timed = 0.0, 0
    clock = time.process_time
    for index in range(len(walk) - 1):
        before, action = walk[index]
        after = walk[index + 1][0]
        if action is None:
            continue
        if index < warmup:
            learner.observe(before, action, after)
            continue
        start = clock()
        learner.observe(before, action, after)
        seconds += clock() - start
        timed += 1
    return learner, seconds, timed


def speed(worlds: Sequence[str], seeds: int, steps: int, warmup: int) -> list[dict[str, Any]]:
    """Steps a second after ``warmup`` without, with 100 random and 100 constant sensors."""
    variants = (("none", 0, "random"), ("random-100", 100, "random"), ("const-100", 100, "const"))
    rows = []
    for name in worlds:
        config = world(name)
        totals = {label: [0.0, 0] for label, _, _ in variants}
        rules: dict[str, list[int]] = {label: [] for label, _, _ in variants}
        for seed in range(seeds):
            walk = arena_walk(config, steps, seed)
            for label, count, kind in variants:
                learner, seconds, timed = learn_timed(with_sensors(walk, count, kind, seed), warmup)
                totals[label][0] += seconds
                totals[label][1] += timed
                rules[label].append(len(learner.rules))
        rate = {label: t[1] / t[0] for label, t in totals.items()}
        row = {
            "world": name,
            **{f"{label} steps/s": round(rate[label]) for label in rate},
            "random-100 slowdown": rate["none"] / rate["random-100"],
            "const-100 slowdown": rate["none"] / rate["const-100"],
            **{f"{label} rules": statistics.mean(r) for label, r in rules.items()},
        }
        rows.append(row)
        print(
            f"speed {name}: steps/s after {warmup} (sum of {seeds} seeds) "
            f"none {row['none steps/s']}, random-100 {row['random-100 steps/s']}, "
            f"const-100 {row['const-100 steps/s']}; "
            f"slowdown random {row['random-100 slowdown']:.2f}x "
            f"({_verdict(row['random-100 slowdown'] <= 3.0)} <= 3x), "
            f"constant {row['const-100 slowdown']:.2f}x "
            f"({_verdict(row['const-100 slowdown'] <= 1.3)} <= 1.3x); mean rules at the end "
            f"{row['none rules']:.1f} / {row['random-100 rules']:.1f} / "
            f"{row['const-100 rules']:.1f}",
            flush=True,
        )
    return rows


def predict_cost(
    worlds: Sequence[str], seeds: int, steps: int, counts: Sequence[int] = (0, 10, 100)
) -> list[dict[str, Any]]:
    """Microseconds a prediction after learning the walk with ``counts`` random sensors."""
    rows = []
    for name in worlds:
        config = world(name)
        spent = {count: [0.0, 0] for count in counts}
        rules: dict[int, list[int]] = {count: [] for count in counts}
        for seed in range(seeds):
            walk = arena_walk(config, steps, seed)
            for count in counts:
                noisy = with_sensors(walk, count, "random", seed)
                learner, _, _ = learn_timed(noisy, len(noisy))
                rules[count].append(len(learner.rules))
                model = CompiledModel(learner)
                scenes = [scene for scene, _ in noisy[-200:]]
                actions = learner.actions
                for scene in scenes[:5]:  # the compiled model weighs rules on first use
                    for action in actions:
                        model.predict(scene, action)
                start = time.process_time()
                for scene in scenes:
                    for action in actions:
                        model.predict(scene, action)
                spent[count][0] += time.process_time() - start
                spent[count][1] += len(scenes) * len(actions)
        row: dict[str, Any] = {"world": name}
        for count in counts:
            row[f"{count} us/call"] = spent[count][0] / spent[count][1] * 1e6
            row[f"{count} rules"] = statistics.mean(rules[count])
        rows.append(row)
        shown = ", ".join(
            f"{count} sensors {row[f'{count} us/call']:.0f} us ({row[f'{count} rules']:.0f} rules)"
            for count in counts
        )
        print(f"predict {name}: one prediction, mean over {seeds} seeds: {shown}", flush=True)
    return rows


def prediction_share(
    worlds: Sequence[str],
    seeds: int,
    steps: int,
    held_out: int = 1000,
    counts: Sequence[int] = (0, 3, 10),
) -> list[dict[str, Any]]:
    """The share of the rules' predictions that hold on a held-out walk, the model frozen."""
    rows = []
    for name in worlds:
        config = world(name)
        held = {count: [0, 0, 0] for count in counts}  # true, made, steps
        per_seed: dict[int, list[float]] = {count: [] for count in counts}
        rules: dict[int, list[int]] = {count: [] for count in counts}
        for seed in range(seeds):
            walk = arena_walk(config, steps, seed)
            test = arena_walk(config, held_out, 10_000 + seed)
            for count in counts:
                learner, _, _ = learn_timed(with_sensors(walk, count, "random", seed), steps)
                rules[count].append(len(learner.rules))
                unseen = with_sensors(test, count, "random", 10_000 + seed)
                true_before, made_before = held[count][0], held[count][1]
                for index in range(len(unseen) - 1):
                    before, action = unseen[index]
                    if action is None:
                        continue
                    after = unseen[index + 1][0]
                    made = learner.matching(before, action)
                    held[count][0] += sum(rule.predicts_ok(before, after) for rule in made)
                    held[count][1] += len(made)
                    held[count][2] += 1
                made_here = held[count][1] - made_before
                if made_here:
                    per_seed[count].append((held[count][0] - true_before) / made_here)
        row: dict[str, Any] = {"world": name}
        for count in counts:
            true, made, seen = held[count]
            row[f"{count} share"] = true / made if made else float("nan")
            row[f"{count} per step"] = made / seen
            row[f"{count} rules"] = statistics.mean(rules[count])
            shares = per_seed[count]
            spread = statistics.stdev(shares) / len(shares) ** 0.5 if len(shares) > 1 else 0.0
            row[f"{count} seed se"] = spread
        rows.append(row)
        shown = ", ".join(
            f"{count} sensors {row[f'{count} share']:.1%} (+-{row[f'{count} seed se']:.1%} "
            f"over seeds) of {row[f'{count} per step']:.1f} a step ({row[f'{count} rules']:.0f} "
            "rules)"
            for count in counts
        )
        print(
            f"accuracy {name}: predictions that hold on a held-out walk of {held_out} actions, "
            f"{seeds} seeds: {shown}",
            flush=True,
        )
    return rows


def fig5b_rules(config: ArenaConfig, faults: str, seed: int, steps: int) -> list[int]:
    """Active rules after every step of the fig5b protocol (the fixed action sequence)."""
    from sbl.experiments.worlds import build

    env, inner = build(config, faults, "sbl", seed)
    agent = fig5b.ScriptedActions(inner, fig5b.action_sequence(seed, steps))
    counts: list[int] = []

    def record(step: StepRecord) -> None:
        counts.append(step.rules or 0)

    run_trial(env, agent, max_actions=steps, seed=seeds_for(seed, "env"), on_step=record)
    return counts


def forget(worlds: Sequence[str], seeds: int) -> list[dict[str, Any]]:
    """Mean final rules with 1, 2, 3 random sensors (50 and 300 actions) and 10 (300)."""
    cases = (
        ("random-1", 50, 0.10),
        ("random-2", 50, 0.10),
        ("random-3", 50, 0.10),
        ("random-1", 300, 0.05),
        ("random-2", 300, 0.05),
        ("random-3", 300, 0.05),
        ("random-10", 300, 0.20),
    )
    rows = []
    for name in worlds:
        config = dataclasses.replace(world(name), platform=None)  # nothing ends a run early
        curves = {
            faults: [fig5b_rules(config, faults, seed, 300) for seed in range(seeds)]
            for faults in ("", *(f"random-sensors={n}" for n in (1, 2, 3, 10)))
        }
        for label, steps, tolerance in cases:
            faults = f"random-sensors={label.split('-')[1]}"
            here = statistics.mean(curve[steps - 1] for curve in curves[faults])
            base = statistics.mean(curve[steps - 1] for curve in curves[""])
            ratio = here / base
            row = {
                "world": name,
                "sensors": label,
                "actions": steps,
                "rules": here,
                "none": base,
                "ratio": ratio,
                "target": tolerance,
                "pass": abs(ratio - 1) <= tolerance,
            }
            rows.append(row)
            print(
                f"forget {name}: {label} after {steps} actions: {here:.1f} rules vs {base:.1f} "
                f"without ({ratio:.3f}x; {_verdict(row['pass'])} within {tolerance:.0%})",
                flush=True,
            )
    return rows


def _verdict(passed: bool) -> str:
    return "PASS" if passed else "FAIL"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--worlds", default="default,colours")
    parser.add_argument("--steps", type=int, default=1300)
    parser.add_argument("--warmup", type=int, default=300)
    parser.add_argument("--part", default="speed,predict,forget,accuracy")
    args = parser.parse_args(argv)
    worlds = args.worlds.split(",")
    parts = args.part.split(",")
    started = time.monotonic()
    if "speed" in parts:
        speed(worlds, args.seeds, args.steps, args.warmup)
    if "predict" in parts:
        predict_cost(worlds, args.seeds, args.steps)
    if "forget" in parts:
        forget(worlds, args.seeds)
    if "accuracy" in parts:
        prediction_share(worlds, args.seeds, args.steps)
    print(f"took {time.monotonic() - started:.0f} s")


if __name__ == "__main__":
    main()
