"""The learner caps the rules it keeps (LearnerConfig.max_rules), and counts what it refused."""

from __future__ import annotations

import json
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest

from sbl.cli import main
from sbl.errors import ConfigError
from sbl.learner import Learner, LearnerConfig
from sbl.learner.checks import check_learner
from sbl.percepts import Blob, Scene, Sensor
from sbl.runlog import LogEntry, write_log


def walk(steps: int, seed: int = 0) -> list[tuple[Scene, str]]:
    """Two walls and a noisy sensor that move with the actions: many rules, many surprises."""
    rng = np.random.default_rng(seed)
    out = []
    x = 30.0
    for _ in range(steps + 1):
        action = ("left", "right", "forward")[int(rng.integers(3))]
        scene = Scene(
            {
                "Red": Blob(300 + 40 * rng.random(), x, 20 + rng.random() * 4),
                "Green": Blob(200 + 40 * rng.random(), 60 - x, 22.0),
                "noise": Sensor(float(rng.random())),
            }
        )
        out.append((scene, action))
        x = min(60.0, max(0.0, x + (5 if action == "left" else -5 if action == "right" else 0)))
    return out


def learn(config: LearnerConfig, steps: int = 150) -> tuple[Learner, list[int], int]:
    learner = Learner(config)
    sizes, capped = [], 0
    for (before, action), (after, _) in pairwise(walk(steps)):
        report = learner.observe(before, action, after)
        sizes.append(len(learner.rules))
        capped += report.capped
    return learner, sizes, capped


def test_the_cap_holds_and_what_it_refused_is_counted() -> None:
    learner, sizes, capped = learn(LearnerConfig(max_rules=12))
    assert max(sizes) <= 12
    assert learner.capped_count > 0
    assert capped == learner.capped_count  # the step reports add up to the learner's count
    assert learner.state().capped_count == learner.capped_count
    assert check_learner(learner) == []


def test_the_default_cap_does_not_bite_and_changes_nothing() -> None:
    free, free_sizes, _ = learn(LearnerConfig())
    roomy, _, _ = learn(LearnerConfig(max_rules=max(free_sizes)))
    assert free.capped_count == 0
    assert roomy.capped_count == 0
    assert free.dumps() == roomy.dumps().replace(f', "max_rules": {max(free_sizes)}', "")


def test_saved_models_keep_the_cap_and_its_count_and_leave_defaults_out() -> None:
    capped, _, _ = learn(LearnerConfig(max_rules=12))
    again = Learner.from_json(json.loads(capped.dumps()))
    assert again.config.max_rules == 12
    assert again.capped_count == capped.capped_count
    default, _, _ = learn(LearnerConfig())
    saved = json.loads(default.dumps())
    assert "max_rules" not in saved["config"]  # models saved with the defaults read as before
    assert "capped" not in saved["state"]
    assert Learner.from_json(saved).config == LearnerConfig()


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_the_cap_must_be_a_whole_number_of_at_least_one(bad: object) -> None:
    with pytest.raises(ConfigError, match="max_rules"):
        LearnerConfig(max_rules=bad)  # type: ignore[arg-type]


def test_sbl_learn_shows_what_the_cap_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "walk.jsonl"
    write_log(log, [LogEntry(scene, action) for scene, action in walk(150)])
    model = tmp_path / "empty.json"
    Learner(LearnerConfig(max_rules=12)).save(model)
    with pytest.raises(SystemExit) as stop:
        main(["learn", str(log), "--model-in", str(model), "--json"])
        raise SystemExit(0)  # main returns when it succeeds without exiting
    assert stop.value.code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert len(out["rules"]) <= 12
    assert out["capped"] > 0


def test_sbl_runs_summary_counts_the_cap_only_when_it_bites() -> None:
    from sbl.agent import build_agent
    from sbl.arena import ArenaEnv
    from sbl.learner import LearnerConfig
    from sbl.session import run_session, summary

    env = ArenaEnv()
    plain = run_session(seed=0, trials=1, max_actions=20)
    assert "capped" not in summary(plain)
    tight = build_agent(env.action_names, seed=0, preset="arena")
    tight.learner = type(tight.learner)(LearnerConfig(max_rules=3))
    capped = summary(run_session(seed=0, trials=1, max_actions=20, agent=tight))
    assert capped["capped"] > 0 and capped["rules"] <= 3
