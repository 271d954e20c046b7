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


# -- issue 12: files that are not what they claim, one ConfigError naming the file (and key) -----


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("bad.toml", b"[arena]\nsize = 2.0\n# \xff\n", "the config is not UTF-8 text"),
        ("bad.json", b'{"arena": {"floor": "\xc3"}}', "the config is not UTF-8 text"),
        ("deep.toml", ("x = " + "[" * 5000 + "]" * 5000).encode(), "nested more than 64"),
        ("inline.toml", ("x = " + "{a = " * 3000 + "1" + "}" * 3000).encode(), "nested more"),
        ("dotted.toml", ("[" + ".".join(["a"] * 3000) + "]\n").encode(), "a: nested more"),
        ("deep.json", ('{"x": ' + "[" * 5000 + "]" * 5000 + "}").encode(), "nested more"),
        ("big.toml", b"[camera]\nwidth = " + b"9" * 5000, "an integer of thousands of digits"),
        ("big45.toml", b"[camera]\nwidth = " + b"9" * 45, "camera.width: an integer of more"),
        ("big.json", b'{"camera": {"width": ' + b"9" * 5000 + b"}}", "an integer of 5000 digits"),
        ("huge.toml", b"[arena]\nsize = 1e308\n", "arena.size: the number 1e+308 is beyond"),
        ("huge.json", b'{"robot": {"step": -1e308}}', "the number -1e308 is beyond"),
        ("nan.toml", b"[robot]\nstep = nan\n", "robot.step: expected a finite number"),
        ("nan.json", b'{"robot": {"step": NaN}}', "NaN is not a number sbl accepts"),
        ("list.json", b"[1, 2]", "expected a table of settings at the top level"),
    ],
)
def test_files_that_are_not_what_they_claim(
    tmp_path: Path, name: str, content: bytes, message: str
) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ConfigError) as caught:
        ArenaConfig.from_file(path)
    text = str(caught.value)
    assert text.startswith(f"{path}: ")
    assert message in text
    assert "\n" not in text and len(text) < 300


def test_deep_python_mappings_and_huge_python_values_are_one_line() -> None:
    deep: object = 1
    for _ in range(3000):
        deep = [deep]
    with pytest.raises(ConfigError, match=r"^config: actions: nested more than 64"):
        ArenaConfig.from_mapping({"actions": deep})
    with pytest.raises(ConfigError, match=r"^camera\.width: must be 2 to 4096 pixels, got an int"):
        ArenaConfig(camera=CameraConfig(width=10**5000))
    with pytest.raises(ConfigError, match=r"^config: camera\.width: expected an integer, got '"):
        ArenaConfig.from_mapping({"camera": {"width": "x" * 10_000}})
    with pytest.raises(ConfigError) as error:
        ArenaConfig.from_mapping({"camera": {"width": "x" * 10**4}})
    assert len(str(error.value)) < 200


# -- issue 12: worlds that validate but could not be run now fail validation -----------------------


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        ({"arena": {"size": 0.05}}, "arena.size: must be 0.1 to 10 metres, got 0.05"),
        ({"arena": {"size": 100}}, "arena.size: must be 0.1 to 10 metres, got 100"),
        ({"arena": {"size": 1e12}}, "arena.size: must be 0.1 to 10 metres"),
        (
            {"arena": {"size": 0.3}, "start": {"x": 0.15, "y": 0.15}},
            "robot.radius: must be at most arena.size / 4 (0.075), got 0.1",
        ),
        ({"camera": {"width": 10**17}}, "camera.width: must be 2 to 4096 pixels"),
        ({"camera": {"height": 1}}, "camera.height: must be 2 to 4096 pixels, got 1"),
        (
            {"camera": {"width": 4096, "height": 4096}},
            "camera.width: a 4096×4096 image has 16,777,216 pixels (at most",
        ),
        ({"camera": {"min_blob_pixels": 4000}}, "camera.min_blob_pixels: must be 1 to the image's"),
        ({"camera": {"min_blob_pixels": 0}}, "camera.min_blob_pixels: must be 1 to"),
        ({"robot": {"step": 1e6}}, "robot.step: must be at most 10, got 1e+06"),
        ({"robot": {"turn_deg": 720}}, "robot.turn_deg: must be at most 360, got 720"),
        ({"noise": {"slip": 2}}, "noise.slip: must be at most 1, got 2"),
        ({"noise": {"range": 1e11}}, "noise.range: must be at most 10"),
        ({"arena": {"wall_height": 1e11}}, "arena.wall_height: must be at most 10"),
        ({"range_sensor": {"max_range": 11}}, "range_sensor.max_range: must be at most 10"),
        ({"platform": {"radius": 1e9}}, "platform.radius: must be at most 10"),
        ({"start": {"heading_deg": 1e11}}, "start.heading_deg: must be in [-360, 360]"),
    ],
)
def test_limits_are_stated_and_checked(raw: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        ArenaConfig.from_mapping(raw, source="arena.toml")
    assert str(caught.value).startswith(f"arena.toml: {message}")


def test_the_limits_themselves_are_valid_and_run() -> None:
    from sbl.arena.config import (
        MAX_ARENA_SIZE,
        MAX_CAMERA_PIXELS,
        MIN_ARENA_RADII,
        MIN_ARENA_SIZE,
    )
    from sbl.arena.env import ArenaEnv

    assert MAX_CAMERA_PIXELS >= 1280 * 720
    ArenaConfig.from_mapping({"arena": {"size": MAX_ARENA_SIZE}})
    small = MIN_ARENA_SIZE
    radius = small / MIN_ARENA_RADII
    config = ArenaConfig.from_mapping(
        {
            "arena": {"size": small},
            "robot": {"radius": radius},
            "start": {"x": small / 2, "y": small / 2},
            "platform": {"x": small / 2, "y": small / 2, "radius": radius},
        }
    )
    wide = ArenaConfig.from_mapping({"camera": {"width": 1280, "height": 720}})
    for world in (config, wide):
        env = ArenaEnv(world)
        env.reset(seed=0)
        env.step(0)


def test_an_arena_of_four_robot_radii_runs_every_trial() -> None:
    # Issue 12: 0.35 m with a 0.1 m robot validated, then the second trial's start was drawn
    # from an empty range (numpy: high - low < 0). Four radii is the least that now validates.
    from sbl.session import run_session

    config = ArenaConfig.from_mapping(
        {"arena": {"size": 0.4}, "start": {"x": 0.2, "y": 0.2}, "platform": {"x": 0.3, "y": 0.3}}
    )
    result = run_session(config=config, trials=3, max_actions=3, seed=1)
    assert len(result.trials) == 3
