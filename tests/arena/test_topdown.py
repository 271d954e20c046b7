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
