"""The main job as a library (``run_session``, ``summary``, ``write_outputs``) and ``sbl run``."""

from __future__ import annotations

import json
from itertools import pairwise
from pathlib import Path
from typing import Any

import pytest

from sbl.arena import ArenaConfig
from sbl.cli import main
from sbl.errors import ConfigError, ModelError
from sbl.learner import Learner
from sbl.runlog import read_log
from sbl.session import goal_heading, run_session, summary, write_outputs

SUMMARY_KEYS = {"seed", "trials", "rules", "rules_max", "rules_avg", "surprises", "rejected"}
TRIAL_KEYS = {"reached", "actions", "oracle_actions", "spl", "dwelt", "platform", "goal_pose"}
FILES = ("rules.txt", "model.json", "log.jsonl", "summary.json", "trace.png", "learning.png")
SMALL = ["--max-actions", "40", "--trials", "2"]


def sbl_run(
    capsys: pytest.CaptureFixture[str], out: Path, *args: str
) -> tuple[dict[str, Any], str]:
    """``sbl run ... --out OUT --json``: the parsed JSON line and the lines for a person."""
    main(["run", *SMALL, *args, "--out", str(out), "--json"])
    printed = capsys.readouterr()
    (line,) = printed.out.splitlines()  # standard output holds the JSON line alone
    return json.loads(line), printed.err


def check_summary(obj: dict[str, Any], seed: int, trials: int, max_actions: int) -> None:
    assert set(obj) == SUMMARY_KEYS
    assert obj["seed"] == seed
    assert len(obj["trials"]) == trials
    for trial in obj["trials"]:
        assert set(trial) == TRIAL_KEYS
        assert isinstance(trial["reached"], bool)
        assert 0 <= trial["actions"] <= max_actions
        assert trial["reached"] or trial["actions"] == max_actions
        assert trial["oracle_actions"] is None or trial["oracle_actions"] > 0
    assert obj["rules"] <= obj["rules_max"]
    assert obj["rules_avg"] <= obj["rules_max"]
    assert obj["surprises"] > 0  # learning from scratch is surprising
    assert obj["rules_max"] > 0
    assert obj["rejected"] >= 0


def replayed_rules(log: Path, model_in: Path | None = None) -> list[str]:
    """Rule texts after replaying ``log`` through a learner (fresh, or from ``model_in``)."""
    learner = Learner.load(model_in) if model_in is not None else Learner()
    entries = read_log(log)
    for here, following in pairwise(entries):
        if here.action is not None:
            learner.observe(here.scene, here.action, following.scene)
    return [rule.text() for rule in learner.rules]


def model_rules(path: Path) -> list[str]:
    return [rule.text() for rule in Learner.load(path).rules]


# -- the library --------------------------------------------------------------------------


