"""Each experiment writes its documented CSV, plots and report; resumes; rejects bad names.

Tiny parameters, and the SBL agent replaced by a stand-in (random actions, the real learner) so
these tests check the plumbing quickly and whatever the state of the planner.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import sbl.baselines
from sbl.cli import main
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.csvio import read_csv
from sbl.experiments.fig5a import Fig5aParams
from sbl.experiments.fig5b import Fig5bParams, action_sequence
from sbl.experiments.report import run_all
from sbl.experiments.stats import mean_ci
from sbl.experiments.sweep import run_experiment
from sbl.experiments.table1 import Table1Params
from sbl.experiments.training import TrainingParams
from sbl.experiments.watermaze import WaterMazeParams
from sbl.learner.learner import Learner
from sbl.percepts import Scene

TINY: dict[str, Any] = {
    "fig5a": Fig5aParams(steps=5),
    "fig5b": Fig5bParams(steps=6),
    "table1": Table1Params(trials=3, fault_trial=1, max_actions=8),
    "fig6a": WaterMazeParams(trials=4, block=2, max_actions=8),
    "fig6b": WaterMazeParams(trials=4, block=2, max_actions=8),
    "fig7": WaterMazeParams(trials=4, block=2, max_actions=8),
    "training": TrainingParams(trials=4, max_actions=8),
}
#: experiment -> (trials or steps per run, the CSV's per-run index column)
PER_RUN = {
    "fig5a": (5, "step"),
    "fig5b": (6, "step"),
    "table1": (3, "trial"),
    "fig6a": (4, "trial"),
    "fig6b": (4, "trial"),
}


class StandInSbl:
    """Random actions and the real learner: rules to count without the planner."""

    name = "sbl"

    def __init__(self, action_names: Sequence[str], seed: int) -> None:
        self.action_names = tuple(action_names)
        self.learner = Learner()
        self._rng = np.random.default_rng(seed)

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        pass

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        return self.action_names[int(self._rng.integers(len(self.action_names)))]

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        self.learner.observe(before, action, after)

    def end_trial(self, reached: bool) -> None:
        pass


@pytest.fixture(autouse=True)
def stand_in_sbl(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    factories = dict(sbl.baselines._FACTORIES)
    factories["sbl"] = lambda names, seed, config: StandInSbl(names, seed)
    monkeypatch.setattr(sbl.baselines, "_FACTORIES", factories)
    yield


def _agents(name: str) -> tuple[str, ...]:
    return ("sbl",) if name in ("fig5a", "fig5b") else ("sbl", "random", "oracle")


_TRIAL = "reached,actions,oracle_actions,rules_max,rules_mean,rules_end,rejected_end,surprises_end"
_MAZE = "config,agent,seed,trial,block,start_x,start_y,start_heading_deg,platform_x,platform_y"
#: The first line of each CSV, as the module docstrings document it (what users' scripts read).
HEADERS = {
    "fig5a": "config,n_actions,agent,seed,step,action,rules,rejected,surprises",
    "fig5b": "config,kind,n_sensors,agent,seed,step,action,rules,rejected,surprises",
    "table1": f"config,agent,seed,trial,after_fault,start_x,start_y,start_heading_deg,{_TRIAL}",
    "fig6a": f"{_MAZE},{_TRIAL}",
    "fig6b": f"{_MAZE},{_TRIAL}",
}


@pytest.mark.parametrize("name", list(PER_RUN))
def test_csv_has_the_documented_columns_and_one_row_per_key(name: str, tmp_path: Path) -> None:
    experiment = get_experiment(name)
    agents = _agents(name)
    result = run_experiment(
        experiment, seeds=2, out=tmp_path, agents=agents, progress=False, params=TINY[name]
    )
    assert result.csv.read_text().splitlines()[0] == HEADERS[name]
    rows = read_csv(result.csv)
    per_run, index = PER_RUN[name]
    keys = [(r["config"], r["agent"], r["seed"], r[index]) for r in rows]
    assert len(keys) == len(set(keys))
    # Every run has every trial (fig5a, fig5b: every step of the fixed sequence, no platform).
    assert len(rows) == len(experiment.configs) * len(agents) * 2 * per_run
    assert {r["agent"] for r in rows} == set(agents)
    assert {r["config"] for r in rows} == set(experiment.configs)
    for plot in result.plots:
        assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result.plots


def test_fig5b_plays_the_same_actions_in_every_configuration(tmp_path: Path) -> None:
    result = run_experiment(
        get_experiment("fig5b"), seeds=1, out=tmp_path, progress=False, params=TINY["fig5b"]
    )
    rows = read_csv(result.csv)
    expected = action_sequence(0, 6)
    for config in get_experiment("fig5b").configs:
        assert [r["action"] for r in rows if r["config"] == config] == expected
    # Constant sensors change nothing for the learner: the same rule counts step by step.
    counts = {c: [r["rules"] for r in rows if r["config"] == c] for c in ("none", "const-3")}
    assert counts["none"] == counts["const-3"]


def test_table1_marks_the_trials_after_the_fault(tmp_path: Path) -> None:
    result = run_experiment(
        get_experiment("table1"),
        seeds=1,
        out=tmp_path,
        agents=("random",),
        progress=False,
        params=TINY["table1"],
    )
    rows = read_csv(result.csv)
    flags = {(r["config"], r["trial"]): r["after_fault"] for r in rows}
    assert flags[("rotate-camera", "0")] == "false" and flags[("rotate-camera", "1")] == "true"
    assert flags[("none", "2")] == "false"


def test_fig7_writes_one_row_per_pose_and_a_picture(tmp_path: Path) -> None:
    result = run_experiment(
        get_experiment("fig7"), seeds=3, out=tmp_path, progress=False, params=TINY["fig7"]
    )
    header = "config,agent,seed,trial,step,x,y,heading_deg,platform_x,platform_y,reached"
    assert result.csv.read_text().splitlines()[0] == header
    rows = read_csv(result.csv)
    assert {r["seed"] for r in rows} == {"0"}
    for trial in range(4):
        steps = [int(r["step"]) for r in rows if r["trial"] == str(trial)]
        assert steps == list(range(len(steps))) and 1 <= len(steps) <= 9
    assert [p.name for p in result.plots] == ["fig7-sbl.png"]


def test_resume_skips_finished_runs_and_redoes_changed_ones(tmp_path: Path) -> None:
    experiment = get_experiment("fig6a")
    kwargs: dict[str, Any] = {"seeds": 2, "out": tmp_path, "agents": ("random",), "progress": False}
    first = run_experiment(experiment, params=TINY["fig6a"], **kwargs)
    assert (first.ran, first.reused) == (2, 0)
    part = tmp_path / "fig6a" / "runs" / "start-moves" / "random" / "seed-1.json"
    part.unlink()
    again = run_experiment(experiment, params=TINY["fig6a"], **kwargs)
    assert (again.ran, again.reused) == (1, 1)
    assert again.csv.read_text() == first.csv.read_text()
    changed = dataclasses.replace(TINY["fig6a"], max_actions=5)
    assert run_experiment(experiment, params=changed, **kwargs).ran == 2


def test_results_are_deterministic_across_processes(tmp_path: Path) -> None:
    experiment = get_experiment("fig6b")
    kwargs: dict[str, Any] = {"seeds": 2, "agents": ("random", "qlearning"), "progress": False}
    one = run_experiment(experiment, out=tmp_path / "a", jobs=1, params=TINY["fig6b"], **kwargs)
    two = run_experiment(experiment, out=tmp_path / "b", jobs=2, params=TINY["fig6b"], **kwargs)
    assert one.csv.read_text() == two.csv.read_text()


def test_all_writes_a_report_with_every_experiment(tmp_path: Path) -> None:
    report = run_all(seeds=1, out=tmp_path, agents=("sbl", "random"), progress=False, params=TINY)
    text = report.read_text()
    for name in EXPERIMENT_NAMES:
        assert (tmp_path / name / f"{name}.csv").exists()
        assert f"]({name}/" in text
    assert "420/148/88" in text and "## Checks:" in text
    assert "NOT MEASURED" in text  # the timing check needs 10 seeds and 2 jobs


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["experiment", "fig8"], "unknown experiment 'fig8'"),
        (["experiment", "fig6a", "--agents", "sbl,greedy"], "unknown agent 'greedy'"),
        (["experiment", "fig5a", "--agents", "random"], "measures only agents sbl"),
        (["experiment", "fig6a", "--seeds", "0"], "--seeds must be at least 1"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_mean_ci_is_a_bootstrap_interval_inside_the_values() -> None:
    mean, lo, hi = mean_ci([2.0, 4.0, 6.0, 8.0, 10.0])
    assert mean == 6.0
    # The standard error is 1.26 (population sd 2.83 / sqrt 5): about 1.96 of it each side.
    assert 3.0 < lo < mean < hi < 9.0
    assert mean - lo == pytest.approx(hi - mean, abs=0.5)


def test_fresh_recomputes_stored_runs(tmp_path: Path) -> None:
    experiment = get_experiment("fig6b")
    kwargs: dict[str, Any] = {"seeds": 1, "out": tmp_path, "agents": ("random",), "progress": False}
    assert run_experiment(experiment, params=TINY["fig6b"], **kwargs).ran == 1
    assert run_experiment(experiment, params=TINY["fig6b"], **kwargs).ran == 0
    assert run_experiment(experiment, params=TINY["fig6b"], fresh=True, **kwargs).ran == 1
