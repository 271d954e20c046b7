"""Steps per second of the arena, beside MiniGrid's pixel pipeline measured in the same process.

Run: ``python benchmarks/arena_speed.py [--steps N] [--rounds R]``. The target (issue 14): the
arena's ``env.step`` (move, render, perception, range sensor, info) at least 2× the step rate of
MiniGrid-Empty-8x8 with its 56×56 pixel view (``RGBImgPartialObsWrapper``), aiming for 3×.

Both environments come from ``gymnasium.make`` (so both have their registered wrappers and
episode limits, and are reset when an episode ends) and take random actions (MiniGrid: left,
right, forward). They run in alternating blocks of ``N`` steps, ``R`` rounds: the two rates of
one round are measured a moment apart, under the same load, so on a shared machine the ratio is
the median of the rounds' ratios, and each rate the best round's. Without ``minigrid`` installed
(``pip install minigrid``) the comparison is skipped with a message.

Then, at the default 64×48 camera: the bare ``ArenaEnv.step`` and its stages (rendering,
classification, blob labelling, the observation dict) and the oracle's planning time.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import sbl  # noqa: F401  (registers sbl/Arena-v0)
from sbl.arena.camera import Camera
from sbl.arena.config import ArenaConfig
from sbl.arena.env import ENV_ID, ArenaEnv, scene_to_observation
from sbl.arena.motion import Pose
from sbl.arena.oracle import shortest_actions
from sbl.arena.perception import Perceiver

MINIGRID_ID = "MiniGrid-Empty-8x8-v0"
TARGET_RATIO = 2.0
AIM_RATIO = 3.0


def _cores() -> str:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{usable} usable of {os.cpu_count()} cores"


def _stepper(env: gym.Env[Any, Any], actions: np.ndarray) -> Callable[[], None]:
    """A function running ``env`` through ``actions``, resetting when an episode ends."""

    def run() -> None:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(int(action))
            if terminated or truncated:
                env.reset()

    return run


def _minigrid(steps: int) -> Callable[[], None] | None:
    try:
        import minigrid  # noqa: F401  (registers the MiniGrid ids)
        from minigrid.wrappers import RGBImgPartialObsWrapper
    except ImportError:
        return None
    env = RGBImgPartialObsWrapper(gym.make(MINIGRID_ID))  # type: ignore[no-untyped-call]
    env.reset(seed=0)
    left, right, forward = 0, 1, 2
    rng = np.random.default_rng(3)
    return _stepper(env, rng.choice([left, right, forward], size=steps))


def _rate(run: Callable[[], None], steps: int) -> float:
    began = time.perf_counter()
    run()
    return steps / (time.perf_counter() - began)


def _report(label: str, count: int, seconds: float) -> None:
    print(f"{label + ':':<52}{count / seconds:>9,.0f}/s ({1e6 * seconds / count:.0f} µs each)")


def compare(steps: int, rounds: int) -> None:
    """The arena and MiniGrid in alternating blocks; prints both rates and their ratio."""
    arena = gym.make(ENV_ID)
    arena.reset(seed=0)
    arena_run = _stepper(arena, np.random.default_rng(1).integers(4, size=steps))
    minigrid_run = _minigrid(steps)
    arena_run()  # warm both up
    if minigrid_run is None:
        rates = [_rate(arena_run, steps) for _ in range(rounds)]
        print(f"{ENV_ID} env.step: {max(rates):,.0f} steps/s (best of {rounds} × {steps})")
        print(
            "MiniGrid is not installed (pip install minigrid): the comparison with its pixel "
            "pipeline is skipped."
        )
        return
    minigrid_run()
    arena_rates: list[float] = []
    minigrid_rates: list[float] = []
    for _ in range(rounds):
        arena_rates.append(_rate(arena_run, steps))
        minigrid_rates.append(_rate(minigrid_run, steps))
    ratios = [a / m for a, m in zip(arena_rates, minigrid_rates, strict=True)]
    ratio = statistics.median(ratios)
    print(
        f"{ENV_ID} env.step (render + perception + range + info): {max(arena_rates):,.0f} steps/s"
    )
    print(f"{MINIGRID_ID} + RGBImgPartialObsWrapper (56×56): {max(minigrid_rates):,.0f} steps/s")
    verdict = "PASS" if ratio >= TARGET_RATIO else "FAIL"
    print(
        f"{verdict}: ratio {ratio:.2f}× (target {TARGET_RATIO:g}×, aim {AIM_RATIO:g}×; median "
        f"of {rounds} interleaved rounds of {steps} steps, rounds "
        f"{min(ratios):.2f}–{max(ratios):.2f}×) on {_cores()}"
    )


def _best(run: Callable[[], object], count: int, repeats: int = 7) -> float:
    """Seconds of the fastest of ``repeats`` calls of ``run`` (which does ``count`` items)."""
    best = math.inf
    for _ in range(repeats):
        began = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - began)
    return best


def stages(steps: int) -> None:
    """Where the bare env.step's time goes, stage by stage (best of 7 repeats)."""
    config = ArenaConfig()
    env = ArenaEnv(config)
    env.reset(seed=0)
    actions = np.random.default_rng(1).integers(len(env.action_names), size=steps)

    def each(function: Callable[[Any], object], items: list[Any]) -> Callable[[], None]:
        # Results are dropped as they come, as a step drops its image: memory stays warm.
        def run() -> None:
            for item in items:
                function(item)

        return run

    _report(
        "ArenaEnv.step, bare (no wrappers)",
        steps,
        _best(each(env.step, [int(a) for a in actions]), steps),
    )
    camera = Camera(config)
    perceiver = Perceiver(camera.palette, camera.class_names, config.camera.min_blob_pixels)
    rng = np.random.default_rng(2)
    poses = [
        Pose(float(x), float(y), float(h))
        for x, y, h in zip(
            rng.uniform(0.1, 1.9, steps),
            rng.uniform(0.1, 1.9, steps),
            rng.uniform(0.0, 2 * math.pi, steps),
            strict=True,
        )
    ]
    images = [camera.render(pose) for pose in poses]
    labels = [perceiver.classify(image) for image in images]
    scenes = [env.scene_at(pose) for pose in poses]
    space = env.observation_space
    assert isinstance(space, gym.spaces.Dict)
    for label, run in [
        ("  rendering (ray casting, colours)", each(camera.render, poses)),
        ("  classification (image -> labels)", each(perceiver.classify, images)),
        ("  blobs (scipy.ndimage labelling)", each(perceiver.blobs_from_labels, labels)),
        (
            "  observation (scene -> dict of arrays)",
            each(lambda scene: scene_to_observation(scene, space), scenes),
        ),
    ]:
        _report(label, steps, _best(run, steps))

    assert config.platform is not None
    trials = 20
    began = time.perf_counter()
    for pose in poses[:trials]:
        shortest_actions(
            config, pose, (config.platform.x, config.platform.y), config.platform.radius
        )
    _report("oracle plan (default task)", trials, time.perf_counter() - began)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="steps per block (default 300)")
    parser.add_argument("--rounds", type=int, default=20, help="blocks of each (default 20)")
    args = parser.parse_args()
    compare(args.steps, args.rounds)
    stages(500)


if __name__ == "__main__":
    main()
