"""What ``sbl run`` writes can be read without the source: the rules' key, the learning data."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import pytest

from sbl.cli import main
from sbl.learner import RULES_KEY, Learner, rules_text
from sbl.percepts import Scene


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "out"
    main(["run", "--max-actions", "60", "--trials", "2", "--out", str(out), "--json"])
    return out


def test_rules_txt_starts_with_the_key_to_its_notation(run_folder: Path) -> None:
    text = (run_folder / "rules.txt").read_text(encoding="utf-8")
    assert text.startswith(RULES_KEY)
    rules = [line for line in text.splitlines() if not line.startswith("#")]
    assert rules and all(
        re.match(r"\s*\d+  .* → [A-Z-]+ → .*  \[\d+ ok, \d+ failed\]$", r) for r in rules
    )
    # Every operator the rules use is explained in the key.
    used = set(re.findall(r"\([^(),]+,([^,()]+)(?:,[^()]*)?\)", "\n".join(rules)))
    for symbol in used:
        assert symbol in RULES_KEY, symbol
    for word in ("¬ not", "∧ and", "∨ or", "[N ok, M failed]", "Example:"):
        assert word in RULES_KEY


def test_the_key_is_the_learners_own_listing() -> None:
    learner = Learner()
    small, big = (Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150))
    learner.observe(small, "forward", big)
    text = rules_text(learner.rules, ascii=True)
    assert text == (
        RULES_KEY
        + "# 1 rule: 0 tested (listed first), 1 never tested (listed last).\n"
        + "# Never tested (1): no step since they were made tested them.\n"
        + "    1  (Red,%,0) -> FORWARD -> (Red,up)  [0 ok, 0 failed]\n"
    )


def test_learning_csv_holds_the_data_behind_learning_png(run_folder: Path) -> None:
    summary = json.loads((run_folder / "summary.json").read_text())
    with (run_folder / "learning.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["step", "trial", "rules", "surprises", "rejected", "goal"]
    actions = [t["actions"] for t in summary["trials"]]
    assert len(rows) == sum(actions)
    assert [int(r["step"]) for r in rows] == list(range(1, sum(actions) + 1))
    assert [int(r["trial"]) for r in rows] == [
        k + 1 for k, n in enumerate(actions) for _ in range(n)
    ]
    # The dwell on a reached goal learns too, but is not an action of the trial's.
    last = (summary["rules"], summary["surprises"], summary["rejected"])
    shown = (int(rows[-1]["rules"]), int(rows[-1]["surprises"]), int(rows[-1]["rejected"]))
    if summary["trials"][-1]["dwelt"] == 0:
        assert shown == last
    else:
        assert shown[1:] <= last[1:]
    assert sum(int(r["goal"]) for r in rows) == sum(t["reached"] for t in summary["trials"])
