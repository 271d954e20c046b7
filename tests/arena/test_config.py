"""ArenaConfig: defaults from SPEC §13, files, and one-line errors that name the key."""

import json
from pathlib import Path

import pytest

from sbl.arena.config import ArenaConfig, CameraConfig, PlatformConfig
from sbl.errors import ConfigError


def test_defaults_follow_the_spec() -> None:
    config = ArenaConfig()
    assert (config.camera.width, config.camera.height, config.camera.fov_deg) == (64, 48, 60.0)
    assert config.robot.turn_deg == 30.0
    assert config.robot.step == pytest.approx(0.2)
    assert config.noise.slip == pytest.approx(0.05)
    assert config.arena.size == 2.0
    assert config.range_sensor.max_range == 1.0
    assert config.actions == ("forward", "backward", "left", "right")
    assert config.colour_names == ("Red", "Green", "Blue", "Yellow", "White")


def test_toml_file(tmp_path: Path) -> None:
    path = tmp_path / "arena.toml"
    path.write_text(
        'actions = ["forward", "left", "right", "stay"]\n'
        "platform = false\n"
        "[camera]\nwidth = 32\nheight = 24\n"
        '[arena]\nwalls = ["orange", "purple", "cyan", "magenta"]\nfloor = "grey"\n',
        encoding="utf-8",
    )
    config = ArenaConfig.from_file(path)
    assert config.camera == CameraConfig(width=32, height=24)
    assert config.platform is None
    assert config.actions == ("forward", "left", "right", "stay")
    assert config.colour_names == ("Orange", "Purple", "Cyan", "Magenta", "Grey")


def test_json_file(tmp_path: Path) -> None:
    path = tmp_path / "arena.json"
    path.write_text(json.dumps({"platform": {"x": 0.4, "radius": 0.2}, "noise": {"slip": 0}}))
    config = ArenaConfig.from_file(path)
    assert config.platform == PlatformConfig(x=0.4, y=1.5, radius=0.2)
    assert config.noise.slip == 0.0


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        ({"camera": {"width": "abc"}}, "arena.toml: camera.width: expected an integer, got 'abc'"),
        ({"camera": {"widht": 3}}, "arena.toml: camera.widht: unknown key"),
        ({"cameras": {}}, "arena.toml: cameras: unknown key"),
        ({"robot": {"step": True}}, "arena.toml: robot.step: expected a number, got True"),
        ({"robot": {"step": -0.1}}, "arena.toml: robot.step: must be positive"),
        (
            {"arena": {"walls": ["red", "red", "blue", "yellow"]}},
            "arena.toml: arena.walls: two walls have the colour 'red'",
        ),
        ({"arena": {"walls": ["red", "green"]}}, "arena.toml: arena.walls: expected 4 colours"),
        ({"arena": {"floor": "mauve"}}, "arena.toml: arena.floor: unknown colour 'mauve'"),
        ({"arena": {"floor": "red"}}, "arena.toml: arena.floor: the floor has the colour"),
        ({"platform": {"x": 2.5}}, "arena.toml: platform.x: the platform is outside the arena"),
        ({"start": {"y": 0.05}}, "arena.toml: start.y: the robot does not fit there"),
        ({"actions": ["forward", "jump"]}, "arena.toml: actions: unknown action 'jump'"),
        ({"actions": "forward"}, "arena.toml: actions: expected a list of strings"),
        ({"actions": []}, "arena.toml: actions: expected at least one action"),
        ({"noise": {"misclassify": 2}}, "arena.toml: noise.misclassify: must be a fraction"),
        ({"camera": {"fov_deg": 200}}, "arena.toml: camera.fov_deg: must be between 0 and 180"),
        ({"camera": 5}, "arena.toml: camera: expected a table of settings"),
    ],
)
def test_errors_name_the_key(raw: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        ArenaConfig.from_mapping(raw, source="arena.toml")
    text = str(caught.value)
    assert text.startswith(message)
    assert "\n" not in text


def test_python_construction_is_validated() -> None:
    with pytest.raises(ConfigError, match=r"^platform\.y: the platform is outside"):
        ArenaConfig(platform=PlatformConfig(x=1.0, y=-1.0))


def test_bad_files(tmp_path: Path) -> None:
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[camera\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"bad\.toml: not valid TOML"):
        ArenaConfig.from_file(bad_toml)
    with pytest.raises(ConfigError, match="cannot read"):
        ArenaConfig.from_file(tmp_path / "missing.toml")
    other = tmp_path / "arena.yaml"
    other.write_text("", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"expected a \.toml or \.json file"):
        ArenaConfig.from_file(other)


def test_python_construction_checks_types() -> None:
    with pytest.raises(ConfigError, match=r"^camera\.width: expected an integer, got 'abc'"):
        ArenaConfig(camera=CameraConfig(width="abc"))  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"^actions: expected a tuple"):
        ArenaConfig(actions=["forward"])  # type: ignore[arg-type]
