"""A colour class found in images is named after the nearest colour of a table a person knows.

The table is matplotlib's CSS4 colours, with the arena's own wall and floor colours named as the
arena names them; two classes never share a name, and ``--palette`` still names them outright.
"""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.colors import CSS4_COLORS

from sbl import adapters
from sbl.adapters import (
    SceneAdapter,
    camel_case,
    colour_name,
    discover_palette,
    named_colours,
    palette_from_counts,
)
from sbl.arena.config import NAMED_COLOURS, percept_name
from sbl.cli import main
from sbl.percepts import name_problem
from sbl.runlog import read_log

CAMEL = re.compile(r"[A-Z][a-z]+(?:[A-Z][a-z]+)*")
rgbs = st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255))


def code(rgb: tuple[int, int, int]) -> int:
    return (rgb[0] << 16) | (rgb[1] << 8) | rgb[2]


def test_every_css4_name_is_written_in_its_own_words() -> None:
    words = {name: camel_case(name) for name in CSS4_COLORS}
    assert all(CAMEL.fullmatch(w) and w.lower() == name for name, w in words.items())
    assert words["darkslategrey"] == "DarkSlateGrey"
    assert words["lightgoldenrodyellow"] == "LightGoldenrodYellow"
    assert words["mediumvioletred"] == "MediumVioletRed"
    # Every name a colour may get is a valid percept name, CamelCase as the arena's are.
    names = {name for name, _ in named_colours()}
    assert all(CAMEL.fullmatch(n) and name_problem(n) is None for n in names)
    assert not any("Gray" in n for n in names)  # one spelling: grey, as DarkGrey was
    assert len(names) == 148 - 7  # CSS4's names less the seven "gray" spellings


def test_the_arenas_colours_are_named_as_the_arena_names_them() -> None:
    for colour, rgb in NAMED_COLOURS.items():
        assert colour_name(rgb) == percept_name(colour)
    # The arena's red is Red (it was #dc2828); its white is White, not CSS4's WhiteSmoke,
    # which is the same colour; pure CSS4 colours get their own names.
    assert colour_name((220, 40, 40)) == "Red"
    assert colour_name((245, 245, 245)) == "White"
    assert colour_name((255, 0, 0)) == "Red" and colour_name((0, 255, 255)) == "Cyan"
    assert colour_name((64, 224, 208)) == "Turquoise"
    assert colour_name((255, 99, 71)) == "Tomato"
    assert colour_name((221, 41, 39)) == "Red"  # a level or two off, as a JPEG frame has it


@settings(max_examples=200, deadline=None)
@given(rgbs)
def test_any_colour_gets_the_name_of_its_nearest_named_colour(rgb: tuple[int, int, int]) -> None:
    name = colour_name(rgb)
    assert CAMEL.fullmatch(name) and name_problem(name) is None
    nearest = min(
        sum((a - b) ** 2 for a, b in zip(c, rgb, strict=True)) for _, c in named_colours()
    )
    assert any(
        n == name and sum((a - b) ** 2 for a, b in zip(c, rgb, strict=True)) == nearest
        for n, c in named_colours()
    )


@settings(max_examples=100, deadline=None)
@given(st.dictionaries(rgbs, st.integers(1, 10_000), min_size=1, max_size=12))
def test_two_classes_never_share_a_name(counts: dict[tuple[int, int, int], int]) -> None:
    palette = palette_from_counts({code(rgb): n for rgb, n in counts.items()}, max_colours=12)
    assert len(palette) == len(counts)  # few colours: each a class
    assert all(name_problem(name) is None for name in palette)
    # Each is named after its nearest colour, the second and later of one name with a suffix.
    for name, rgb in palette.items():
        assert name.split("-")[0] == colour_name(rgb)


def test_a_second_class_of_one_name_gets_a_suffix() -> None:
    reds = {code((220, 40, 40)): 500, code((230, 30, 30)): 300, code((210, 45, 45)): 100}
    assert palette_from_counts(reds) == {
        "Red": (220, 40, 40),
        "Red-2": (230, 30, 30),
        "Red-3": (210, 45, 45),
    }
    assert colour_name((220, 40, 40), taken=["Red", "Red-2"]) == "Red-3"


def test_a_given_palette_still_names_the_classes() -> None:
    pytest.importorskip("minigrid", reason="pip install -e '.[minigrid]'")
    env = SceneAdapter(gym.make("MiniGrid-Empty-6x6-v0"), {"Floor": "#010000", "Goal": "#080100"})
    assert env.palette == {"Floor": (1, 0, 0), "Goal": (8, 1, 0)}


def test_minigrids_images_get_names_a_person_can_read() -> None:
    minigrid = pytest.importorskip("minigrid", reason="pip install -e '.[minigrid]'")
    # Grid codes keep MiniGrid's own names (its object table): already readable.
    assert discover_palette(gym.make("MiniGrid-Empty-6x6-v0")) == {
        "Wall": (2, 5, 0),
        "Empty": (1, 0, 0),
        "Goal": (8, 1, 0),
    }
    # Rendered pixels are named by colour: the goal's lightened green and the agent's red,
    # once #4cff4c and #ff4c4c, are LimeGreen and Tomato; the greys are greys.
    found = discover_palette(
        minigrid.wrappers.RGBImgPartialObsWrapper(gym.make("MiniGrid-Empty-6x6-v0"))
    )
    assert found["LimeGreen"] == (76, 255, 76) and found["Tomato"] == (255, 76, 76)
    assert all(CAMEL.fullmatch(name) for name in found)
    assert {name for name in found if name not in ("LimeGreen", "Tomato")} <= {
        "Grey",
        "DimGrey",
        "DarkSlateGrey",
    }


def test_the_arena_names_its_percepts_from_its_config_not_by_looking(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # `sbl run` in the arena never names a colour by the table: its runs are as they were.
    def refused() -> None:
        raise AssertionError("the arena's run looked its colours up")

    monkeypatch.setattr(adapters, "named_colours", refused)
    out = tmp_path / "run"
    main(["run", "--trials", "1", "--max-actions", "5", "--out", str(out), "--json"])
    names = {name for entry in read_log(out / "log.jsonl") for name in entry.scene}
    assert names <= {"Red", "Green", "Blue", "Yellow", "White", "range"}
