# mypy: disable-error-code="arg-type, union-attr, assignment, attr-defined, unused-ignore"
"""The agent's parts: conformance of every planner, a planner of a test's own, goal sources
stepped by script, each part's round trip, and an agent that resumes exactly from its state."""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import subprocess
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sbl.agent import (
    EXPLORERS,
    GOAL_SOURCES,
    PLANNERS,
    AgentContext,
    SblAgent,
    build_agent,
    register_explorer,
    register_planner,
    with_overrides,
)
from sbl.agent.explorers import SweepExplorer, _SweepState
from sbl.agent.goal_sources import PlacesSettings, RememberedPlaces
from sbl.agent.motion import ActionRoles
from sbl.agent.parts import Info, Planner, Registry, Targets
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.errors import ConfigError, ModelError
from sbl.learner import Learner
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales
from sbl.runner import TrialSpec, run_trial

ACTIONS = ("forward", "backward", "left", "right")


def cell(k: int) -> Scene:
    """Cell ``k`` of a corridor: forward makes the red wall grow and shift, the range fall."""
    return Scene({"Red": Blob(100.0 * 3**k, 10.0 + 12.0 * k, 24.0), "range": Sensor(2.0 - 0.4 * k)})


def corridor_learner() -> SblAgent:
    """An agent whose model learned the corridor: forward goes one cell on, backward one back."""
    agent = build_agent(ACTIONS, seed=0, explorer={"random": {"rate": 0.0}})
    agent.begin_trial(cell(0), {}, cell(3))
    for k in range(3):
        for before, action, after in [(k, "forward", k + 1), (k + 1, "backward", k)] * 3:
            agent.observe(cell(before), action, cell(after), 0.0, {})
    assert agent.learner.rules
    return agent


# -- every planner -------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_planner_heads_the_known_way_on_a_hand_built_model(name: str) -> None:
    agent = corridor_learner()
    planner = PLANNERS[name](PLANNERS[name].Settings(), np.random.default_rng(0))
    planner.begin_trial()
    assert planner.choose(agent, cell(1), [cell(3)], {}) == "forward"
    planner.drop()
    assert planner.choose(agent, cell(3), [cell(1)], {}) == "backward"


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_planner_offers_nothing_without_rules(name: str) -> None:
    agent = build_agent(ACTIONS, seed=0)
    agent.begin_trial(cell(0), {}, cell(3))
    planner = PLANNERS[name](PLANNERS[name].Settings(), np.random.default_rng(0))
    planner.begin_trial()
    assert planner.choose(agent, cell(1), [cell(3)], {}) is None


def planner_choices(name: str, seed: int) -> list[str | None]:
    """The choices of planner ``name`` over the corridor, with a generator seeded ``seed``."""
    agent = corridor_learner()
    planner = PLANNERS[name](PLANNERS[name].Settings(), np.random.default_rng(seed))
    planner.begin_trial()
    out = []
    for k in (0, 1, 2, 3, 2, 1):
        out.append(planner.choose(agent, cell(k), [cell(3 - k % 2)], {}))
        planner.drop()
    return out


