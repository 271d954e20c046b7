"""The overhead view and the matplotlib helper."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from sbl.arena.config import NAMED_COLOURS, ArenaConfig
from sbl.arena.env import ArenaEnv
from sbl.arena.motion import Pose
from sbl.arena.topdown import draw_arena, topdown_image


def test_topdown_image_shows_walls_robot_platform_and_trace() -> None:
    config = ArenaConfig()
    image = topdown_image(config, Pose(1.0, 1.0, 0.0), [(0.5, 0.5), (0.9, 0.9)], (1.5, 1.5, 0.15))
    assert image.shape == (200, 200, 3)
    assert tuple(image[0, 100]) == NAMED_COLOURS["red"]  # north on top
    assert tuple(image[100, -1]) == NAMED_COLOURS["green"]  # east on the right
    assert tuple(image[-1, 100]) == NAMED_COLOURS["blue"]
    assert tuple(image[100, 0]) == NAMED_COLOURS["yellow"]
    assert tuple(image[100, 95]) == (20, 20, 20)  # the robot's body, just west of centre
    assert tuple(image[51, 148]) == (170, 170, 170)  # the platform, north-east
    trace_pixels = np.all(image == (90, 90, 230), axis=2)
    assert trace_pixels.sum() > 10


def test_env_renders_the_topdown_view() -> None:
    env = ArenaEnv(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(0)
    frame = env.render()
    assert frame is not None
    assert frame.shape == (200, 200, 3)
    assert len(env.trace) == 6


def test_draw_arena_draws_traces_and_platforms() -> None:
    figure, ax = plt.subplots()
    draw_arena(
        ax,
        ArenaConfig(),
        traces=[[(0.5, 0.5), (1.0, 1.2)], [(0.3, 1.7), (1.4, 1.4), (1.5, 1.5)]],
        platforms=[(1.5, 1.5, 0.15)],
        labels=["trial 1", "trial 2"],
    )
    assert len(ax.patches) == 1
    assert len(ax.lines) == 4 + 3 * 2  # four walls, then line, start and end of each trace
    assert ax.get_legend() is not None
    plt.close(figure)


def test_a_labelled_trace_picture_has_units_and_a_legend_beside_the_arena() -> None:
    figure, ax = plt.subplots(figsize=(5, 5))
    draw_arena(
        ax,
        ArenaConfig(),
        traces=[[(0.5, 0.5), (1.0, 1.2)], [(0.3, 1.7), (1.5, 1.5)]],
        platforms=[(1.5, 1.5, 0.15)],
        labels=["trial 1: 1 actions", "trial 2: 1 actions"],
    )
    assert ax.get_xlabel() == "x (m, west to east)"
    assert ax.get_ylabel() == "y (m, south to north)"
    legend = ax.get_legend()
    assert legend is not None
    texts = [text.get_text() for text in legend.get_texts()]
    trials = ["trial 1: 1 actions", "trial 2: 1 actions"]
    assert texts == [*trials, "start", "end", "platform (goal signal)"]
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]
    box, arena = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
    assert box.y1 < arena.y0  # wholly below the arena
    plt.close(figure)


def test_a_long_trace_is_drawn_as_lines_of_bounded_length() -> None:
    # Agg's memory grows with a drawn line's length (issue 32): a long run's trace is cut into
    # lines of at most LINE_LENGTH arena sides, each starting where the last ended, one colour.
    from sbl.arena.topdown import LINE_LENGTH

    config = ArenaConfig()
    side = config.arena.size
    corners = [(0.2, 0.2), (side - 0.2, 0.2)] * int(3 * LINE_LENGTH / (side - 0.4))
    short = [(0.2, 0.2), (1.0, 1.0), (1.5, 0.5)]
    figure, ax = plt.subplots()
    draw_arena(ax, config, traces=[corners, short], labels=["long", "short"])
    lines = [line for line in ax.get_lines() if len(np.asarray(line.get_xdata())) > 1]
    lines = lines[4:]  # the four walls
    longest = LINE_LENGTH * side
    pieces = [line for line in lines if line.get_color() == lines[0].get_color()]
    assert len(pieces) >= 3
    for piece in pieces:
        xy = piece.get_xydata()
        assert np.hypot(*np.diff(xy, axis=0).T).sum() <= longest + 1e-9
    parts = [np.asarray(p.get_xydata()) for p in pieces]
    joined = np.concatenate([parts[0], *(part[1:] for part in parts[1:])])
    assert np.array_equal(joined, np.asarray(corners))  # no point lost, none doubled
    assert pieces[0].get_label() == "long"
    assert all(str(p.get_label()).startswith("_") for p in pieces[1:])  # one legend entry
    others = [line for line in lines if line.get_color() != lines[0].get_color()]
    assert len(others) == 1 and len(np.asarray(others[0].get_xdata())) == 3  # one line
    plt.close(figure)


def test_homing_steps_are_one_collection_a_trial() -> None:
    # A line artist a step took kilobytes each (issue 32): a trial's homing steps are one
    # collection of segments, however many.
    from matplotlib.collections import LineCollection

    steps = [(0.1 * (k % 10), 0.5, 0.1 * (k % 10) + 0.05, 0.55) for k in range(5000)]
    figure, ax = plt.subplots()
    draw_arena(ax, ArenaConfig(), traces=[[(0.5, 0.5), (1.0, 1.0)]], homing=[steps], labels=["t"])
    collections = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(collections) == 1
    assert len(collections[0].get_segments()) == 5000
    assert len(ax.get_lines()) < 10
    legend = ax.get_legend()
    assert legend is not None
    assert "homing steps" in [text.get_text() for text in legend.get_texts()]
    plt.close(figure)
