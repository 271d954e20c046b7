"""Learning steps per second on a long arena-like log, with 0, 10, 50, 100 extra random sensors.

Usage: ``python benchmarks/learner_speed.py [--steps 5000] [--quality] [--out results.json]``

The log is a seeded random walk in ``sbl.arena`` (or, where the arena is not installed, a
synthetic arena-like walk); extra sensors ``rand1``… read uniform [0, 1] from their own generator.
``--quality`` also compares ``max_causes`` settings by how well the abstracted rules of the rules
that match predict the changes of the last fifth of the log (precision, recall, F1).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from itertools import pairwise
from typing import Any

import numpy as np

from sbl.learner import Learner, LearnerConfig
from sbl.learner.analysis import observed_changes
from sbl.percepts import Feature, Scene, Sensor

Walk = list[tuple[Scene, str | None]]


def arena_walk(steps: int, seed: int) -> tuple[Walk, str]:
    """A random walk: from the arena if it is there, else synthesised."""
    try:
        from sbl.arena import ArenaEnv
        from worlds import random_walk  # it needs the arena too
    except ImportError:
        return synthetic_walk(steps, seed), "synthetic"
    return random_walk(ArenaEnv(), steps, seed, np.random.default_rng(seed + 1)), "arena"


def synthetic_walk(steps: int, seed: int) -> Walk:
    """Four walls sliding sideways on turns, growing on forward; a floor; a range reading."""
    rng = np.random.default_rng(seed)
    heading, distance = 0.0, 1.0
    walk: Walk = []
    for step in range(steps + 1):
        raw: dict[str, dict[str, float]] = {}
        for i, wall in enumerate(("Red", "Green", "Blue", "Yellow")):
            offset = (heading - 90.0 * i + 180.0) % 360.0 - 180.0
            if abs(offset) < 40.0:
                size = 600.0 / max(distance, 0.2) * (1 + 0.02 * rng.standard_normal())
                raw[wall] = {"size": size, "x": 32 + offset * 0.8, "y": 24 - size / 200}
        raw["White"] = {"size": 800.0 * distance, "x": 32.0, "y": 30 + distance * 4}
        raw["range"] = {"value": min(distance, 0.8)}
        action = (
            None
            if step == steps
            else ("forward", "backward", "left", "right")[int(rng.integers(4))]
        )
        walk.append((Scene.from_json(raw), action))
        if action == "forward":
            distance = max(0.2, distance - 0.15)
        elif action == "backward":
            distance = min(1.8, distance + 0.15)
        elif action is not None:
            heading = (heading + (30.0 if action == "right" else -30.0)) % 360.0
    return walk


def with_random_sensors(walk: Walk, count: int, seed: int) -> Walk:
    """The walk with ``count`` extra sensors reading uniform [0, 1] in every scene."""
    if count == 0:
        return walk
    rng = np.random.default_rng(seed)
    out: Walk = []
    for scene, action in walk:
        extra = {f"rand{k + 1}": Sensor(float(v)) for k, v in enumerate(rng.random(count))}
        out.append((Scene({**scene, **extra}), action))
    return out


def learn(walk: Walk, config: LearnerConfig) -> tuple[Learner, float]:
    learner = Learner(config)
    start = time.process_time()  # CPU time: other processes on the machine do not count
    for (before, action), (after, _) in pairwise(walk):
        if action is not None:
            learner.observe(before, action, after)
    return learner, time.process_time() - start


def prediction_quality(
    walk: Walk, config: LearnerConfig, test_fraction: float = 0.2
) -> dict[str, float]:
    """Learn on the walk; over its last part, score the abstracted rules of the matching rules."""
    learner = Learner(config)
    split = int(len(walk) * (1 - test_fraction))
    hits = predicted = observed = found = 0
    error = baseline = 0.0
    for index, ((before, action), (after, _)) in enumerate(pairwise(walk)):
        if action is None:
            continue
        if index >= split:
            matching = {rule.id for rule in learner.matching(before, action)}
            claims = {
                rule.prediction
                for rule in learner.abstracted_rules()
                if rule.source in matching
                and not rule.prediction.feature.percept.startswith("rand")
            }
            changes = {
                c
                for c in observed_changes(before, after, learner.tolerance)
                if not c.feature.percept.startswith("rand")
            }
            tolerance = learner.tolerance
            step_error, step_baseline = numeric_error(learner, before, action, after)
            error += step_error
            baseline += step_baseline
            hits += sum(claim.holds(before, after, tolerance) for claim in claims)
            predicted += len(claims)
            observed += len(changes)
            found += len(changes & claims)
        learner.observe(before, action, after)
    precision = hits / predicted if predicted else 0.0
    recall = found / observed if observed else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return {
        "precision": precision,
        "recall": recall,
        "f1": f1,
        "numeric_error_vs_no_change": error / baseline if baseline else 0.0,
        "rules": len(learner.rules),
    }


def numeric_error(
    learner: Learner, before: Scene, action: str, after: Scene
) -> tuple[float, float]:
    """Absolute error of the effects-predicted change (n-weighted mean over the matching rules)
    of every wall/floor attribute present before and after, and of predicting no change."""
    pooled: dict[Any, list[float]] = {}
    for rule in learner.matching(before, action):
        for feat, stats in rule.effects.items():
            if feat.attr != "exists" and stats.n_delta:
                acc = pooled.setdefault(feat, [0.0, 0.0])
                acc[0] += stats.n_delta
                acc[1] += stats.n_delta * stats.mean_delta
    error = baseline = 0.0
    for name, percept in after.items():
        old = before.get(name)
        if name.startswith("rand") or old is None or type(old) is not type(percept):
            continue
        for attr, value in percept.to_json().items():
            delta = value - old.to_json()[attr]
            acc = pooled.get(Feature(name, attr))
            guess = acc[1] / acc[0] if acc else 0.0
            error += abs(delta - guess)
            baseline += abs(delta)
    return error, baseline


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sensors", type=int, nargs="*", default=[0, 10, 50, 100])
    parser.add_argument("--quality", action="store_true", help="also compare max_causes 1, 2, 3")
    parser.add_argument("--out", help="write the figures here as JSON")
    args = parser.parse_args(argv)
    walk, source = arena_walk(args.steps, args.seed)
    results: dict[str, Any] = {"steps": args.steps, "log": source, "speed": [], "quality": []}
    print(f"log: {source} random walk, {args.steps} steps")
    for count in args.sensors:
        learner, seconds = learn(with_random_sensors(walk, count, args.seed + 2), LearnerConfig())
        row = {
            "sensors": count,
            "steps_per_s": round(args.steps / seconds),
            "us_per_step": round(seconds / args.steps * 1e6, 1),
            "rules": len(learner.rules),
            "rejected": learner.rejected_count,
            "surprises": learner.surprise_count,
        }
        results["speed"].append(row)
        print(
            f"{count:4d} extra sensors: {row['steps_per_s']:7d} steps/s "
            f"({row['us_per_step']} us/step), {row['rules']} rules, "
            f"{row['rejected']} rejected, {row['surprises']} surprises"
        )
    if args.quality:
        for count in (0, 10):
            noisy = with_random_sensors(walk, count, args.seed + 2)
            for max_causes in (1, 2, 3):
                quality = prediction_quality(noisy, LearnerConfig(max_causes=max_causes))
                results["quality"].append({"sensors": count, "max_causes": max_causes, **quality})
                print(
                    f"max_causes={max_causes} sensors={count}: "
                    f"precision {quality['precision']:.3f} "
                    f"recall {quality['recall']:.3f} F1 {quality['f1']:.3f}, "
                    f"numeric error {quality['numeric_error_vs_no_change']:.3f} of no-change's, "
                    f"{quality['rules']} rules"
                )
    if args.out:
        with open(args.out, "w", encoding="utf-8") as handle:
            json.dump(results, handle, indent=2)


if __name__ == "__main__":
    main()
