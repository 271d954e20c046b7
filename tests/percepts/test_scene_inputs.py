"""What a scene may hold: valid names and bounded values; everything else is one SceneError."""

from __future__ import annotations

import json
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbl.errors import SceneError
from sbl.percepts import MAX_NAME_LENGTH, Blob, Feature, Scene, Sensor, name_problem


@pytest.mark.parametrize("name", ["Red\nWall", "\ud800", "tab\there", "\x1b[31m", "x" * 65, ""])
def test_a_name_that_cannot_print_as_one_line_is_refused(name: str) -> None:
    assert name_problem(name) is not None
    with pytest.raises(SceneError, match=r"^log:3: percept .*: a name "):
        Scene.from_json({name: {"value": 1}}, where="log:3")
    with pytest.raises(SceneError, match=r"^scene: percept .*: a name "):
        Scene({name: Sensor(1)})
    with pytest.raises(SceneError, match=r"^feature percept .*: a name "):
        Feature(name, "exists")


def test_valid_names() -> None:
    for name in ("Red", "range", "rand12", "obs[0]", "grün wall", "x" * MAX_NAME_LENGTH):
        assert name_problem(name) is None
        assert list(Scene({name: Sensor(0.5)})) == [name]
    with pytest.raises(SceneError, match="a name must be a string, got int"):
        Scene({3: Sensor(1)})  # type: ignore[dict-item]


@pytest.mark.parametrize("value", [1e12 * 1.0000001, -1e13, 1e308, 10**400, float("nan")])
def test_a_value_beyond_the_magnitude_is_refused(value: float) -> None:
    with pytest.raises(SceneError, match=r"^s: percept 'Red' attribute 'x': expected a finite"):
        Scene.from_json({"Red": {"size": 1, "x": value, "y": 1}}, where="s")
    with pytest.raises(SceneError, match="within ±1e\\+12"):
        Sensor(value)
    assert Sensor(1e12).value == 1e12 and Blob(0, -1e12, 1e12).x == -1e12


def test_loads_applies_the_file_limits() -> None:
    with pytest.raises(SceneError, match=r"^s: nested more than 64 levels deep"):
        Scene.loads("[" * 5000 + "]" * 5000, where="s")
    with pytest.raises(SceneError, match=r"^s: NaN is not a number sbl accepts"):
        Scene.loads('{"range": {"value": NaN}}', where="s")
    with pytest.raises(SceneError, match=r"^s: an integer of 500 digits"):
        Scene.loads('{"range": {"value": ' + "9" * 500 + "}}", where="s")


names = st.text(max_size=8) | st.sampled_from(["Red", "\ud800", "a\nb", "x" * 65])
values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(),
    st.text(max_size=4),
    st.sampled_from([1e308, 1e12, -1e12, 1e13, 0.0]),
)
attributes = st.dictionaries(
    st.sampled_from(["size", "x", "y", "value", "hue"]) | st.text(max_size=3), values, max_size=4
)
raw_scenes = st.one_of(
    st.dictionaries(names, attributes | values, max_size=4),
    st.lists(values, max_size=3),
    values,
)


@settings(max_examples=50)
@given(raw=raw_scenes)
def test_fuzz_scenes_from_arbitrary_json(raw: Any) -> None:
    try:
        scene = Scene.from_json(raw, where="s")
    except SceneError as exc:
        assert str(exc).startswith("s: ") and "\n" not in str(exc)
        str(exc).encode("utf-8")
        return
    assert Scene.loads(scene.dumps()) == scene
    assert all(name_problem(name) is None for name in scene)
    json.dumps(scene.to_json(), allow_nan=False).encode("utf-8")


@settings(max_examples=50)
@given(text=st.text(max_size=60))
def test_fuzz_scenes_from_arbitrary_text(text: str) -> None:
    try:
        Scene.loads(text, where="s")
    except SceneError as exc:
        assert str(exc).startswith("s: ")
