"""How well the learned model predicts the next scene, in the planner's own scene distance.

Usage::

    python benchmarks/model_prediction.py [--world default] [--seeds 5] [--train 300,1000]
        [--test 1000]

For each seed, a random walk in the arena: the learner learns from the first ``--train`` actions
and is then scored, without learning, on the next ``--test`` transitions: the mean scene distance
(:func:`sbl.planner.scene_distance`, scales from the training scenes) from the scene the model
predicts to the one that came. Beside it, two references on the same transitions: "nothing
changes" (the scene before) and a per-action ridge regression over every feature (existence and
attributes of every percept, trained on the same actions; it is no rule model, only a yardstick).
Prints means over seeds with min-max; asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from sbl.arena import ArenaEnv
from sbl.learner import Learner, LearnerConfig
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales, scene_distance
from sbl.planner.prediction import CompiledModel
from worlds import WORLDS, world

Transition = tuple[Scene, str, Scene]


def walk(world_name: str, steps: int, seed: int) -> list[Transition]:
    env = ArenaEnv(world(world_name))
    _, info = env.reset(seed=seed)
    rng = np.random.default_rng([seed, 99])
    scene = info["scene"]
    out = []
    for _ in range(steps):
        index = int(rng.integers(len(env.action_names)))
        _, _, _, _, info = env.step(index)
        out.append((scene, env.action_names[index], info["scene"]))
        scene = info["scene"]
    return out


class Ridge:
    """Per-action ridge regression of the next scene's feature vector on the current one."""

    def __init__(self, train: list[Transition], alpha: float = 1.0) -> None:
        names: set[str] = set()
        for before, _, after in train:
            names |= set(before) | set(after)
        self.names = sorted(names)
        self.kinds = {}
        for before, _, after in train:
            for scene in (before, after):
                for name, p in scene.items():
                    self.kinds[name] = "blob" if isinstance(p, Blob) else "sensor"
        self.weights: dict[str, np.ndarray] = {}
        by_action: dict[str, list[Transition]] = {}
        for t in train:
            by_action.setdefault(t[1], []).append(t)
        for action, items in by_action.items():
            x = np.array([self.vector(b) for b, _, _ in items])
            y = np.array([self.vector(a) for _, _, a in items])
            x1 = np.hstack([x, np.ones((len(x), 1))])
            reg = alpha * np.eye(x1.shape[1])
            self.weights[action] = np.linalg.solve(x1.T @ x1 + reg, x1.T @ y)

    def vector(self, scene: Scene) -> list[float]:
        out: list[float] = []
        for name in self.names:
            p = scene.get(name)
            if self.kinds.get(name) == "blob":
                if isinstance(p, Blob):
                    out += [1.0, p.size / 1000, p.x / 64, p.y / 48]
                else:
                    out += [0.0, 0.0, 0.0, 0.0]
            else:
                out += [1.0, p.value] if isinstance(p, Sensor) else [0.0, 0.0]
        return out

    def predict(self, scene: Scene, action: str) -> Scene:
        w = self.weights.get(action)
        if w is None:
            return scene
        v = np.append(np.array(self.vector(scene)), 1.0) @ w
        percepts = {}
        i = 0
        for name in self.names:
            if self.kinds.get(name) == "blob":
                if v[i] >= 0.5:
                    percepts[name] = Blob.trusted(
                        max(0.0, v[i + 1] * 1000), v[i + 2] * 64, v[i + 3] * 48
                    )
                i += 4
            else:
                if v[i] >= 0.5:
                    percepts[name] = Sensor(float(v[i + 1]))
                i += 2
        return Scene(percepts)


def score(world_name: str, seed: int, train_n: int, test_n: int) -> dict[str, float]:
    data = walk(world_name, train_n + test_n, seed)
    train, test = data[:train_n], data[train_n:]
    learner = Learner(LearnerConfig())
    scales = FeatureScales()
    for before, action, after in train:
        learner.observe(before, action, after)
        scales.observe(before)
        scales.observe(after)
    model = CompiledModel(learner)
    ridge = Ridge(train)
    sbl, frame, reg = [], [], []
    for before, action, after in test:
        predicted = model.predict(before, action)
        sbl.append(scene_distance(predicted if predicted is not None else before, after, scales))
        frame.append(scene_distance(before, after, scales))
        reg.append(scene_distance(ridge.predict(before, action), after, scales))
    return {
        "sbl": statistics.fmean(sbl),
        "frame": statistics.fmean(frame),
        "ridge": statistics.fmean(reg),
        "rules": float(len(learner.rules)),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="default", help=f"one of {sorted(WORLDS)}")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--train", default="300,1000")
    parser.add_argument("--test", type=int, default=1000)
    args = parser.parse_args()
    for train_n in (int(v) for v in args.train.split(",")):
        rows = [
            score(args.world, s, train_n, args.test)
            for s in range(args.first_seed, args.first_seed + args.seeds)
        ]
        cells = []
        for key in ("sbl", "frame", "ridge", "rules"):
            values = [r[key] for r in rows]
            cells.append(
                f"{key} {statistics.fmean(values):.3f} [{min(values):.3f}, {max(values):.3f}]"
            )
        print(
            f"{args.world}: after {train_n} actions, distance to the real next scene over "
            f"{args.test} held-out transitions, {args.seeds} seeds: " + "; ".join(cells),
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
