"""What ``sbl run`` writes can be read without the source: the rules' key, the learning data."""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sbl import session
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


def csv_columns(path: Path) -> dict[str, list[int]]:
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {name: [int(row[name]) for row in rows] for name in rows[0]}


def goal_lines(ax: Any) -> list[float]:
    """The steps the learning plot marks as the goal signal's (its "goal signal" lines)."""
    marked = [c for c in ax.collections if c.get_label() == "goal signal"]
    return sorted(float(segment[0][0]) for c in marked for segment in c.get_segments())


def legend_of(ax: Any) -> list[str]:
    legend = ax.get_legend()
    assert legend is not None
    return [text.get_text() for text in legend.get_texts()]


def test_learning_png_marks_the_goal_signal_from_learning_csv(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    drawn: list[tuple[Any, dict[str, list[int]]]] = []
    draw = session.draw_learning

    def spy(ax: Any, table: Mapping[str, Sequence[int]]) -> None:
        drawn.append((ax, {name: list(values) for name, values in table.items()}))
        draw(ax, table)

    monkeypatch.setattr(session, "draw_learning", spy)
    out = tmp_path / "out"
    main(["run", "--seed", "3", "--max-actions", "200", "--trials", "2", "--out", str(out)])
    columns = csv_columns(out / "learning.csv")
    goals = [step for step, goal in zip(columns["step"], columns["goal"], strict=True) if goal]
    assert goals  # the visible goal was reached, at the last action of a trial
    # The plot is drawn from exactly the CSV's data, and marks each step the signal came.
    [(ax, table)] = drawn
    assert table == columns
    assert goal_lines(ax) == goals
    assert "goal signal" in legend_of(ax)


def test_the_learning_plot_marks_each_goal_step_of_a_table() -> None:
    from matplotlib.figure import Figure

    table = {
        "step": [1, 2, 3, 4, 5, 6],
        "trial": [1, 1, 1, 2, 2, 3],
        "rules": [0, 1, 2, 2, 3, 3],
        "surprises": [0, 1, 1, 2, 2, 2],
        "rejected": [0, 0, 0, 0, 0, 0],
        "goal": [0, 0, 1, 0, 0, 1],  # trial 2 did not reach its goal
    }
    ax = Figure().subplots()
    session.draw_learning(ax, table)
    assert goal_lines(ax) == [3.0, 6.0]
    boundaries = sorted(float(np.asarray(line.get_xdata())[0]) for line in ax.lines[2:])
    assert boundaries == [3.0, 5.0]  # where trials 1 and 2 end
    unreached = dict(table, goal=[0] * 6)
    ax = Figure().subplots()
    session.draw_learning(ax, unreached)
    assert goal_lines(ax) == []
    assert "goal signal" not in legend_of(ax)


def test_the_printed_outputs_are_every_file_the_run_writes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    main(["run", "--max-actions", "20", "--trials", "1", "--out", str(out)])
    printed = capsys.readouterr().out
    listed = {Path(line.split(": ", 1)[1]).name for line in printed.splitlines() if ": " in line}
    written = {path.name for path in out.iterdir() if not path.name.startswith(".")}
    assert written <= listed, sorted(written - listed)
    assert {"learning.csv", "trace.csv", "learning.png", "trace.png"} <= listed


def test_trace_png_marks_the_goal_view_and_platform_from_summary_json(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import math

    from sbl.arena import ArenaConfig, topdown
    from sbl.arena.goal_view import goal_pose

    drawn: list[dict[str, Any]] = []
    draw = topdown.draw_arena

    def spy(ax: Any, config: Any, **kwargs: Any) -> None:
        drawn.append(kwargs)
        draw(ax, config, **kwargs)

    monkeypatch.setattr(topdown, "draw_arena", spy)
    shown, hidden = tmp_path / "shown", tmp_path / "hidden"
    small = ["--max-actions", "30", "--trials", "2"]
    main(["run", *small, "--out", str(shown)])
    main(["run", *small, "--goal", "hidden", "--out", str(hidden)])
    [visible, unseen] = drawn
    trials = json.loads((shown / "summary.json").read_text())["trials"]
    # Where the shown goal is seen from and which way it faces: the world's own goal view.
    x, y, heading = goal_pose(ArenaConfig(), (1.5, 1.5))
    assert [t["goal_pose"] for t in trials] == [[x, y, math.degrees(heading)]] * 2
    assert [t["platform"] for t in trials] == [[1.5, 1.5]] * 2
    # trace.png draws what summary.json says: the goal's pose and the platform.
    assert visible["goals"] == [pytest.approx((x, y, heading))]
    assert visible["platforms"] == [(1.5, 1.5, ArenaConfig().platform_radius)]
    assert len(visible["traces"]) == 2
    assert unseen["goals"] == [] and unseen["platforms"] == visible["platforms"]
    hidden_trials = json.loads((hidden / "summary.json").read_text())["trials"]
    assert all(t["goal_pose"] is None for t in hidden_trials)


def test_the_goal_views_wedge_reaches_the_walls() -> None:
    from matplotlib.figure import Figure

    from sbl.arena import ArenaConfig
    from sbl.arena.topdown import draw_arena

    ax = Figure().subplots()
    draw_arena(ax, ArenaConfig(), traces=[[(0.5, 0.5)]], labels=["t"], goals=[(1.0, 1.0, 0.0)])
    assert "goal view: seen from, facing" in legend_of(ax)
    [wedge] = ax.patches
    xs = np.asarray(wedge.get_path().vertices)[:, 0]
    assert xs.max() == pytest.approx(2.0)  # facing east, the view ends on the east wall


def test_the_learning_table_copies_nothing_a_step() -> None:
    # Issue 32: a long run's learning.csv and learning.png are made from the run's own count
    # arrays and the trials' lengths; the trial and goal columns are computed as read.
    from array import array

    from sbl.session import SessionResult, _learning_table

    class Trial:
        def __init__(self, actions: int, reached: bool) -> None:
            self.actions, self.reached = actions, reached
            self.rules = self.rejected = self.surprises = [0] * actions

    trials = (Trial(3, True), Trial(2, False), Trial(4, True))

    class Folder:
        rules = array("i", range(9))
        surprises = array("i", range(10, 19))
        rejected = array("i", [0] * 9)

    result = SessionResult.__new__(SessionResult)
    object.__setattr__(result, "trials", trials)
    object.__setattr__(result, "folder", Folder())
    table = _learning_table(result)
    assert list(table["step"]) == list(range(1, 10))
    assert list(table["trial"]) == [1, 1, 1, 2, 2, 3, 3, 3, 3]
    assert list(table["goal"]) == [0, 0, 1, 0, 0, 0, 0, 0, 1]
    assert [table["trial"][k] for k in range(9)] == list(table["trial"])
    assert table["trial"][-1] == 3 and table["goal"][2:9:3] == [1, 0, 1]
    assert table["rules"] is Folder.rules  # the run's own array, not a copy
    with pytest.raises(IndexError):
        table["trial"][9]
