"""Issue 30: rules a person can use: ``sbl rules MODEL`` filters and sorts, ``rules.txt`` lists
the tested rules first and says how many were never tested."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from sbl.cli import main
from sbl.learner import Learner, rule_line
from sbl.learner.listing import rule_percepts, select_rules
from sbl.learner.rules import evidence
from sbl.percepts import Scene


def _scene(**blobs: tuple[float, float]) -> Scene:
    return Scene.from_json({name: {"size": s, "x": x, "y": 10} for name, (s, x) in blobs.items()})


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # Forward makes Red bigger (tested twice more), right makes Blue bigger (never tested again).
    learner = Learner()
    for _ in range(3):
        learner.observe(_scene(Red=(100, 32)), "forward", _scene(Red=(150, 32)))
    learner.observe(_scene(Blue=(50, 10)), "right", _scene(Blue=(80, 10)))
    path = tmp_path_factory.mktemp("model") / "model.json"
    learner.save(path)
    return path


def _rules(argv: list[str], capsys: pytest.CaptureFixture[str]) -> list[str]:
    assert main(["rules", *argv]) is None
    return capsys.readouterr().out.splitlines()


def _json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, Any]:
    (line,) = _rules([*argv, "--json"], capsys)
    obj = json.loads(line)
    assert isinstance(obj, dict)
    return obj


def test_every_rule_by_default_in_id_order_with_the_counts(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    learner = Learner.load(model)
    lines = _rules([str(model)], capsys)
    assert lines[:-1] == [rule_line(rule) for rule in learner.rules]
    never = sum(not evidence(rule) for rule in learner.rules)
    assert never >= 1  # the right turn's rule
    assert (
        lines[-1]
        == f"{len(learner.rules)} of {len(learner.rules)} rules listed; {never} never tested"
    )


def test_filters_keep_exactly_the_rules_they_name(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    learner = Learner.load(model)
    forward = _json([str(model), "--action", "FORWARD"], capsys)
    assert [r["id"] for r in forward["rules"]] == [
        r.id for r in learner.rules if r.action == "forward"
    ]
    assert forward["rules"] and all(r["action"] == "forward" for r in forward["rules"])
    blue = _json([str(model), "--percept", "Blue"], capsys)
    assert blue["rules"] and all("Blue" in r["text"] for r in blue["rules"])
    assert {r["id"] for r in blue["rules"]} == {
        r.id for r in learner.rules if "Blue" in rule_percepts(r)
    }
    tested = _json([str(model), "--min-tested", "1"], capsys)
    assert tested["rules"] and all(r["successes"] + r["failures"] >= 1 for r in tested["rules"])
    assert tested["listed"] == len(learner.rules) - tested["never_tested"]
    both = _json([str(model), "--action", "right", "--min-tested", "1"], capsys)
    assert both["rules"] == [] and both["total"] == len(learner.rules)


def test_sort_by_evidence_puts_the_most_tested_first(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    listed = _json([str(model), "--sort", "evidence"], capsys)["rules"]
    keys = [(-(r["successes"] + r["failures"]), r["id"]) for r in listed]
    assert keys == sorted(keys) and keys[0][0] < 0 and keys[-1][0] == 0
    by_id = _json([str(model), "--sort", "id"], capsys)["rules"]
    assert [r["id"] for r in by_id] == sorted(r["id"] for r in listed)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--action", "jump"],
            "--action jump: no rule is about it (the rules' actions: forward, right)",
        ),
        (
            ["--percept", "Green"],
            "--percept Green: no rule speaks of it (the rules' percepts: Blue, Red)",
        ),
        (["--min-tested", "-1"], "--min-tested"),
        (["--sort", "size"], "--sort"),
    ],
)
def test_a_bad_filter_is_one_line(
    argv: list[str], message: str, model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["rules", str(model), *argv])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("sbl: error: ") and message in err


def test_select_rules_is_the_library_face_of_it(model: Path) -> None:
    rules = Learner.load(model).rules
    assert select_rules(rules) == sorted(rules, key=lambda r: r.id)
    assert [r.action for r in select_rules(rules, actions=["right"])] == ["right"] * len(
        [r for r in rules if r.action == "right"]
    )


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    argv = ["run", "--trials", "1", "--max-actions", "40", "--out", str(out / "run")]
    main([*argv, "--model-out", str(out / "agent.json")])
    return out


def test_a_run_folder_and_a_saved_agent_list_the_runs_model(
    run_folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    from_folder = _json([str(run_folder / "run"), "--sort", "evidence"], capsys)
    from_agent = _json([str(run_folder / "agent.json"), "--sort", "evidence"], capsys)
    assert from_folder["model"] == str(run_folder / "run" / "model.json")
    assert from_folder["rules"] == from_agent["rules"] and from_folder["rules"]
    assert from_folder["total"] == len(Learner.load(run_folder / "run" / "model.json").rules)


def test_rules_txt_lists_the_tested_rules_first_and_counts_the_untested(run_folder: Path) -> None:
    rules = Learner.load(run_folder / "run" / "model.json").rules
    text = (run_folder / "run" / "rules.txt").read_text(encoding="utf-8")
    listed = [line for line in text.splitlines() if not line.startswith("#")]
    tested = [r for r in rules if evidence(r)]
    never = [r for r in rules if not evidence(r)]
    assert never and tested  # a 40-action run leaves some rules untested
    assert listed == [rule_line(r) for r in tested] + [rule_line(r) for r in never]
    counts = f"# {len(rules)} rules: {len(tested)} tested (listed first), {len(never)} never tested"
    assert counts + " (listed last)." in text.splitlines()
    # The "never tested" heading sits right before the first untested rule.
    lines = text.splitlines()
    first_never = lines.index(rule_line(never[0]))
    assert re.match(rf"# Never tested \({len(never)}\)", lines[first_never - 1])