def test_run_session_summary_and_outputs(tmp_path: Path) -> None:
    config = ArenaConfig()
    result = run_session(config=config, seed=4, goal="hidden", trials=2, max_actions=30)
    assert result.seed == 4 and result.goal == "hidden"
    assert len(result.trials) == 2
    assert len(result.rules_over_time) == sum(t.actions for t in result.trials)
    assert len(result.surprises_over_time) == len(result.rules_over_time)
    assert list(result.surprises_over_time) == sorted(result.surprises_over_time)
    assert result.surprises_over_time[-1] == result.agent.learner.surprise_count
    assert result.rules_over_time[-1] == len(result.agent.learner.rules)
    obj = summary(result)
    check_summary(obj, 4, 2, 30)
    assert obj["trials"] == [
        {
            "reached": t.reached,
            "actions": t.actions,
            "oracle_actions": t.oracle_actions,
            "spl": None if t.spl is None else round(t.spl, 4),
            "dwelt": t.dwelt,
            "platform": [1.5, 1.5],
            "goal_pose": None,  # a hidden goal is not shown
        }
        for t in result.trials
    ]
    assert obj["rules_max"] == max([*result.rules_over_time, obj["rules"]])
    files = write_outputs(result, tmp_path / "out", config, tmp_path / "agent.json")
    assert set(files) == {
        "rules",
        "model",
        "log",
        "summary",
        "trace",
        "trace_csv",
        "learning",
        "learning_csv",
        "agent",
    }
    for path in files.values():
        assert path.is_file() and path.stat().st_size > 0
    assert not (tmp_path / "out" / "INCOMPLETE").exists()
    rows = (tmp_path / "out" / "trace.csv").read_text().splitlines()
    assert rows[0] == "trial,x,y,heading,decision"
    assert len(rows) - 1 == sum(len(t.poses) for t in result.trials)
    assert [float(v) for v in rows[1].split(",")[1:4]] == list(result.trials[0].poses[0])
    assert rows[1].split(",")[4] == ""  # the start pose: no action led to it
    assert json.loads(files["summary"].read_text()) == obj
    entries = read_log(files["log"])
    assert len(entries) == sum(t.actions + 1 for t in result.trials)
    assert [e.action for e in entries].count(None) == 2  # each trial ends with one scene
    assert files["trace"].read_bytes().startswith(b"\x89PNG")
    assert files["learning"].read_bytes().startswith(b"\x89PNG")


