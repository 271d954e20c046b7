"""Properties: complementary pairs partition C0, learning is deterministic, save/load is exact."""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from learner_paper_logs import synthetic_walk

from sbl.errors import ModelError
from sbl.learner import Learner, LearnerConfig, replay
from sbl.learner.checks import check_learner
from sbl.percepts import Blob, Scene, Sensor


@cache
def learned(steps: int, max_causes: int = 1) -> Learner:
    learner = Learner(LearnerConfig(max_causes=max_causes))
    replay(learner, synthetic_walk(seed=3, steps=steps))
    return learner


blobs = st.builds(
    Blob,
    size=st.floats(0, 6000, allow_nan=False),
    x=st.floats(0, 64, allow_nan=False),
    y=st.floats(0, 48, allow_nan=False),
)
scenes = st.builds(
    lambda walls, white, range_: Scene(
        {**walls, **({"White": white} if white else {}), "range": Sensor(range_)}
    ),
    st.dictionaries(st.sampled_from(["Red", "Green", "Blue", "Yellow"]), blobs, max_size=3),
    st.one_of(st.none(), blobs),
    st.floats(0, 1, allow_nan=False),
)


def test_the_walk_refines_pairs() -> None:
    learner = learned(400)
    assert any(rule.sibling is not None for rule in learner.rules)
    assert any(len(rule.conditions) > 2 for rule in learner.rules)  # refined at least once


@pytest.mark.parametrize("max_causes", [1, 2])
@given(scene=scenes)
def test_exactly_one_rule_of_a_pair_matches_when_c0_holds(max_causes: int, scene: Scene) -> None:
    for steps in (60, 400):
        learner = learned(steps, max_causes)
        for rule in learner.rules:
            if rule.sibling is None or rule.kind != "a":
                continue
            sibling = learner.rule(rule.sibling)
            c0_holds = rule.c0.holds(scene, learner.tolerance)
            assert rule.c0 == sibling.c0
            matches = int(rule.matches(scene)) + int(sibling.matches(scene))
            assert matches == (1 if c0_holds else 0), (str(rule), str(sibling))


def test_every_pair_partitions_its_base_scenes() -> None:
    learner = learned(400)
    for rule in learner.rules:
        if rule.sibling is not None:
            sibling = learner.rule(rule.sibling)
            assert rule.matches(rule.base_condition_scene)
            assert not sibling.matches(rule.base_condition_scene)


@given(split=st.integers(0, 200))
def test_save_load_continues_identically(split: int) -> None:
    walk = synthetic_walk(seed=7, steps=200, sensors=1)
    original = Learner()
    replay(original, walk[: split + 1])
    reloaded = Learner.from_json(json.loads(json.dumps(original.to_json())))
    assert reloaded.to_json() == original.to_json()
    rest = walk[split:]
    assert replay(original, rest) == replay(reloaded, rest)
    assert reloaded.to_json() == original.to_json()


def test_save_and_load_files(tmp_path: Path) -> None:
    walk = synthetic_walk(seed=9, steps=150)
    learner = Learner(LearnerConfig(max_causes=2))
    replay(learner, walk)
    path = tmp_path / "model.json"
    learner.save(path)
    text = path.read_text(encoding="utf-8")
    assert text.startswith('{"format": "sbl-model",\n"version": 1,')
    assert len(text.splitlines()) == len(learner.rules) + 6  # one rule a line
    again = Learner.load(path)
    assert again.to_json() == learner.to_json()
    assert [str(rule) for rule in again.rules] == [str(rule) for rule in learner.rules]


def test_model_errors_name_file_and_line(tmp_path: Path) -> None:
    learner = Learner()
    replay(learner, synthetic_walk(seed=9, steps=60))
    path = tmp_path / "model.json"
    learner.save(path)
    text = path.read_text(encoding="utf-8")
    truncated = tmp_path / "truncated.json"
    truncated.write_text(text[: len(text) // 2], encoding="utf-8")
    with pytest.raises(ModelError, match=rf"^{re.escape(str(truncated))}:\d+: not valid JSON"):
        Learner.load(truncated)
    lines = text.splitlines()
    target = len(lines) - 3
    rule_id = json.loads(lines[target].rstrip(","))["id"]
    lines[target] = lines[target].replace('"op": "present"', '"op": "sideways"', 1)
    bad = tmp_path / "bad.json"
    bad.write_text("\n".join(lines), encoding="utf-8")
    with pytest.raises(
        ModelError, match=rf"^{re.escape(str(bad))}:{target + 1}: rule {rule_id}: unknown operator"
    ):
        Learner.load(bad)
    with pytest.raises(ModelError, match="unsupported model version 2"):
        Learner.from_json({**learner.to_json(), "version": 2}, where="m.json")
    with pytest.raises(ModelError, match=r"^m\.json: not an sbl model"):
        Learner.from_json({"format": "other"}, where="m.json")
    obj = learner.to_json()
    obj["rules"][0]["successes"] = -1
    with pytest.raises(ModelError, match="successes: expected a non-negative integer"):
        Learner.from_json(obj)
    obj = learner.to_json()
    obj["config"]["max_causes"] = 0
    with pytest.raises(ModelError, match="max_causes"):
        Learner.from_json(obj)


def test_a_pair_that_is_not_complementary_is_refused() -> None:
    learner = learned(60)
    obj = learner.to_json()
    pair_rule = next(rule for rule in obj["rules"] if rule["kind"] == "b")
    pair_rule["conditions"] = pair_rule["conditions"][:1]
    with pytest.raises(ModelError, match="is not the complement of rule"):
        Learner.from_json(obj)


def test_matching_agrees_with_every_rules_own_test() -> None:
    learner = learned(400)
    for entry in synthetic_walk(seed=11, steps=100):
        scene = entry.scene
        for action in learner.actions:
            expected = [r for r in learner.rules if r.action == action and r.matches(scene)]
            assert learner.matching(scene, action) == expected


@pytest.mark.parametrize("max_causes", [1, 2, 3])
def test_long_walks_keep_every_invariant(max_causes: int) -> None:
    learner = Learner(LearnerConfig(max_causes=max_causes, max_refinements=6))
    for index, report in enumerate(replay(learner, synthetic_walk(seed=13, steps=1500, sensors=3))):
        if index % 100 == 0:
            assert check_learner(learner) == [], report.step
    assert check_learner(learner) == []
    assert check_learner(Learner.from_json(learner.to_json())) == []
    assert learner.rejected_count > 0 and learner.surprise_count > 0


def test_learning_does_not_depend_on_the_hash_seed() -> None:
    import os
    import subprocess
    import sys

    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from learner_paper_logs import synthetic_walk\n"
        "from sbl.learner import Learner, replay\n"
        "learner = Learner(); replay(learner, synthetic_walk(seed=21, steps=300, sensors=3))\n"
        "print(learner.dumps())\n"
    )
    here = str(Path(__file__).parent)
    outputs = {
        subprocess.run(
            [sys.executable, "-c", script, here],
            env={**os.environ, "PYTHONHASHSEED": seed},
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for seed in ("1", "2")
    }
    (output,) = outputs
    assert output.startswith('{"format": "sbl-model"') and '"rules": [\n{' in output
