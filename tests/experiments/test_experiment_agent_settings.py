"""``sbl experiment --set`` / ``--agent-config``: the SBL agent's settings reach its runs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import sbl.agent
from sbl.agent import AgentConfig
from sbl.cli import main
from sbl.errors import ConfigError
from sbl.experiments import get_experiment
from sbl.experiments.sweep import run_experiment
from sbl.experiments.watermaze import WaterMazeParams

TINY = WaterMazeParams(trials=2, block=1, max_actions=6)


@pytest.fixture
def built(monkeypatch: pytest.MonkeyPatch) -> list[AgentConfig]:
    # The config of every SBL agent the runs build (jobs=1 runs in this process).
    seen: list[AgentConfig] = []
    real = sbl.agent.build_agent

    def spy(*args: Any, **kwargs: Any) -> Any:
        agent = real(*args, **kwargs)
        seen.append(agent.config)
        return agent

    monkeypatch.setattr(sbl.agent, "build_agent", spy)
    return seen


def test_settings_reach_the_sbl_agent_and_key_its_runs(
    tmp_path: Path, built: list[AgentConfig]
) -> None:
    experiment = get_experiment("fig6a")
    kwargs: dict[str, Any] = {
        "seeds": 1,
        "out": tmp_path,
        "agents": ("sbl", "random"),
        "progress": False,
        "params": TINY,
    }
    settings = {"explorer.sweep.rate": 0.5, "goal.panorama.lines": 3}
    first = run_experiment(experiment, agent_settings=settings, **kwargs)
    assert first.ran == 2 * len(experiment.configs)
    assert built and all(
        c.explorer.of("sweep").rate == 0.5 and c.goal.of("panorama").lines == 3 for c in built
    )
    assert all(c.explorer.of("sweep").run == 8 for c in built)  # over the arena preset
    config = experiment.configs[0]
    sbl_part = json.loads(
        (tmp_path / "fig6a" / "runs" / config / "sbl" / "seed-0.json").read_text()
    )
    assert sbl_part["key"]["agent_settings"] == settings
    random_part = tmp_path / "fig6a" / "runs" / config / "random" / "seed-0.json"
    assert "agent_settings" not in json.loads(random_part.read_text())["key"]
    # The same settings reuse every run; other settings redo the SBL agent's runs only.
    built.clear()
    assert run_experiment(experiment, agent_settings=settings, **kwargs).ran == 0
    again = run_experiment(experiment, agent_settings={"explorer.sweep.rate": 0.25}, **kwargs)
    assert (again.ran, again.reused) == (len(experiment.configs), len(experiment.configs))
    assert built and all(
        c.explorer.of("sweep").rate == 0.25 and c.goal.of("panorama").lines == 6 for c in built
    )


def test_settings_without_the_sbl_agent_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="the SBL agent's, and it runs only random"):
        run_experiment(
            get_experiment("fig6a"),
            seeds=1,
            out=tmp_path,
            agents=("random",),
            progress=False,
            params=TINY,
            agent_settings={"explorer.sweep.rate": 0.5},
        )
    assert not (tmp_path / "fig6a").exists()


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (
            ["--set", "explorer.sweep.rat=0.5"],
            "--set explorer.sweep.rat=0.5: unknown agent setting "
            "'explorer.sweep.rat'; did you mean explorer.sweep.rate?",
        ),
        (
            ["--set", "explorer.sweep.rate=2"],
            "--set explorer.sweep.rate=2: explorer.sweep.rate: expected a number",
        ),
        (["--agents", "random", "--set", "explorer.sweep.rate=0.5"], "it runs only random"),
    ],
)
def test_the_command_refuses_in_one_line(
    args: list[str], expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(
            ["experiment", "fig6a", "--seeds", "1", "--no-progress", "--out", str(tmp_path), *args]
        )
    assert info.value.code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert expected in line


def test_the_command_reads_an_agent_config(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The file's settings are what the command hands the sweep.
    handed: dict[str, Any] = {}

    def fake(experiment: Any, **kwargs: Any) -> Any:
        handed.update(kwargs["agent_settings"])
        raise ConfigError("stop here")

    monkeypatch.setattr("sbl.cli.experiment_cmd.run_experiment", fake)
    file = tmp_path / "agent.toml"
    file.write_text("[explorer.sweep]\nrate = 0.2\n[planner.search]\nexpansions = 30\n")
    with pytest.raises(SystemExit):
        main(
            [
                *("experiment", "fig6a", "--agent-config", str(file)),
                *(
                    "--set",
                    "explorer.sweep.rate=0.1",
                    "--out",
                    str(tmp_path / "out"),
                    "--no-progress",
                ),
            ]
        )
    assert handed == {"explorer.sweep.rate": 0.1, "planner.search.expansions": 30}


def test_all_refuses_settings_no_experiment_uses(tmp_path: Path) -> None:
    from sbl.experiments.report import run_all

    with pytest.raises(ConfigError, match="no experiment runs it with these --agents"):
        run_all(
            seeds=1, out=tmp_path, agents=("random",), agent_settings={"explorer.sweep.rate": 0.5}
        )
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("where", ["REPORT.md", "fig6a/settings.toml", "link", "dotdot", "hard"])
def test_an_agent_config_among_the_outputs_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str
) -> None:
    # Issue 32: no input is ever an output (through `..`, symbolic or hard links), one line.
    out = tmp_path / "exp"
    (out / "fig6a").mkdir(parents=True)
    kept = tmp_path / "kept.toml"
    kept.write_text("[explorer]\nrate = 0.1\n")
    if where == "link":
        config = tmp_path / "link.toml"
        config.symlink_to(out / "fig6a" / "fig6a.csv")
        (out / "fig6a" / "fig6a.csv").write_text(kept.read_text())
    elif where == "dotdot":
        config = out / "fig6a" / ".." / "fig6a" / "a.toml"
        (out / "fig6a" / "a.toml").write_text(kept.read_text())
    elif where == "hard":
        config = kept
        (out / "fig6a" / "summary.md").hardlink_to(kept)
    else:
        config = out / where
        config.write_text(kept.read_text())
    with pytest.raises(SystemExit) as caught:
        name = "all" if where == "REPORT.md" else "fig6a"
        main(["experiment", name, "--seeds", "1", "--out", str(out), "--agent-config", str(config)])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--agent-config" in err, err
    assert "an output never replaces an input" in err
    assert not (out / "fig6a" / "INCOMPLETE").exists()  # no work began
