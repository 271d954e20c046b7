"""The ``routes`` goal source: shortest routes through scenes seen before, where scenes repeat."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from sbl.agent import build_agent
from sbl.agent.routes import Routes, RouteSettings, scene_key
from sbl.percepts import Blob, Scene


def cell(k: int, heading: int = 0) -> Scene:
    """The view in cell ``k`` of a corridor facing ``heading``: the same view every time."""
    return Scene({"Red": Blob(10.0 + k, float(heading), 0.0)})


class _Context:
    actions = ("back", "on", "turn")


def _walk(source: Routes, steps: list[tuple[Scene, str, Scene]]) -> None:
    context: Any = _Context()
    for before, action, after in steps:
        source.transition(context, before, action, after)


def test_equal_scenes_have_equal_keys_and_others_differ() -> None:
    assert scene_key(cell(3)) == scene_key(cell(3))
    assert len({scene_key(cell(k, h)) for k in range(20) for h in range(4)}) == 80


def test_the_route_to_the_goal_is_the_shortest_through_the_scenes_seen() -> None:
    source = Routes(RouteSettings(), np.random.default_rng(0))
    source.begin_trial(None)
    context: Any = _Context()
    # A corridor of 6 cells walked back and forth: "on" moves up a cell, "back" down one.
    walk = [(cell(k), "on", cell(k + 1)) for k in range(5)] * 3
    walk += [(cell(k + 1), "back", cell(k)) for k in range(5)] * 3
    _walk(source, walk)
    source.signal(context, cell(5))
    assert source.steer(context, cell(0)) == "on"
    assert source.steer(context, cell(4)) == "on"


def test_a_goal_scene_reached_without_the_signal_is_dropped() -> None:
    source = Routes(RouteSettings(), np.random.default_rng(0))
    source.begin_trial(None)
    context: Any = _Context()
    _walk(source, [(cell(k), "on", cell(k + 1)) for k in range(5)] * 5)
    source.signal(context, cell(5))
    assert source.state()["goal_keys"] == [scene_key(cell(5))]
    source.check(context, cell(5))
    assert source.state()["goal_keys"] == []


def test_where_scenes_never_repeat_it_leaves_the_robot_to_the_planner() -> None:
    source = Routes(RouteSettings(), np.random.default_rng(0))
    source.begin_trial(None)
    context: Any = _Context()
    _walk(source, [(cell(k), "on", cell(k + 1)) for k in range(100)])
    source.signal(context, cell(100))
    assert source.steer(context, cell(0)) is None


def test_a_scene_where_an_action_led_to_two_scenes_is_not_routed_through() -> None:
    source = Routes(RouteSettings(), np.random.default_rng(0))
    source.begin_trial(None)
    context: Any = _Context()
    walk = [(cell(k), "on", cell(k + 1)) for k in range(5)] * 5
    walk.append((cell(2), "on", cell(9)))  # cell 2 looks like two places: its edges lie
    _walk(source, walk)
    source.signal(context, cell(5))
    assert source.steer(context, cell(2)) is None
    # From cell 0 the only known way to the goal passes cell 2: no route, the search instead
    # (an untried action: "on" leads to a cell seen in this trial).
    assert source.steer(context, cell(0)) in ("back", "turn")


def test_the_graph_stops_growing_at_its_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("sbl.agent.routes.MAX_NODES", 10)
    source = Routes(RouteSettings(), np.random.default_rng(0))
    _walk(source, [(cell(k), "on", cell(k + 1)) for k in range(50)])
    assert len(source.state()["edges"]) == 10
    assert len(source.state()["seen"]) <= 10


def test_minigrid_later_trials_take_the_shortest_route() -> None:
    """Empty-6x6 (a fixed start and goal, 7 actions apart): after trial 1, trials take about 7."""
    pytest.importorskip("minigrid", reason="pip install -e '.[minigrid]'")
    from sbl.adapters import SceneAdapter, make_env
    from sbl.runner import run_trial

    actions = []
    for seed in range(3):
        env = SceneAdapter(make_env("MiniGrid-Empty-6x6-v0"), actions=("left", "right", "forward"))
        agent = build_agent(env.get_wrapper_attr("action_names"), seed=seed, preset="general")
        results = [
            run_trial(env, agent, max_actions=500, seed=seed if k == 0 else None) for k in range(4)
        ]
        env.close()
        assert results[0].reached
        actions += [r.actions for r in results[1:] if r.reached]
    assert len(actions) == 9
    assert max(actions) <= 14, actions
