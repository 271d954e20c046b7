"""Every agent setting reachable from ``sbl run``: ``--set``, ``--agent-config``, printed whole."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path
from typing import Any

import pytest

from sbl.agent import with_overrides
from sbl.agent.build import preset
from sbl.cli import main
from sbl.cli.agent_settings import agent_config_toml, agent_overrides, setting_keys

#: The page of the docs that shows `sbl run --print-agent-config`.
README = (Path(__file__).resolve().parents[2] / "docs" / "command-line.md").read_text(
    encoding="utf-8"
)


def _refused(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def _printed(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    capsys.readouterr()
    main(["run", "--print-agent-config", *args])
    return capsys.readouterr().out


def _saved_config(tmp_path: Path, *args: str) -> dict[str, Any]:
    state = tmp_path / "agent.json"
    main(
        [
            "run",
            *args,
            "--trials",
            "1",
            "--max-actions",
            "3",
            "--out",
            str(tmp_path / "out"),
            "--model-out",
            str(state),
        ]
    )
    config: dict[str, Any] = json.loads(state.read_text())["config"]
    return config


def test_set_reaches_the_saved_agent(tmp_path: Path) -> None:
    config = _saved_config(
        tmp_path,
        "--set",
        "explorer.sweep.rate=0.5",
        "--set",
        "goal.shown-panorama.patience=2",
        "--set",
        "planner.search.expansions=40",
        "--set",
        "planner.kind=regression",  # a bare word is a string
    )
    assert config["explorer"]["sweep"]["rate"] == 0.5
    assert config["goal"]["shown-panorama"]["patience"] == 2
    assert config["planner"]["search"]["expansions"] == 40
    assert config["planner"]["kind"] == "regression"
    assert config["explorer"]["sweep"]["run"] == 8  # the rest is the arena preset's


def test_agent_config_file_then_planner_then_set(tmp_path: Path) -> None:
    file = tmp_path / "agent.toml"
    file.write_text(
        '[planner]\nkind = "regression"\n[explorer.sweep]\nlane = 12\nrate = 0.2\n'
        "[goal.panorama]\nlines = 4\n",
        encoding="utf-8",
    )
    config = _saved_config(
        tmp_path,
        "--agent-config",
        str(file),
        "--planner",
        "search",
        "--set",
        "explorer.sweep.rate=0.3",
    )
    assert config["goal"]["panorama"]["lines"] == 4
    assert config["explorer"]["sweep"]["lane"] == 12
    assert config["explorer"]["sweep"]["rate"] == 0.3  # --set after the file
    assert config["planner"]["kind"] == "search"  # --planner after the file


def test_agent_config_json(tmp_path: Path) -> None:
    file = tmp_path / "agent.json"
    file.write_text(json.dumps({"goal": {"shown-panorama": {"tries": 7}}}), encoding="utf-8")
    assert agent_overrides(preset("arena"), file=file) == {"goal.shown-panorama.tries": 7}


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (
            ["--set", "explorer.lanes=3"],
            "--set explorer.lanes=3: unknown agent setting "
            "'explorer.lanes'; did you mean explorer.sweep.lane?",
        ),
        (
            ["--set", "patience=2"],
            "did you mean goal.panorama.patience or goal.shown-panorama.patience?",
        ),
        (
            ["--set", "planner.kind=regresion"],
            "--set planner.kind=regresion: unknown planner "
            "'regresion' for planner.kind; did you mean regression?",
        ),
        (
            ["--set", "goal.panorama.lines=0"],
            "--set goal.panorama.lines=0: goal.panorama.lines: expected an integer from 1",
        ),
        (["--set", "goal.panorama.legs=yes"], "goal.panorama.legs: expected true or false"),
        (["--set", "explorer.sweep.rate"], "--set explorer.sweep.rate: expected KEY=VALUE"),
        (["--set", "explorer.sweep.rate=[0.1,"], "is not a TOML value"),
        (["--set", "goal=3"], "--set goal=3: goal: is a table of settings"),
    ],
)
def test_unknown_keys_and_bad_values_are_one_line(
    args: list[str], expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    line = _refused(["run", *args, "--out", str(out)], capsys)
    assert line.startswith("sbl: error: --set ") and expected in line
    assert not out.exists()  # refused before any work


def test_a_bad_file_key_names_the_file_and_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "agent.toml"
    file.write_text("[goal.panorama]\nline = 4\n", encoding="utf-8")
    line = _refused(["run", "--agent-config", str(file)], capsys)
    assert f"--agent-config {file}: unknown agent setting 'goal.panorama.line'" in line
    assert "did you mean goal.panorama.lines?" in line
    file.write_text("[explorer.sweep]\nrate = 2\n", encoding="utf-8")
    line = _refused(["run", "--agent-config", str(file)], capsys)
    assert line.startswith(f"sbl: error: --agent-config {file}: explorer.sweep.rate: expected")
    file.write_text("[explorer\n", encoding="utf-8")
    assert "not valid TOML" in _refused(["run", "--agent-config", str(file)], capsys)
    other = tmp_path / "agent.yaml"
    other.write_text("a: 1\n", encoding="utf-8")
    assert "expected a .toml or .json file" in _refused(
        ["run", "--agent-config", str(other)], capsys
    )


def test_set_with_a_saved_agent_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    state = tmp_path / "first.json"
    main(
        [
            "run",
            "--trials",
            "1",
            "--max-actions",
            "3",
            "--out",
            str(tmp_path / "a"),
            "--model-out",
            str(state),
        ]
    )
    capsys.readouterr()
    line = _refused(
        [
            "run",
            "--model-in",
            str(state),
            "--set",
            "explorer.sweep.rate=0.5",
            "--out",
            str(tmp_path / "b"),
        ],
        capsys,
    )
    assert "saved agent" in line and "explorer.sweep.rate" in line


@pytest.mark.parametrize("args", [[], ["--env", "MiniGrid-Empty-5x5-v0"]])
def test_printed_config_reads_back_to_the_same_config(
    args: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = "general" if args else "arena"
    sets = [
        "--set",
        "explorer.sweep.rate=0.5",
        "--set",
        "goal.panorama.lines=3",
        "--planner",
        "regression",
    ]
    text = _printed([*args, *sets], capsys)
    tomllib.loads(text)  # valid TOML
    expected = with_overrides(
        preset(name),
        {"explorer.sweep.rate": 0.5, "goal.panorama.lines": 3, "planner.kind": "regression"},
    )
    assert text == agent_config_toml(expected, name)
    file = tmp_path / "printed.toml"
    file.write_text(text, encoding="utf-8")
    overrides = agent_overrides(preset(name), file=file)
    assert with_overrides(preset(name), overrides) == expected
    # Every setting is in it, each under a comment saying what it is.
    assert set(overrides) == set(setting_keys())
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if re.fullmatch(r"\w+ = .*", line):
            assert lines[k - 1].startswith("# "), line
    # And read back through the command line, it is that config again.
    assert _printed([*args, "--agent-config", str(file)], capsys) == text


def test_the_docs_show_the_printed_config(capsys: pytest.CaptureFixture[str]) -> None:
    # The docs' block: pieces of the printed text, in order, "..." between them.
    block = README.split("sbl run --print-agent-config\n```\n\n```text\n", 1)[1].split("```")[0]
    printed = _printed([], capsys)
    pieces = block.split("...\n")
    assert printed.startswith(pieces[0]), "the docs' block does not start as printed"
    at = 0
    for piece in pieces:
        found = printed.find(piece, at)
        assert found >= 0, f"the docs' block is not as printed from: {piece[:60]!r}"
        at = found + len(piece)


_OWN_PLANNER = '''
from sbl.agent.planners import SearchPlanner


class CountingPlanner(SearchPlanner):
    """The search planner, counting the agents built with it."""

    built = 0

    def __init__(self, config, rng):
        type(self).built += 1
        super().__init__(config, rng)
'''


def test_a_users_own_part_by_module_and_class(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from sbl.agent import PLANNERS

    (tmp_path / "own_parts.py").write_text(_OWN_PLANNER, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    entry = "own_parts:CountingPlanner"
    try:
        config = _saved_config(tmp_path, "--planner", entry)
        import own_parts  # type: ignore[import-not-found]

        assert own_parts.CountingPlanner.built == 1  # the run's agent was built with it
        assert config["planner"]["kind"] == entry
        # A saved agent of it goes on with the same option (no change to its settings).
        state, out = tmp_path / "agent.json", str(tmp_path / "again")
        main(["run", "--model-in", str(state), "--planner", entry, "--trials", "1", "--out", out])
        assert own_parts.CountingPlanner.built > 1  # built again (loading builds, then restores)
    finally:
        PLANNERS.unregister(entry)
    for args, expected in [
        (["--planner", "own_parts:Missing"], "--planner: planner.kind: module 'own_parts' has no"),
        (["--planner", "no_such_module:X"], "cannot import 'no_such_module'"),
        (["--set", "explorer.kind=json:JSONDecoder"], "JSONDecoder has no begin_trial()"),
    ]:
        assert expected in _refused(["run", *args, "--out", str(tmp_path / "o")], capsys)
