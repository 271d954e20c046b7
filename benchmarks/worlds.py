"""Worlds and a perfect model for the agent benchmarks.

``WORLDS`` names arenas other than the default one (sizes, colours, cameras, noise, turn angles,
action sets) so that every agent figure can be checked beyond the world it was tuned on.
:class:`PerfectPredictor` is the true next scene, noise-free, in the planner's terms: plugged into
the SBL agent, it measures the planner apart from the learned model.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.motion import Pose, action_motion, apply_motion
from sbl.percepts import Scene

__all__ = ["WORLDS", "PerfectPredictor", "Walk", "perfect_factory", "random_walk", "world"]

#: Scenes, each with the action taken from it; the last scene has none.
Walk = list[tuple[Scene, str | None]]

WORLDS: dict[str, dict[str, Any]] = {
    "default": {},
    "small": {
        "arena": {"size": 1.5},
        "start": {"x": 0.4, "y": 0.4},
        "platform": {"x": 1.1, "y": 1.1},
    },
    "large": {"arena": {"size": 3.0}, "platform": {"x": 2.3, "y": 2.2}},
    # No wall within the range sensor's reach from the platform: homing by line searches alone.
    "large-middle": {"arena": {"size": 3.0}, "platform": {"x": 1.5, "y": 1.5}},
    "colours": {
        "arena": {"walls": ["orange", "cyan", "purple", "magenta"], "floor": "grey"},
    },
    "camera": {"camera": {"width": 96, "height": 64, "fov_deg": 80.0}},
    "noisy": {"noise": {"slip": 0.1, "range": 0.03, "misclassify": 0.02}},
    "turn45": {"robot": {"turn_deg": 45.0, "step": 0.25}},
    "world2": {
        "arena": {"size": 1.5, "walls": ["orange", "cyan", "purple", "magenta"], "floor": "grey"},
        "camera": {"width": 48, "height": 36},
        "start": {"x": 0.4, "y": 0.4},
        "platform": {"x": 1.1, "y": 1.05},
        "actions": ["forward", "backward", "left", "right", "left-big", "right-big"],
    },
    "actions6": {
        "actions": ["forward", "backward", "left", "right", "left-big", "right-big"],
    },
}


def world(name: str) -> ArenaConfig:
    """The arena called ``name`` in :data:`WORLDS`."""
    return ArenaConfig.from_mapping(WORLDS[name], source=f"world {name}")


class PerfectPredictor:
    """The noise-free scene after each action, from the true pose at the start of a plan."""

    def __init__(
        self, env: ArenaEnv, pose: Pose, scene: Scene, renders: dict[tuple[float, ...], Scene]
    ) -> None:
        self._env = env
        self._renders = renders  # noise-free views by pose, shared by every plan of a run
        self._poses: dict[int, Pose] = {id(scene): pose}
        self._alive: list[Scene] = [scene]  # keeps the ids of the scenes handed out valid

    def predict_with_presence(
        self, scene: Scene, action: str
    ) -> tuple[Scene, dict[str, float]] | None:
        pose = self._poses.get(id(scene))
        if pose is None:
            return None
        config = self._env.config
        nxt = apply_motion(pose, action_motion(action, config), config, 1.0)
        key = (round(nxt.x, 6), round(nxt.y, 6), round(nxt.heading, 6))
        predicted = self._renders.get(key)
        if predicted is None:
            predicted = self._renders[key] = self._env.scene_at(nxt, noise=False, faults=True)
        self._poses[id(predicted)] = nxt
        self._alive.append(predicted)
        return predicted, {}


def perfect_factory(config: ArenaConfig) -> Callable[[Mapping[str, Any]], PerfectPredictor]:
    """A predictor factory for :class:`sbl.agent.SblAgent` that knows the true pose."""
    env = ArenaEnv(config)
    env.reset(seed=0)
    renders: dict[tuple[float, ...], Scene] = {}

    def factory(info: Mapping[str, Any]) -> PerfectPredictor:
        return PerfectPredictor(env, Pose(*info["pose"]), info["scene"], renders)

    return factory


def random_walk(env: ArenaEnv, steps: int, seed: int, rng: np.random.Generator) -> Walk:
    """``steps`` actions drawn by ``rng`` in ``env`` reset with ``seed``; the last has none."""
    _, info = env.reset(seed=seed)
    walk: Walk = []
    scene = info["scene"]
    for _ in range(steps):
        index = int(rng.integers(len(env.action_names)))
        walk.append((scene, env.action_names[index]))
        _, _, _, _, info = env.step(index)
        scene = info["scene"]
    walk.append((scene, None))
    return walk
