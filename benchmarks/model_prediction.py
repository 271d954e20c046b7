"""How well the learned model predicts the next scenes, in the planner's own scene distance.

Usage::

    python benchmarks/model_prediction.py [--world default] [--seeds 40] [--train 100,1000]
        [--test 1000] [--minigrid MiniGrid-Empty-6x6-v0,MiniGrid-Empty-8x8-v0] [--no-ridge]

For each seed, a random walk: the learner learns from the first ``--train`` actions and is then
scored, without learning, on the next ``--test`` transitions, in the mean scene distance
(:func:`sbl.planner.scene_distance`, scales from the training scenes) from what the model
predicts to what came. Each figure is printed as the median over seeds with a 95% bootstrap
interval (each seed's figure is a mean over its held-out transitions). On the arena:

- ``one step``: the model (``sbl``: :class:`~sbl.planner.outcomes.OutcomeModel`) against
  the planner's default (``sbl_means``: :class:`~sbl.planner.compiled.CompiledModel`, the
  means over successes), "nothing changes" (the scene before), a per-action ridge regression
  over every feature (no rule model, only a yardstick), and the noise floor: the simulator's
  noise-free scene after the noise-free motion from the true pose (what a perfect model
  predicts) against the scene that came. The model's distance is split into the part from
  percepts it put in or left out wrongly (existence) and the part from the attributes of
  percepts there in both.
- ``five steps``: five actions of the walk predicted open-loop from its first scene, against the
  scene after the five; "nothing changes" is the first scene; the ratio is model / nothing.
- ``inverse``: from each held-out scene, ``forward`` then ``backward`` (and the reverse, and
  ``left``/``right`` both ways) predicted: the share of (scene, pair) whose prediction lands
  within 0.3 of the start scene.
- ``existence``: which percepts are there after an action, per transition: the share of percept
  names (of those seen in training) predicted right, and the errors per transition, of the model
  and of "keep what is seen"; and over the transitions where something appeared or disappeared.
- ``CPU``: process time of one prediction: the first pass over the held-out scenes (the
  compiled model built once per seed, and the pooling of each new set of matching rules,
  included), a second pass over the same scenes, and of that the learner's rule matching.

On MiniGrid (``--minigrid``, wrapped as ``benchmarks/minigrid_transfer.py`` does: actions
``left``, ``right``, ``forward``; an episode's end starts a new one and its last transition is
not used): one step against "nothing changes". Asserts nothing.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from sbl.arena import ArenaEnv
from sbl.arena.motion import Pose, action_motion, apply_motion
from sbl.learner import Learner, LearnerConfig
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales, scene_distance
from sbl.planner.compiled import CompiledModel
from sbl.planner.outcomes import OutcomeModel
from worlds import WORLDS, world

Transition = tuple[Scene, str, Scene]
INVERSE = {
    "forward": "backward",
    "backward": "forward",
    "left": "right",
    "right": "left",
    "left-big": "right-big",
    "right-big": "left-big",
}
BACK_WITHIN = 0.3
HORIZON = 5
INVERSE_SCENES = 250
MINIGRID_ACTIONS = ("left", "right", "forward")


@dataclass(frozen=True)
class Walk:
    """A random walk: its transitions, and for the arena the noise-free next scene of each."""

    transitions: list[Transition]
    clean_next: list[Scene] | None  # what a perfect model predicts, one per transition
    clean_after: Callable[[int, Sequence[str]], Scene] | None  # noise-free, open-loop


def arena_walk(world_name: str, steps: int, seed: int) -> Walk:
    env = ArenaEnv(world(world_name))
    _, info = env.reset(seed=seed)
    rng = np.random.default_rng([seed, 99])
    config = env.config
    scene, pose = info["scene"], Pose(*info["pose"])
    out: list[Transition] = []
    poses: list[Pose] = []
    clean: list[Scene] = []

    def moved(start: Pose, actions: Sequence[str]) -> Pose:
        for action in actions:
            start = apply_motion(start, action_motion(action, config), config, 1.0)
        return start

    for _ in range(steps):
        index = int(rng.integers(len(env.action_names)))
        action = env.action_names[index]
        clean.append(env.scene_at(moved(pose, [action]), noise=False, faults=True))
        _, _, _, _, info = env.step(index)
        out.append((scene, action, info["scene"]))
        poses.append(pose)
        scene, pose = info["scene"], Pose(*info["pose"])

    def clean_after(start: int, actions: Sequence[str]) -> Scene:
        return env.scene_at(moved(poses[start], actions), noise=False, faults=True)

    return Walk(out, clean, clean_after)


def minigrid_walk(env_id: str, steps: int, seed: int) -> Walk:
    from sbl.adapters import SceneAdapter, make_env

    env = SceneAdapter(make_env(env_id), actions=MINIGRID_ACTIONS)
    names = env.get_wrapper_attr("action_names")
    _, info = env.reset(seed=seed)
    rng = np.random.default_rng([seed, 99])
    scene = info["scene"]
    out: list[Transition] = []
    while len(out) < steps:
        index = int(rng.integers(len(names)))
        _, _, terminated, truncated, info = env.step(index)
        if terminated or truncated:
            _, info = env.reset()
        else:
            out.append((scene, names[index], info["scene"]))
        scene = info["scene"]
    env.close()
    return Walk(out, None, None)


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


def split_distance(predicted: Scene, actual: Scene, scales: FeatureScales) -> tuple[float, float]:
    """The distance from the percepts whose existence is wrong, and from the rest."""
    wrong = set(predicted) ^ set(actual)
    both = set(predicted) & set(actual)
    return (
        scene_distance(predicted, actual, scales, percepts=wrong),
        scene_distance(predicted, actual, scales, percepts=both),
    )


def learn(train: list[Transition]) -> tuple[Learner, FeatureScales]:
    learner = Learner(LearnerConfig(record_outcomes=True))  # what OutcomeModel predicts from
    scales = FeatureScales()
    for before, action, after in train:
        learner.observe(before, action, after)
        scales.observe(before)
        scales.observe(after)
    return learner, scales


def score(walk: Walk, train_n: int, test_n: int, ridge: bool) -> dict[str, float]:
    data = walk.transitions
    train, test = data[:train_n], data[train_n : train_n + test_n]
    learner, scales = learn(train)
    known = set().union(*(set(b) | set(a) for b, _, a in train))
    started = time.process_time()
    model = OutcomeModel(learner)

    def predict(scene: Scene, action: str) -> Scene:
        predicted = model.predict(scene, action)
        return scene if predicted is None else predicted

    predicted_next = [predict(before, action) for before, action, _ in test]
    cpu = (time.process_time() - started) / max(1, len(test))
    # Again over the same scenes: the pooling of each set of matching rules is laid out once
    # (and kept from plan to plan while those rules are not used), so a search, which meets the
    # same sets again and again, pays about this.
    started = time.process_time()
    for before, action, _ in test:
        model.predict(before, action)
    warm = (time.process_time() - started) / max(1, len(test))
    started = time.process_time()
    for before, action, _ in test:
        learner.matching(before, action)
    matching = (time.process_time() - started) / max(1, len(test))
    out: dict[str, float] = {
        "rules": float(len(learner.rules)),
        "cpu_ms": 1000 * cpu,
        "cpu_warm_ms": 1000 * warm,
        "cpu_matching_ms": 1000 * matching,
    }
    sbl = [scene_distance(p, t[2], scales) for p, t in zip(predicted_next, test, strict=True)]
    parts = [split_distance(p, t[2], scales) for p, t in zip(predicted_next, test, strict=True)]
    out["sbl"] = statistics.fmean(sbl)
    out["sbl_existence"] = statistics.fmean(e for e, _ in parts)
    out["sbl_attributes"] = statistics.fmean(a for _, a in parts)
    out["frame"] = statistics.fmean(scene_distance(b, a, scales) for b, _, a in test)
    means = CompiledModel(learner)  # the planner's default: means over successes
    out["sbl_means"] = statistics.fmean(
        scene_distance(means.predict(b, x) or b, a, scales) for b, x, a in test
    )
    if ridge:
        reg = Ridge(train)
        out["ridge"] = statistics.fmean(
            scene_distance(reg.predict(b, x), a, scales) for b, x, a in test
        )
    if walk.clean_next is not None:
        clean = walk.clean_next[train_n : train_n + test_n]
        out["floor"] = statistics.fmean(
            scene_distance(c, t[2], scales) for c, t in zip(clean, test, strict=True)
        )
    out.update(existence(predicted_next, test, known))
    if walk.clean_after is None:
        return out
    out.update(five_steps(predict, walk, train_n, test, scales))
    out["inverse_back"] = inverse_share(
        predict, [b for b, _, _ in test[:INVERSE_SCENES]], scales, {a for _, a, _ in train}
    )
    return out


def existence(predicted: list[Scene], test: list[Transition], known: set[str]) -> dict[str, float]:
    """Share of names whose presence after is predicted right, model and "keep what is seen"."""
    right = kept = right_changed = kept_changed = names_changed = 0
    errors = keep_errors = 0
    for guess, (before, _, after) in zip(predicted, test, strict=True):
        names = known | set(after) | set(before)
        model_wrong = len((set(guess) ^ set(after)) & names)
        keep_wrong = len(set(before) ^ set(after))
        errors += model_wrong
        keep_errors += keep_wrong
        right += len(names) - model_wrong
        kept += len(names) - keep_wrong
        if keep_wrong:
            names_changed += len(names)
            right_changed += len(names) - model_wrong
            kept_changed += len(names) - keep_wrong
    total = sum(len(known | set(a) | set(b)) for b, _, a in test)
    return {
        "exist_model": right / total,
        "exist_keep": kept / total,
        "exist_model_errors": errors / len(test),
        "exist_keep_errors": keep_errors / len(test),
        "exist_model_changed": right_changed / max(1, names_changed),
        "exist_keep_changed": kept_changed / max(1, names_changed),
    }


def five_steps(
    predict: Callable[[Scene, str], Scene],
    walk: Walk,
    train_n: int,
    test: list[Transition],
    scales: FeatureScales,
) -> dict[str, float]:
    model, frame, floor = [], [], []
    assert walk.clean_after is not None
    for start in range(len(test) - HORIZON + 1):
        window = test[start : start + HORIZON]
        actions = [a for _, a, _ in window]
        scene = window[0][0]
        for action in actions:
            scene = predict(scene, action)
        actual = window[-1][2]
        model.append(scene_distance(scene, actual, scales))
        frame.append(scene_distance(window[0][0], actual, scales))
        if start % 5 == 0:
            floor.append(scene_distance(walk.clean_after(train_n + start, actions), actual, scales))
    return {
        "five_sbl": statistics.fmean(model),
        "five_frame": statistics.fmean(frame),
        "five_ratio": statistics.fmean(model) / statistics.fmean(frame),
        "five_floor": statistics.fmean(floor),
    }


def inverse_share(
    predict: Callable[[Scene, str], Scene],
    scenes: list[Scene],
    scales: FeatureScales,
    actions: set[str],
) -> float:
    back = pairs = 0
    for scene in scenes:
        for action, undo in INVERSE.items():
            if action not in actions or undo not in actions:
                continue
            there = predict(scene, action)
            again = predict(there, undo)
            pairs += 1
            back += scene_distance(again, scene, scales) <= BACK_WITHIN
    return back / max(1, pairs)


def bootstrap(values: list[float], draws: int = 2000) -> tuple[float, float, float]:
    rng = np.random.default_rng(12345)
    picks = rng.integers(len(values), size=(draws, len(values)))
    medians = np.median(np.asarray(values)[picks], axis=1)
    lo, hi = np.percentile(medians, [2.5, 97.5])
    return statistics.median(values), float(lo), float(hi)


def cell(rows: list[dict[str, float]], key: str, digits: int = 3) -> str:
    values = [r[key] for r in rows if key in r and not math.isnan(r[key])]
    if not values:
        return f"{key} -"
    mid, lo, hi = bootstrap(values)
    return f"{key} {mid:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def report(name: str, train_n: int, rows: list[dict[str, float]], arena: bool) -> None:
    head = f"{name}: after {train_n} actions, {len(rows)} seeds (median [95% CI]):"
    lines = [
        "one step  "
        + "; ".join(
            cell(rows, k)
            for k in (
                "sbl",
                "sbl_means",
                "frame",
                "ridge",
                "floor",
                "sbl_existence",
                "sbl_attributes",
            )
        ),
    ]
    if arena:
        lines.append(
            "five steps "
            + "; ".join(
                cell(rows, k) for k in ("five_sbl", "five_frame", "five_ratio", "five_floor")
            )
        )
        lines.append(f"inverse    {cell(rows, 'inverse_back')} (share back within {BACK_WITHIN})")
    lines.append(
        "existence  "
        + "; ".join(
            cell(rows, k)
            for k in (
                "exist_model",
                "exist_keep",
                "exist_model_errors",
                "exist_keep_errors",
                "exist_model_changed",
                "exist_keep_changed",
            )
        )
    )
    lines.append(
        f"model      {cell(rows, 'rules', 0)}; CPU per prediction: {cell(rows, 'cpu_ms', 4)} "
        f"(first), {cell(rows, 'cpu_warm_ms', 4)} (again), of which "
        f"{cell(rows, 'cpu_matching_ms', 4)} (the learner's matching)"
    )
    print(head + "".join("\n  " + line for line in lines), flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="default", help=f"one of {sorted(WORLDS)}")
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--train", default="100,1000")
    parser.add_argument("--test", type=int, default=1000)
    parser.add_argument(
        "--minigrid",
        default="MiniGrid-Empty-6x6-v0,MiniGrid-Empty-8x8-v0",
        help="comma-separated MiniGrid ids ('' for none)",
    )
    parser.add_argument("--no-ridge", action="store_true", help="skip the ridge yardstick")
    parser.add_argument("--no-arena", action="store_true", help="only MiniGrid")
    args = parser.parse_args()
    trains = [int(v) for v in args.train.split(",")]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    longest = max(trains) + args.test
    envs: list[tuple[str, Callable[[int], Walk], bool]] = []
    if not args.no_arena:
        envs.append((args.world, lambda s: arena_walk(args.world, longest, s), True))
    for env_id in (e for e in args.minigrid.split(",") if e):
        envs.append((env_id, lambda s, e=env_id: minigrid_walk(e, longest, s), False))
    for name, make, arena in envs:
        walks = [make(s) for s in seeds]
        for train_n in trains:
            rows = [score(w, train_n, args.test, not args.no_ridge) for w in walks]
            report(name, train_n, rows, arena)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
