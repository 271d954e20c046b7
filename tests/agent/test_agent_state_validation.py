"""Agent states and agent parameters that parse but are not valid end in one clear line."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbl.agent import AgentConfig, PlannerSettings, SblAgent, build_agent
from sbl.agent.planners import SearchSettings
from sbl.cli import main
from sbl.errors import ConfigError, ModelError
from sbl.planner import PlannerConfig


@pytest.fixture(scope="module")
def state() -> dict[str, Any]:
    agent = SblAgent(("forward", "backward", "left", "right"), seed=0)
    return agent.to_json()


def _write(tmp_path: Path, obj: Any, name: str = "state.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(obj), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("section", "key", "value", "message"),
    [
        (
            "planner.search",
            "commit_steps",
            0,
            "planner.search.commit_steps: expected an integer from 1",
        ),
        ("explorer.random", "rate", "0.5", "explorer.random.rate: expected a number in [0, 1]"),
        ("explorer.random", "rate", True, "explorer.random.rate: expected a number in [0, 1]"),
        ("goal.places", "tolerance", -1, "goal.places.tolerance: expected a finite number > 0"),
        ("explorer.random", "run", 2.5, "explorer.random.run: expected an integer"),
        ("planner", "kind", "astar", "planner.kind: unknown planner 'astar' (known: regression"),
        ("goal", "hidden", "nowhere", "goal.hidden: unknown goal source 'nowhere'"),
        (
            "explorer",
            "kind",
            "spiral",
            "explorer.kind: unknown explorer 'spiral' (known: random, sweep)",
        ),
        ("planner", "bogus", 1, "unknown setting 'bogus' in planner"),
        ("planner.search", "bogus", 1, "unknown setting 'bogus' in planner.search"),
        ("", "bogus", 1, "unknown setting 'bogus'"),
        ("goal", "places", None, "setting 'places' in goal: missing"),
        ("planner.search", "max_depth", None, "setting 'max_depth' in planner.search: missing"),
        ("goal", "search_burst", None, "setting 'search_burst' in goal: missing"),
    ],
)
def test_bad_agent_settings_in_a_state_name_the_file_and_the_key(
    tmp_path: Path,
    state: dict[str, Any],
    section: str,
    key: str,
    value: Any,
    message: str,
) -> None:
    broken = json.loads(json.dumps(state))
    inner = broken["config"]
    for name in filter(None, section.split(".")):
        inner = inner[name]
    if value is None:
        del inner[key]  # a setting left out: refused, the saved agent would act otherwise
    else:
        inner[key] = value
    path = _write(tmp_path, broken)
    with pytest.raises(ModelError, match=rf"{path}: config: ") as info:
        SblAgent.load(path)
    assert message in str(info.value)


def test_planner_expansions_that_would_hang_are_refused(
    tmp_path: Path, state: dict[str, Any]
) -> None:
    broken = json.loads(json.dumps(state))
    broken["config"]["planner"]["search"]["expansions"] = 1e9
    with pytest.raises(ModelError, match="expansions: expected an integer from 1 to 100,000"):
        SblAgent.load(_write(tmp_path, broken))


def test_nan_scales_and_bad_counters_are_refused(tmp_path: Path, state: dict[str, Any]) -> None:
    text = json.dumps(state).replace('"x_span": 1.0', '"x_span": NaN')
    nan_path = tmp_path / "nan.json"
    nan_path.write_text(text)
    with pytest.raises(ModelError, match=f"{nan_path}: NaN is not a number"):
        SblAgent.load(nan_path)
    broken = json.loads(json.dumps(state))
    broken["scales"]["x_span"] = -1
    with pytest.raises(ModelError, match="x_span and y_span must be finite numbers > 0"):
        SblAgent.load(_write(tmp_path, broken, "scales.json"))
    broken = json.loads(json.dumps(state))
    broken["counters"]["actions"] = "many"
    with pytest.raises(ModelError, match=r"counters\.actions: expected a whole number"):
        SblAgent.load(_write(tmp_path, broken, "counters.json"))


def test_state_files_that_are_not_what_they_claim(tmp_path: Path) -> None:
    latin = tmp_path / "latin.json"
    latin.write_bytes(b'{"format": "sbl-agent\xff"}')
    with pytest.raises(ModelError, match="not UTF-8"):
        SblAgent.load(latin)
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 10_000 + "]" * 10_000)
    with pytest.raises(ModelError, match="nested more than"):
        SblAgent.load(deep)
    digits = tmp_path / "digits.json"
    digits.write_text('{"version": ' + "9" * 5000 + "}")
    with pytest.raises(ModelError, match="digits"):
        SblAgent.load(digits)


def test_the_parameters_are_checked_in_python_too() -> None:
    with pytest.raises(ConfigError, match=r"planner\.search\.commit_steps"):
        SearchSettings(commit_steps=0)
    with pytest.raises(ConfigError, match=r"planner\.search\.replan_distance"):
        SearchSettings(replan_distance=math.nan)
    with pytest.raises(ConfigError, match=r"planner\.search: expected a SearchSettings"):
        PlannerSettings(parts={"search": PlannerConfig()})
    with pytest.raises(ConfigError, match=r"planner: unknown planner 'astar'"):
        PlannerSettings(parts={"astar": PlannerConfig()})
    with pytest.raises(ConfigError, match=r"agent config\.planner: expected a PlannerSettings"):
        AgentConfig(planner=PlannerConfig())  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="expansions"):
        PlannerConfig(expansions=0)
    with pytest.raises(ConfigError, match="step_cost"):
        PlannerConfig(step_cost=math.inf)
    with pytest.raises(ConfigError, match="at least one action"):
        SblAgent((), seed=0)


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=5),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=10,
)


_PARTS = ["planner", "visible_goal", "hidden_goal", "explorer"]


@settings(max_examples=80)
@given(
    place=st.sampled_from(
        [(key,) for key in ["config", "counters", "scales", "parts", "idle", "source", "actions"]]
        + [("parts", role, key) for role in _PARTS for key in ("state", "rng")]
    ),
    value=_JSON,
)
def test_any_value_in_a_state_loads_or_is_a_model_error(
    tmp_path_factory: pytest.TempPathFactory, place: tuple[str, ...], value: Any
) -> None:
    agent = SblAgent(("forward", "left"), seed=0)
    broken = agent.to_json()
    inner = broken
    for key in place[:-1]:
        inner = inner[key]
    inner[place[-1]] = value
    path = tmp_path_factory.mktemp("fuzz") / "state.json"
    path.write_text(json.dumps(broken))
    try:
        SblAgent.load(path)
    except ModelError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)


def test_sbl_run_with_a_bad_state_exits_2_with_one_line(
    tmp_path: Path, state: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    broken = json.loads(json.dumps(state))
    broken["config"]["planner"]["search"]["commit_steps"] = 0
    path = _write(tmp_path, broken)
    with pytest.raises(SystemExit) as info:
        main(["run", "--model-in", str(path), "--out", str(tmp_path / "out")])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "planner.search.commit_steps" in err[0] and str(path) in err[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("version", [1, 2])
def test_an_older_state_gets_one_line_saying_so(
    tmp_path: Path, state: dict[str, Any], version: int
) -> None:
    old = {**state, "version": version}
    path = _write(tmp_path, old)
    with pytest.raises(ModelError, match=rf"version {version} .*reads version 3") as info:
        SblAgent.load(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.fixture(scope="module")
def arena_state() -> dict[str, Any]:
    agent = build_agent(("forward", "backward", "left", "right"), seed=0, preset="arena")
    return agent.to_json()


@pytest.mark.parametrize(
    ("mangle", "message"),
    [
        (lambda s: s["parts"]["explorer"]["state"].pop("lane_steps"), "lane_steps: missing"),
        (lambda s: s["parts"]["explorer"]["state"].update(extra=1), "extra: unknown key"),
        (lambda s: s["parts"]["explorer"]["state"].update(rounds="3"), "rounds: expected a whole"),
        (lambda s: s["parts"]["explorer"]["state"].update(rounds=-3), "rounds: expected a whole"),
        (lambda s: s["parts"]["explorer"]["state"].update(side=0), "side: expected one of 1, -1"),
        (
            lambda s: s["parts"]["explorer"]["state"].update(queue=["jump"]),
            "queue[0]: 'jump' is not one of the agent's actions",
        ),
        (
            lambda s: s["parts"]["hidden_goal"]["state"].update(arrivals=[1e308, None]),
            "arrivals[1]: expected a finite number",
        ),
        (
            lambda s: s["parts"]["hidden_goal"]["state"].update(panoramas={"0": []}),
            "panoramas.0: expected a non-empty list",
        ),
        (lambda s: s["parts"].pop("planner"), "parts.planner: missing"),
        (lambda s: s["parts"]["planner"].pop("rng"), "parts.planner.rng: missing"),
        (lambda s: s.pop("roles"), "roles: missing"),
        (lambda s: s["roles"].pop("periods"), "roles.periods: missing"),
        (lambda s: s["counters"].pop("random"), "counters.random: missing"),
    ],
)
def test_a_saved_state_is_complete_or_refused_naming_the_key(
    tmp_path: Path, arena_state: dict[str, Any], mangle: Any, message: str
) -> None:
    broken = json.loads(json.dumps(arena_state))
    mangle(broken)
    path = _write(tmp_path, broken)
    with pytest.raises(ModelError, match=rf"^{path}: ") as info:
        SblAgent.load(path)
    assert message in str(info.value) and "\n" not in str(info.value)
