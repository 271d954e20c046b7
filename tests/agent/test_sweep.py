"""The sweep's footing: full turns that a wall cannot fake, probed turns, the fewest turns."""

from __future__ import annotations

import itertools
from typing import cast

from hypothesis import given
from hypothesis import strategies as st

from sbl.agent import build_agent
from sbl.agent.explorers import SweepExplorer, _fewest_turns
from sbl.agent.homing import PanoramaHoming
from sbl.agent.motion import ActionEffect, ActionRoles, full_turn, stalled
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales
from sbl.runner import TrialSpec, run_trial

SIX_ACTIONS = ArenaConfig.from_mapping(
    {"actions": ["forward", "backward", "left", "right", "left-big", "right-big"]},
    source="six actions",
)


def test_a_step_pressed_against_a_wall_is_no_full_turn() -> None:
    # Driven into a wall, the range sensor's jitter still changes the view a little each step:
    # far from the first view, every later one alike. A turn changes the view every time.
    env = ArenaEnv()
    _, info = env.reset(seed=0)
    views, scales = [info["scene"]], FeatureScales()
    for _ in range(14):
        _, _, _, _, info = env.step(env.action_names.index("forward"))
        views.append(info["scene"])
    for view in views:
        scales.observe(view)
    assert full_turn(views, scales) is None
    assert stalled(views, scales)
    turning = [info["scene"]]
    for _ in range(14):
        _, _, _, _, info = env.step(env.action_names.index("left"))
        turning.append(info["scene"])
    for view in turning:
        scales.observe(view)
    assert not stalled(turning, scales)


def test_a_turns_run_goes_on_through_two_views_a_wall_fills_and_ends_at_a_third() -> None:
    roles, scales = ActionRoles(), FeatureScales()
    roles.effects["spin"] = ActionEffect(shifts=[0.2] * 9, growths=[0.0] * 9, samples=9)
    roles.effects["go"] = ActionEffect(shifts=[0.0] * 9, growths=[0.3] * 9, samples=9)
    views = [Scene({"Red": Blob(100.0, 10.0 * i, 20.0), "range": Sensor(0.5)}) for i in range(3)]
    for view in views:
        scales.observe(view)
    for before, after in itertools.pairwise(views):
        roles.observe(before, "spin", after, scales, True)
    assert len(roles.run_views) == 3
    wall = views[-1]
    roles.observe(wall, "spin", wall, scales, False)
    roles.observe(wall, "spin", wall, scales, False)
    assert (roles.run_action, len(roles.run_views)) == ("spin", 5)
    roles.observe(wall, "spin", wall, scales, False)
    assert (roles.run_action, roles.run_views) == (None, [])
    roles.observe(views[0], "go", views[1], scales, True)
    roles.observe(views[1], "go", views[1], scales, False)  # a step blocked: ends its run at once
    assert roles.run_action is None


@given(
    st.dictionaries(
        st.sampled_from(["a", "b", "c", "d"]), st.integers(-5, 5), min_size=1, max_size=4
    ),
    st.integers(-30, 30),
)
def test_the_fewest_turns_add_up_to_the_turn_wanted(units: dict[str, int], wanted: int) -> None:
    period = 12
    path = _fewest_turns(units, wanted, period)
    moves = [u for u in units.values() if u % period]
    reachable = {0}
    for _ in range(period):
        reachable |= {(r + u) % period for r in reachable for u in moves}
    if wanted % period not in reachable:
        assert path == []
        return
    assert sum(units[a] for a in path) % period == wanted % period
    shortest = next(
        n
        for n in range(period + 1)
        if any(
            sum(c) % period == wanted % period
            for c in itertools.combinations_with_replacement(moves, n)
        )
    )
    assert len(path) == shortest


def test_the_sweep_learns_which_turns_are_the_fine_ones_where_there_are_two_sizes() -> None:
    # A turn as wide as the camera's field of view keeps no blob in sight, so its blob shift
    # says little of its size. Probed against the scan's views, each turn is a whole number of
    # scan turns: the U-turns use a quarter of the full turn, whichever actions make it.
    for seed in (0, 1, 3):
        env = ArenaEnv(SIX_ACTIONS)
        agent = build_agent(env.action_names, seed=seed, preset="arena")
        run_trial(env, agent, TrialSpec(max_actions=60, seed=seed))
        sweep = cast(SweepExplorer, agent.parts["explorer"])
        assert sweep._frozen_period == 12
        units = {action: abs(u) for action, u in sweep._units.items()}
        assert units == {"left": 1, "right": 1, "left-big": 2, "right-big": 2}
        assert sweep._units["left"] == -sweep._units["right"]
        assert sweep._units["left-big"] == 2 * sweep._units["left"]


def test_a_place_found_before_a_full_turn_was_known_is_searched_for_not_planned_to() -> None:
    env = ArenaEnv()
    _, info = env.reset(seed=0)
    agent = build_agent(env.action_names, seed=0, preset="arena")
    source, scene = cast(PanoramaHoming, agent.parts["hidden_goal"]), info["scene"]
    agent.scales.observe(scene)
    source.begin_trial(None)
    source.signal(agent, scene)  # found, with no panorama taken
    source.retarget(agent)
    assert source.targets(agent) is not None  # no full turn known: head for its views
    agent.roles.effects["left"] = ActionEffect(shifts=[0.15] * 9, growths=[0.0] * 9, samples=9)
    agent.roles.effects["right"] = ActionEffect(shifts=[-0.15] * 9, growths=[0.0] * 9, samples=9)
    agent.roles.periods["left"], agent.roles.evidence["left"] = 12, 3
    assert source.targets(agent) is None  # a panorama can be taken: the sweep finds it again
