"""Every agent flag of ``sbl run`` is honoured or refused in one line, on every path."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from sbl.cli import main


def _refused(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_dwell_goes_only_with_the_arena(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "out")
    line = _refused(["run", "--env", "MiniGrid-Empty-5x5-v0", "--dwell", "3", "--out", out], capsys)
    assert "--dwell" in line and "--env" in line
    assert not Path(out).exists()


def test_dwell_with_a_hidden_goal_is_honoured(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = ["run", "--goal", "hidden", "--trials", "1", "--max-actions", "400", "--json"]
    main([*base, "--seed", "2", "--dwell", "2", "--out", str(tmp_path / "a")])
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (trial,) = summary["trials"]
    assert trial["reached"] and 1 <= trial["dwelt"] <= 2


def _agent_state(tmp_path: Path) -> Path:
    state = tmp_path / "agent.json"
    main(
        [
            "run",
            "--trials",
            "1",
            "--max-actions",
            "5",
            "--out",
            str(tmp_path / "first"),
            "--model-out",
            str(state),
        ]
    )
    return state


def test_planner_with_a_saved_agent_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    state = _agent_state(tmp_path)
    capsys.readouterr()
    line = _refused(
        ["run", "--model-in", str(state), "--planner", "regression", "--out", str(tmp_path / "o")],
        capsys,
    )
    assert str(state) in line and "saved agent" in line and "planner.kind" in line
    # The planner it already has is no change: honoured.
    main(
        [
            "run",
            "--model-in",
            str(state),
            "--planner",
            "search",
            "--trials",
            "1",
            "--max-actions",
            "3",
            "--out",
            str(tmp_path / "same"),
        ]
    )


def _saved_config(tmp_path: Path, *source: str) -> dict[str, Any]:
    # sbl run with --planner regression, briefly; the config of the agent it saved.
    state = tmp_path / "agent.json"
    args = ["run", *source, "--planner", "regression", "--trials", "1", "--max-actions", "3"]
    main([*args, "--out", str(tmp_path / "out"), "--model-out", str(state)])
    config: dict[str, Any] = json.loads(state.read_text())["config"]
    assert config["planner"]["kind"] == "regression"
    return config


def test_planner_with_an_adopted_model_is_honoured_with_the_arena_preset(tmp_path: Path) -> None:
    main(["run", "--trials", "1", "--max-actions", "20", "--out", str(tmp_path / "first")])
    config = _saved_config(tmp_path, "--model-in", str(tmp_path / "first" / "model.json"))
    assert config["explorer"]["sweep"]["run"] == 8  # the arena's preset, not the general one


def test_planner_with_env_is_honoured(tmp_path: Path) -> None:
    pytest.importorskip("minigrid")
    config = _saved_config(tmp_path, "--env", "MiniGrid-Empty-5x5-v0")
    assert config["explorer"]["random"]["run"] == 1  # the general preset