_CHOICES_IN_A_PROCESS = """
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("parts_test", sys.argv[1])
module = sys.modules["parts_test"] = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
print(json.dumps(module.planner_choices(sys.argv[2], 4)))
"""


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_every_planner_is_deterministic_for_a_seed_across_processes(name: str) -> None:
    # Inside one process a planner that iterates a set of strings repeats itself; in processes
    # with other hash seeds it would not (the order of such a set is the hash seed's).
    runs = [
        subprocess.run(
            [sys.executable, "-c", _CHOICES_IN_A_PROCESS, __file__, name],
            env=os.environ | {"PYTHONHASHSEED": hash_seed},
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for hash_seed in ("1", "2")
    ]
    assert [json.loads(run) for run in runs] == [planner_choices(name, 4)] * 2


@dataclass(init=False, repr=False, eq=False)
class _Calls:
    calls: int = 0  # a field of the planner's state: saved and restored with no code


class AlwaysForward(_Calls, Planner):
    """A planner of this test's own: forward, whatever the model says."""

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        self.calls += 1
        return "forward"


@pytest.fixture
def forward_planner() -> Iterator[str]:
    register_planner("test-forward", AlwaysForward)
    yield "test-forward"
    PLANNERS.unregister("test-forward")


def test_a_planner_registered_by_a_test_runs_a_trial(forward_planner: str) -> None:
    env = ArenaEnv()
    agent = build_agent(
        env.action_names,
        seed=0,
        preset="arena",
        planner={"kind": forward_planner},
        explorer={"sweep": {"rate": 0.0}},
        goal={"visible": "shown"},  # the planner alone heads for the shown goal
    )
    result = run_trial(env, agent, max_actions=8, visible=True, seed=0)
    assert result.actions >= 1
    assert all(entry.action == "forward" for entry in result.log[:-1])
    assert agent.counters.planned == result.actions
    copy = SblAgent.from_json(json.loads(json.dumps(agent.to_json())))
    assert copy.to_json() == agent.to_json()  # its state went through from_state
    assert isinstance(copy.parts["planner"], AlwaysForward)
    assert copy.parts["planner"].calls == agent.parts["planner"].calls > 0


@dataclass(frozen=True, slots=True)
class StrideSettings:
    """The settings of this test's own planner."""

    stride: int = 1


class Striding(Planner):
    """A planner of this test's own that brings its own settings: ``stride`` forwards a choice."""

    Settings = StrideSettings

    def __init__(self, settings: StrideSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings = settings

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        return "forward" if self._settings.stride > 0 else None


def test_a_part_registered_from_python_brings_its_settings() -> None:
    from sbl.cli.agent_settings import agent_overrides, setting_keys

    register_planner("test-striding", Striding)
    try:
        assert "planner.test-striding.stride" in setting_keys()
        overrides = agent_overrides(
            build_agent(ACTIONS, seed=0).config,
            sets=["planner.kind=test-striding", "planner.test-striding.stride=3"],
        )
        agent = build_agent(ACTIONS, seed=0, **_sections(overrides))
        planner = agent.parts["planner"]
        assert isinstance(planner, Striding)
        assert planner._settings == StrideSettings(stride=3)  # its own settings, and only them
        copy = SblAgent.from_json(json.loads(json.dumps(agent.to_json())))
        assert copy.config == agent.config
        assert copy.to_json()["config"]["planner"]["test-striding"] == {"stride": 3}
        with pytest.raises(ConfigError, match=r"did you mean planner\.test-striding\.stride"):
            agent_overrides(agent.config, sets=["planner.test-striding.strides=2"])
    finally:
        PLANNERS.unregister("test-striding")


def _sections(overrides: Mapping[str, Any]) -> dict[str, Any]:
    # Dotted keys as build_agent's overrides by section: {"planner": {"kind": ...}}.
    nested: dict[str, Any] = {}
    for key, value in overrides.items():
        *heads, last = key.split(".")
        inner = nested
        for head in heads:
            inner = inner.setdefault(head, {})
        inner[last] = value
    return nested


def test_registering_checks_the_class_against_its_kind() -> None:
    class NoChoice:
        Settings = StrideSettings

    with pytest.raises(ConfigError, match=r"planner 'x': NoChoice has no begin_trial\(\)"):
        register_planner("x", NoChoice)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="expected a class"):
        register_planner("x", Striding(StrideSettings(), np.random.default_rng(0)))  # type: ignore[arg-type]

    class Unset(Striding):
        Settings = int

    with pytest.raises(ConfigError, match=r"Unset\.Settings: expected a dataclass"):
        register_planner("x", Unset)
    assert "x" not in PLANNERS


def test_an_installed_package_adds_parts_by_entry_point(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.metadata

    points = importlib.metadata.EntryPoints(
        [
            importlib.metadata.EntryPoint("striding", f"{__name__}:Striding", "sbl.test"),
            importlib.metadata.EntryPoint("broken", f"{__name__}:StrideSettings", "sbl.test"),
            importlib.metadata.EntryPoint("search", "nowhere:Shadowed", "sbl.test"),
        ]
    )
    monkeypatch.setattr(
        importlib.metadata,
        "entry_points",
        lambda group: points.select(group=group),  # type: ignore[attr-defined]
    )
    registry: Registry[Planner] = Registry(
        "planner", Planner, {"search": "sbl.agent.planners:SearchPlanner"}, "sbl.test"
    )
    assert sorted(registry) == ["broken", "search", "striding"]
    assert registry.get_part("striding") is Striding
    assert registry["search"].__name__ == "SearchPlanner"  # a built-in name wins
    with pytest.raises(ConfigError, match=r"planner 'broken' \(entry point .*has no begin_trial"):
        registry.get_part("broken")


def test_unknown_part_names_are_one_line_config_errors() -> None:
    with pytest.raises(ConfigError, match=r"planner.kind: unknown planner 'astar' \(known: "):
        build_agent(ACTIONS, seed=0, planner={"kind": "astar"})
    with pytest.raises(ConfigError, match="unknown setting 'depth'"):
        build_agent(ACTIONS, seed=0, planner={"depth": 2})  # the regression planner's own
    assert build_agent(ACTIONS, seed=0, planner={"regression": {"depth": 2}})
    with pytest.raises(ConfigError, match="unknown agent preset 'maze'"):
        build_agent(ACTIONS, seed=0, preset="maze")
    with pytest.raises(ConfigError, match=r"explorer\.random\.run: expected an integer from 1"):
        build_agent(ACTIONS, seed=0, explorer={"random": {"run": 0}})


def test_build_agent_presets_and_overrides() -> None:
    arena = build_agent(ACTIONS, seed=0, preset="arena")
    general = build_agent(ACTIONS, seed=0)
    assert arena.config.explorer.of("sweep").run == 8
    assert general.config.explorer.of("random").run == 1
    assert arena.config.planner.of("search").gain_counts_steps
    assert not general.config.planner.of("search").gain_counts_steps
    deep = build_agent(ACTIONS, seed=0, preset="arena", planner={"search": {"expansions": 7}})
    assert deep.config.planner.of("search").expansions == 7
    assert deep.config.planner.of("search").step_cost == arena.config.planner.of("search").step_cost
    dotted = with_overrides(arena.config, {"planner.search.expansions": 7})
    assert dotted == deep.config


# -- goal sources, stepped by script -------------------------------------------------------


class Context:
    """Just enough of an agent for a goal source: the corridor's percepts, counted requests."""

    actions = ACTIONS
    idle: frozenset[str] = frozenset()
    roles = ActionRoles()

    def __init__(self) -> None:
        self.learner = Learner()
        self.scales = FeatureScales()
        for k in range(5):
            self.scales.observe(cell(k))
        self.dropped = 0
        self.bursts: list[int] = []

    def controllable(self) -> set[str]:
        return {"Red", "range"}

    def predictor(self, info: Mapping[str, Any]) -> None:
        return None

    def drop_plan(self) -> None:
        self.dropped += 1

    def burst(self, actions: int) -> None:
        self.bursts.append(actions)


def aim(source: RememberedPlaces, context: Context) -> list[Scene] | None:
    """What the agent asks of a source before heading anywhere: choose, then say the targets."""
    source.retarget(context)
    return source.targets(context)


def places(**goal: Any) -> RememberedPlaces:
    return RememberedPlaces(PlacesSettings(**goal), np.random.default_rng(0))


def test_the_signal_opens_a_place_and_its_view_becomes_the_target() -> None:
    source, context = places(), Context()
    source.begin_trial(None)
    assert aim(source, context) is None  # nothing known: explore
    source.signal(context, cell(4))
    assert source.memory.live_places() == [0]
    assert aim(source, context) == [cell(4)]
    assert context.dropped == 1  # a new target: the old plan is dropped


def test_targets_is_a_query_that_changes_nothing() -> None:
    source, context = places(), Context()
    source.begin_trial(None)
    source.signal(context, cell(4))
    before = source.state()
    assert source.targets(context) is None  # no place headed for yet: retarget chooses one
    assert source.state() == before and context.dropped == 0
    assert aim(source, context) == [cell(4)] and context.dropped == 1
    chosen = source.state()
    assert source.targets(context) == source.targets(context) == [cell(4)]
    assert source.state() == chosen and context.dropped == 1


def test_arriving_without_the_signal_is_a_miss_of_that_view() -> None:
    source, context = places(place_patience=2), Context()
    source.begin_trial(None)
    source.signal(context, cell(4))
    source.begin_trial(None)
    assert aim(source, context) == [cell(4)]
    assert source.check(context, cell(1)) is None  # far from the view: go on
    miss = source.check(context, cell(4))
    assert miss is not None and not miss.moved
    (view,) = source.memory.views
    assert (view.failures, view.failures_since_success) == (1, 1)


def test_heading_for_a_place_too_long_is_giving_up() -> None:
    source, context = places(give_up_after=3), Context()
    source.begin_trial(None)
    source.signal(context, cell(4))
    source.begin_trial(None)
    aim(source, context)
    outcomes = [source.check(context, cell(k % 2)) for k in range(4)]
    assert outcomes[:3] == [None, None, None]
    assert outcomes[3] is not None
    assert source.memory.views[0].failures == 1


def test_the_goal_moved_when_every_place_has_failed() -> None:
    source, context = places(place_patience=2), Context()
    source.begin_trial(None)
    source.signal(context, cell(4))
    moved = []
    for _ in range(2):
        source.begin_trial(None)
        assert aim(source, context) == [cell(4)]
        miss = source.check(context, cell(4))
        assert miss is not None
        moved.append(miss.moved)
    assert moved == [False, True]
    assert aim(source, context) is None  # explore again
    source.signal(context, cell(0))  # found elsewhere: a new place, live
    assert source.memory.live_places() == [1]


@pytest.mark.parametrize("kind", sorted(GOAL_SOURCES))
def test_every_goal_source_steers_only_with_something_to_home_on(kind: str) -> None:
    # The agent asks steer first at every step; with nothing remembered, no source steers but
    # to learn what its actions do (a few runs of each, where the source homes on a shown goal).
    source: Any = GOAL_SOURCES[kind](GOAL_SOURCES[kind].Settings(), np.random.default_rng(0))
    source.begin_trial(None if kind != "shown-panorama" else cell(4))
    context = Context()
    probes = [source.steer(context, cell(0)) for _ in range(3 * 2 * len(context.actions))]
    assert source.steer(context, cell(0)) is None
    assert all(p in context.actions for p in probes if p is not None)


def test_dwelling_prefers_the_action_that_kept_the_signal() -> None:
    source, context = places(), Context()
    source.dwelt("forward", kept_signal=False)
    source.dwelt("left", kept_signal=True)
    assert {source.dwell_action(context) for _ in range(5)} == {"left"}


# -- each part's round trip ----------------------------------------------------------------

ROLES = {"planner": PLANNERS, "visible_goal": GOAL_SOURCES, "hidden_goal": GOAL_SOURCES}


@pytest.mark.parametrize(
    ("role", "kind"),
    [("planner", k) for k in sorted(PLANNERS)]
    + [("goal", k) for k in sorted(GOAL_SOURCES)]
    + [("explorer", k) for k in sorted(EXPLORERS)],
)
def test_each_part_round_trips_through_json(role: str, kind: str) -> None:
    registry: Registry[Any] = {"planner": PLANNERS, "goal": GOAL_SOURCES, "explorer": EXPLORERS}[
        role
    ]  # type: ignore[assignment]
    agent = corridor_learner()
    settings = registry[kind].Settings()
    part: Any = registry[kind](settings, np.random.default_rng(3))
    # Give the part some state of its own first.
    if role == "planner":
        part.begin_trial()
        part.choose(agent, cell(0), [cell(3)], {})
    elif role == "goal":
        part.begin_trial(None)
        part.signal(agent, cell(4))
        part.dwelt("left", True)
        part.targets(agent)
    else:
        part.explore(agent)
        part.burst(2)
        part.progress(1.0)
    saved = json.loads(json.dumps(part.state()))
    again = registry[kind].from_state(
        saved, settings, np.random.default_rng(3), where="test", actions=ACTIONS
    )
    assert again.state() == part.state()
    # The copy, not only its JSON: every field of the part's state came back as it was.
    for item in dataclasses.fields(part) if dataclasses.is_dataclass(part) else ():
        assert getattr(again, item.name) == getattr(part, item.name), item.name


@dataclass(init=False, repr=False, eq=False)
class _MoreSweepState(_SweepState):
    _laps: int = 0  # the field this test adds to the sweep's state


class LappingSweep(_MoreSweepState, SweepExplorer):
    """The sweep explorer with one more field of state, and no other code of its own."""


def test_a_field_added_to_a_parts_state_is_saved_and_restored_with_no_other_edit() -> None:
    register_explorer("test-lapping", LappingSweep)
    try:
        agent = build_agent(ACTIONS, seed=0, explorer={"kind": "test-lapping"})
        explorer = agent.parts["explorer"]
        assert isinstance(explorer, LappingSweep)
        explorer._laps = 7
        saved = agent.to_json()
        assert saved["parts"]["explorer"]["state"]["laps"] == 7
        copy = SblAgent.from_json(json.loads(json.dumps(saved)))
        again = copy.parts["explorer"]
        assert isinstance(again, LappingSweep) and again._laps == 7
        # A state without the new field is refused, by its key.
        del saved["parts"]["explorer"]["state"]["laps"]
        with pytest.raises(ModelError, match=r"parts\.explorer\.state\.laps: missing"):
            SblAgent.from_json(saved)
    finally:
        EXPLORERS.unregister("test-lapping")


def test_an_attribute_outside_the_state_dataclass_is_refused_when_saving() -> None:
    agent = build_agent(ACTIONS, seed=0)
    explorer: Any = agent.parts["explorer"]
    explorer._forgotten = 1  # neither a field of the state nor excluded
    with pytest.raises(TypeError, match=r"RandomExplorer\._forgotten: neither a field"):
        agent.to_json()


def test_the_explorer_resumes_its_run_exactly() -> None:
    # The case that failed at 3a9120d: one exploring action, a copy, six more each.
    env = ArenaEnv()
    explorer = {"kind": "random", "random": {"run": 8}}
    agent = build_agent(env.action_names, seed=0, preset="arena", explorer=explorer)
    _, info = env.reset(seed=0)
    scene = info["scene"]
    agent.begin_trial(scene, info, None)
    agent.act(scene, info)
    copy = SblAgent.from_json(json.loads(json.dumps(agent.to_json())))
    assert copy.to_json()["parts"]["explorer"]["state"]["run_left"] > 0
    assert [agent.act(scene, info) for _ in range(6)] == [copy.act(scene, info) for _ in range(6)]


# -- an agent that resumes exactly ---------------------------------------------------------

WORLD2 = ArenaConfig.from_mapping(
    {
        "arena": {"size": 1.5, "walls": ["orange", "cyan", "purple", "magenta"], "floor": "grey"},
        "camera": {"width": 48, "height": 36},
        "start": {"x": 0.4, "y": 0.4},
        "platform": {"x": 1.1, "y": 1.05},
        "actions": ["forward", "backward", "left", "right", "left-big", "right-big"],
    }
)


def _trial(env: ArenaEnv, agent: SblAgent, spec: TrialSpec) -> tuple[Any, ...]:
    result = run_trial(env, agent, spec)
    return (result.reached, result.actions, [e.action for e in result.log], result.poses)


@pytest.mark.parametrize(
    ("preset", "config", "cap"),
    [("arena", ArenaConfig(), 30), ("arena", WORLD2, 55), ("general", ArenaConfig(), 30)],
)
def test_a_saved_agent_continues_exactly_as_the_original(
    preset: str, config: ArenaConfig, cap: int, tmp_path: Path
) -> None:
    # Hidden goal, trial 1 ends unreached in the middle of exploring; the original and its
    # copy, saved to a file and loaded, then run the next trials in identical worlds and must
    # do the same. (The copy is compared with the original, never with another copy.)
    env = ArenaEnv(config)
    agent = build_agent(env.action_names, seed=1, preset=preset)
    first = run_trial(env, agent, TrialSpec(max_actions=cap, seed=1, dwell=12))
    assert not first.reached
    state = agent.to_json()
    explorer = state["parts"]["explorer"]["state"]
    if preset == "arena":  # mid-run or mid-sweep: the hard case (the general run is of 1)
        assert explorer["run_left"] > 0 or explorer["queue"]
    copy = SblAgent.load(agent.save(tmp_path / "agent.json"))
    assert copy.to_json() == state
    assert copy.config == agent.config and copy.counters == agent.counters
    twin_env: ArenaEnv = pickle.loads(pickle.dumps(env))
    for spec in (TrialSpec(max_actions=60, dwell=12), TrialSpec(max_actions=60, dwell=12)):
        assert _trial(env, agent, spec) == _trial(twin_env, copy, spec)
    assert copy.to_json() == agent.to_json()
    assert agent.learner.to_json() != state["learner"]  # it did go on learning
    assert agent.counters.actions > cap + 20  # it did go on


def test_the_outcome_model_is_reachable_as_a_setting(monkeypatch: pytest.MonkeyPatch) -> None:
    import sbl.agent.planners as planners
    from sbl.planner.outcomes import OutcomeModel

    built: list[OutcomeModel] = []

    def counted(model: Any) -> OutcomeModel:
        built.append(OutcomeModel(model))
        return built[-1]

    monkeypatch.setattr(planners, "OutcomeModel", counted)
    agent = corridor_learner()
    for predictor, uses in (("compiled", 0), ("outcomes", 1)):
        config = with_overrides(agent.config, {"planner.search.predictor": predictor})
        planner = PLANNERS["search"](config.planner.of("search"), np.random.default_rng(0))
        planner.begin_trial()
        assert planner.choose(agent, cell(1), [cell(3)], {}) in (*ACTIONS, None)
        assert len(built) == uses
