import json
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sbl.errors import SceneError
from sbl.percepts import Blob, Feature, Scene, Sensor

EXAMPLE = {"Red": {"size": 1200, "x": 31.5, "y": 12}, "range": {"value": 0.8}}


def test_example_round_trip() -> None:
    scene = Scene.from_json(EXAMPLE)
    assert scene["Red"] == Blob(1200, 31.5, 12)
    assert scene["range"] == Sensor(0.8)
    assert scene.to_json() == {
        "Red": {"size": 1200.0, "x": 31.5, "y": 12.0},
        "range": {"value": 0.8},
    }
    assert Scene.loads(json.dumps(EXAMPLE)) == scene


def test_absent_percept_reads_as_not_there() -> None:
    scene = Scene.from_json(EXAMPLE)
    assert scene.value(Feature("Blue", "exists")) == 0.0
    assert scene.value(Feature("Blue", "size")) is None
    assert scene.value(Feature("Red", "exists")) == 1.0
    assert scene.value(Feature("Red", "value")) is None
    assert "Blue" not in scene


@pytest.mark.parametrize(
    ("raw", "fragment"),
    [
        ({"Red": {"size": "big", "x": 1, "y": 2}}, "'Red' attribute 'size'"),
        ({"Red": {"size": math.nan, "x": 1, "y": 2}}, "'Red' attribute 'size'"),
        ({"Red": {"size": 10, "x": math.inf, "y": 2}}, "'Red' attribute 'x'"),
        ({"Red": {"size": -1, "x": 1, "y": 2}}, "'Red' attribute 'size': must not be negative"),
        ({"Red": {"size": 1, "x": 1, "y": 2, "hue": 3}}, "'Red': unknown attribute 'hue'"),
        ({"Red": {"size": 1, "x": 1}}, "'Red': missing attribute 'y'"),
        ({"range": {"value": True}}, "'range' attribute 'value'"),
        ({"Red": [1, 2, 3]}, "'Red': expected an object"),
        ([1, 2], "expected an object of percepts"),
    ],
)
def test_invalid_json_names_percept_and_attribute(raw: object, fragment: str) -> None:
    with pytest.raises(SceneError, match=None) as info:
        Scene.from_json(raw, where="log.jsonl line 3")
    assert fragment in str(info.value)
    assert str(info.value).startswith("log.jsonl line 3")


def test_scene_is_immutable_and_hashable() -> None:
    scene = Scene.from_json(EXAMPLE)
    with pytest.raises(AttributeError):
        scene.foo = 1
    red = scene["Red"]
    assert isinstance(red, Blob)
    with pytest.raises(AttributeError):
        red.size = 3  # type: ignore[misc]
    assert len({scene, Scene.from_json(EXAMPLE)}) == 1


def test_features_lists_existence_then_attributes() -> None:
    names = [str(f) for f in Scene.from_json(EXAMPLE).features()]
    assert names == ["Red", "Red.size", "Red.x", "Red.y", "range", "range.value"]


def test_with_and_without() -> None:
    scene = Scene.from_json(EXAMPLE)
    assert "Red" not in scene.without("Red")
    assert scene.with_percept("Blue", Blob(5, 1, 1))["Blue"] == Blob(5.0, 1.0, 1.0)
    assert "Blue" not in scene


finite = st.floats(-1e12, 1e12)
blobs = st.builds(Blob, st.floats(0, 1e6, width=32), finite, finite)
sensors = st.builds(Sensor, finite)
names = st.text(min_size=1, max_size=8).filter(str.isprintable)
scenes = st.dictionaries(names, st.one_of(blobs, sensors), max_size=6).map(Scene)


@given(scenes)
def test_json_round_trip_is_lossless(scene: Scene) -> None:
    assert Scene.loads(scene.dumps()) == scene