def test_goal_heading_faces_the_nearest_corner() -> None:
    config = ArenaConfig()  # platform at (1.5, 1.5) in a 2 m room: the corner (2, 2)
    assert goal_heading(config) == pytest.approx(0.7853981633974483)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"trials": 0}, "--trials must be at least 1"),
        ({"max_actions": 0}, "--max-actions must be at least 1"),
        ({"faults": "bogus"}, "bogus"),
    ],
)
def test_run_session_refuses_bad_counts_and_faults(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        run_session(**kwargs)


def test_run_session_refuses_an_unreadable_model(tmp_path: Path) -> None:
    path = tmp_path / "model.json"
    path.write_text("[1, 2")
    with pytest.raises(ModelError, match=rf"^{path}: not valid JSON \(.* at line 1 column"):
        run_session(model_in=path, trials=1, max_actions=5)


# -- the command line ---------------------------------------------------------------------


@pytest.mark.parametrize("goal", ["visible", "hidden"])
def test_sbl_run_writes_everything_and_its_log_replays_to_its_model(
    goal: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    obj, printed = sbl_run(capsys, out, "--seed", "1", "--goal", goal)
    check_summary(obj, 1, 2, 40)
    assert printed.startswith("trial 1: goal ")
    for name in FILES:
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text()) == obj
    rules = model_rules(out / "model.json")
    assert len(rules) == obj["rules"]
    listed = (out / "rules.txt").read_text().splitlines()
    assert len([line for line in listed if not line.startswith("#")]) == obj["rules"]
    entries = read_log(out / "log.jsonl")
    # Every action is logged, those of a dwell on the found platform too.
    logged = sum(t["actions"] + t["dwelt"] for t in obj["trials"])
    assert sum(e.action is not None for e in entries) == logged
    # The agent learned from exactly the logged transitions.
    assert replayed_rules(out / "log.jsonl") == rules
    assert main(["learn", str(out / "log.jsonl"), "--json"]) is None
    learned = json.loads(capsys.readouterr().out)
    assert [r["text"] for r in learned["rules"]] == rules
    assert learned["surprises"] == obj["surprises"]
    assert learned["rejected"] == obj["rejected"]


def test_sbl_run_with_faults(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    obj, _ = sbl_run(
        capsys,
        out,
        "--seed",
        "2",
        "--goal",
        "hidden",
        "--faults",
        "random-sensors=1,swap-left-right@20",
    )
    check_summary(obj, 2, 2, 40)
    entries = read_log(out / "log.jsonl")
    assert all("rand1" in e.scene for e in entries)
    values = {e.scene["rand1"].get("value") for e in entries}
    assert len(values) > len(entries) // 2  # a random sensor, not a constant one
    assert replayed_rules(out / "log.jsonl") == model_rules(out / "model.json")


def test_same_seed_same_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    one, _ = sbl_run(capsys, tmp_path / "a", "--seed", "5", "--goal", "visible")
    two, _ = sbl_run(capsys, tmp_path / "b", "--seed", "5", "--goal", "visible")
    assert one == two
    for name in ("summary.json", "log.jsonl", "rules.txt", "model.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


def test_another_seed_other_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sbl_run(capsys, tmp_path / "a", "--seed", "5", "--goal", "hidden")
    sbl_run(capsys, tmp_path / "b", "--seed", "6", "--goal", "hidden")
    assert (tmp_path / "a" / "log.jsonl").read_bytes() != (
        tmp_path / "b" / "log.jsonl"
    ).read_bytes()


def test_model_out_then_model_in_continues(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    state = tmp_path / "agent.json"
    first, _ = sbl_run(
        capsys, tmp_path / "a", "--seed", "3", "--goal", "hidden", "--model-out", str(state)
    )
    assert json.loads(state.read_text())["format"] == "sbl-agent"
    assert model_rules(tmp_path / "a" / "model.json")
    second, _ = sbl_run(
        capsys, tmp_path / "b", "--seed", "4", "--goal", "hidden", "--model-in", str(state)
    )
    # The second run started from the first run's learner: replaying its log on top of the first
    # run's model gives its model, and the counters go on from the first run's.
    rules = model_rules(tmp_path / "b" / "model.json")
    assert replayed_rules(tmp_path / "b" / "log.jsonl", tmp_path / "a" / "model.json") == rules
    assert replayed_rules(tmp_path / "b" / "log.jsonl") != rules
    assert second["surprises"] > first["surprises"]
    # An `sbl learn` model is accepted as a start too.
    third, _ = sbl_run(
        capsys,
        tmp_path / "c",
        "--seed",
        "4",
        "--goal",
        "hidden",
        "--model-in",
        str(tmp_path / "a" / "model.json"),
    )
    assert replayed_rules(
        tmp_path / "c" / "log.jsonl", tmp_path / "a" / "model.json"
    ) == model_rules(tmp_path / "c" / "model.json")
    assert third["surprises"] > first["surprises"]


def _bad_inputs(tmp_path: Path) -> list[tuple[list[str], str]]:
    corrupt = tmp_path / "corrupt.json"
    corrupt.write_text('{"format": "sbl-agent", "version": 1, "actions": [')
    wrong = tmp_path / "wrong.json"
    wrong.write_text('{"format": "something-else"}')
    config = tmp_path / "arena.toml"
    config.write_text("[camera]\nbogus = 1\n")
    return [
        (["--trials", "0"], "--trials must be at least 1"),
        (["--max-actions", "0"], "--max-actions must be at least 1"),
        (["--faults", "bogus"], "bogus"),
        (["--model-in", str(corrupt)], f"{corrupt}: not valid JSON"),
        (["--model-in", str(wrong)], f"{wrong}: not an sbl agent state"),
        (["--config", str(config)], "camera.bogus: unknown key"),
    ]


def test_bad_inputs_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    for args, message in _bad_inputs(tmp_path):
        out = tmp_path / "out"
        with pytest.raises(SystemExit) as caught:
            main(["run", "--max-actions", "5", "--trials", "1", "--out", str(out), *args])
        assert caught.value.code == 2, args
        captured = capsys.readouterr()
        lines = captured.err.splitlines()
        assert len(lines) == 1, (args, captured.err)
        assert lines[0].startswith("sbl: error: "), lines
        assert message in lines[0], (args, lines[0])
        assert captured.out == ""
        assert not out.exists(), args
    assert not (tmp_path / "sbl-out").exists()
