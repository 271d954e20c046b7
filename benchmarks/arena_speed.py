"""Steps per second of the arena on one core: env.step with the whole camera -> blobs pipeline.

Run: ``python benchmarks/arena_speed.py [--steps N]``. Prints, at the default 64×48 camera,
env.step (move + render + classify + label + observation), perception alone, rendering alone
and the oracle's planning time. The aim is at least 2,000 env steps/s.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from sbl.arena.camera import Camera
from sbl.arena.config import ArenaConfig
from sbl.arena.env import ArenaEnv
from sbl.arena.oracle import shortest_actions
from sbl.arena.perception import Perceiver
from sbl.arena.world import Pose


def _report(label: str, count: int, seconds: float) -> None:
    print(f"{label + ':':<48}{count / seconds:>9,.0f}/s ({1e6 * seconds / count:.0f} µs each)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    steps = parser.parse_args().steps
    config = ArenaConfig()
    env = ArenaEnv(config)
    env.reset(seed=0)
    actions = np.random.default_rng(1).integers(len(env.action_names), size=steps)
    began = time.perf_counter()
    for action in actions:
        env.step(int(action))
    _report("env.step (render + perception + observation)", steps, time.perf_counter() - began)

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
    images = []
    began = time.perf_counter()
    for pose in poses:
        images.append(camera.render(pose))
    _report("rendering alone", steps, time.perf_counter() - began)
    began = time.perf_counter()
    for image in images:
        perceiver.perceive(image)
    _report("perception alone (image -> blobs)", steps, time.perf_counter() - began)

    assert config.platform is not None
    trials = 20
    began = time.perf_counter()
    for pose in poses[:trials]:
        shortest_actions(
            config, pose, (config.platform.x, config.platform.y), config.platform.radius
        )
    _report("oracle plan (default task)", trials, time.perf_counter() - began)


if __name__ == "__main__":
    main()
