"""Scenes, rules and learner models survive pickle and deepcopy (vector envs and RL libraries)."""

import copy
import dataclasses
import pickle
from typing import Any

import numpy as np
import pytest

from sbl.arena import ArenaEnv
from sbl.learner import Learner
from sbl.learner.rules import Rule
from sbl.percepts import Blob, Feature, Scene, Sensor

SCENE = Scene({"Red": Blob(1200.0, 31.5, 12.0), "range": Sensor(0.8), "White": Blob(3.0, 1, 2)})


def round_trips(obj: Any) -> list[Any]:
    return [pickle.loads(pickle.dumps(obj, protocol=p)) for p in (2, pickle.HIGHEST_PROTOCOL)] + [
        copy.deepcopy(obj),
        copy.copy(obj),
    ]


@pytest.mark.parametrize(
    "obj", [SCENE, Scene(), SCENE["Red"], SCENE["range"], Feature("Red", "x")], ids=repr
)
def test_percepts_survive_pickle_and_copy(obj: Any) -> None:
    for copied in round_trips(obj):
        assert copied == obj
        assert type(copied) is type(obj)
        assert hash(copied) == hash(obj)


def test_a_copied_scene_is_still_immutable_and_usable() -> None:
    for copied in round_trips(SCENE):
        assert list(copied) == ["Red", "White", "range"]
        assert copied.value(Feature("Red", "size")) == 1200.0
        with pytest.raises(AttributeError, match="immutable"):
            copied._percepts = {}


def walk(steps: int, seed: int) -> list[tuple[Scene, str, Scene]]:
    env = ArenaEnv()
    actions = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    transitions = []
    for _ in range(steps):
        index = int(actions.integers(len(env.action_names)))
        after = env.step(index)[4]["scene"]
        transitions.append((info["scene"], env.action_names[index], after))
        info = {"scene": after}
    return transitions


def rule_fields(rule: Rule) -> dict[str, Any]:
    # Rules compare by identity (the learner indexes them), so compare what they hold.
    return {f.name: getattr(rule, f.name) for f in dataclasses.fields(rule)}


def learned(transitions: list[tuple[Scene, str, Scene]]) -> Learner:
    learner = Learner()
    for before, action, after in transitions:
        learner.observe(before, action, after)
    return learner


def test_rules_and_models_survive_pickle_and_copy_and_learn_on_identically() -> None:
    transitions = walk(160, seed=3)
    original = learned(transitions[:120])
    assert len(original.rules) > 10
    # A shallow copy shares the rules, so it is no copy of a model: pickles and deep copies.
    for copied in round_trips(original)[:3]:
        assert copied.to_json() == original.to_json()
        assert [rule_fields(r) for r in copied.rules] == [rule_fields(r) for r in original.rules]
        assert [r.text() for r in copied.rules] == [r.text() for r in original.rules]
        # Same model, same future: what it learns from the next 40 steps is what a learner
        # that never was copied learns.
        reference = learned(transitions[:120])
        for before, action, after in transitions[120:]:
            assert copied.observe(before, action, after) == reference.observe(before, action, after)
        assert copied.to_json() == reference.to_json()
    for rule in original.rules[:5]:
        for copied_rule in round_trips(rule)[:3]:
            assert rule_fields(copied_rule) == rule_fields(rule)
