"""Issue 30: machine-readable output is clean, and a closed pipe ends quietly.

With ``--json`` (``sbl run``, ``sbl learn``, ``sbl arena``, ``sbl experiment``) standard output
holds exactly one JSON document, one line (so readers of the last line still work), and the lines
for a person go to standard error, the same lines as without ``--json``. A reader that goes away
(``| head -1``, ``| head -c 10``) ends the command with status 141 and nothing on standard error.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import sbl.cli.experiment_cmd
from sbl.cli import CLOSED_PIPE_STATUS, main
from sbl.experiments import get_experiment
from sbl.experiments.spec import Experiment
from sbl.experiments.watermaze import WaterMazeParams

SHORT = ["--trials", "1", "--max-actions", "3"]
LOG = (
    '{"scene": {"Red": {"size": 9, "x": 3, "y": 1}}, "action": "forward"}\n'
    '{"scene": {"Red": {"size": 12, "x": 3, "y": 1}}}\n'
)
SRC = Path(__file__).resolve().parents[1] / "src"


def _sbl(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[str, str]:
    """``sbl ARGV`` in this process, which must succeed: its standard output and error."""
    assert main(argv) is None
    captured = capsys.readouterr()
    return captured.out, captured.err


def _one_document(out: str) -> dict[str, Any]:
    assert out.endswith("\n") and out.count("\n") == 1, out
    obj = json.loads(out)
    assert isinstance(obj, dict)
    return obj


def test_run_json_is_alone_on_stdout_and_the_same_lines_go_to_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "run")
    text, nothing = _sbl(["run", *SHORT, "--out", out], capsys)
    assert nothing == ""
    stdout, stderr = _sbl(["run", *SHORT, "--out", out, "--json"], capsys)
    summary = _one_document(stdout)
    # The document is what it was (the summary.json of the run), the human lines unchanged.
    assert summary == json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert set(summary) >= {"seed", "trials", "rules", "rules_max", "rules_avg", "surprises"}
    assert stderr == text
    assert stderr.startswith("trial 1: goal ") and "    rules: " in stderr


def test_learn_json_is_alone_on_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "run.jsonl"
    log.write_text(LOG, encoding="utf-8")
    stdout, stderr = _sbl(["learn", str(log), "--json"], capsys)
    learned = _one_document(stdout)
    assert learned["rules"] and stderr == ""
    text, _ = _sbl(["learn", str(log)], capsys)
    listed = text.splitlines()[: len(learned["rules"])]
    assert all(rule["text"] in line for rule, line in zip(learned["rules"], listed, strict=True))


def test_arena_json_is_alone_on_stdout_and_the_same_lines_go_to_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "arena"
    text, _ = _sbl(["arena", "--steps", "5", "--out", str(out)], capsys)
    stdout, stderr = _sbl(["arena", "--steps", "5", "--out", str(out), "--json"], capsys)
    walk = _one_document(stdout)
    assert stderr == text and text.startswith("5 steps, ")
    files = {"frames": out / "frames.jsonl", "camera": out / "camera.png"}
    files["topdown"] = out / "topdown.png"
    assert walk == {
        "seed": 0,
        "steps": 5,
        "goal_frames": int(text.split(", ")[1].split()[0]),
        "files": {name: str(path) for name, path in files.items()},
    }
    assert all(path.is_file() for path in files.values())
    assert len((out / "frames.jsonl").read_text(encoding="utf-8").splitlines()) == 6


def _tiny(name: str) -> Experiment:
    params = WaterMazeParams(trials=2, block=1, max_actions=6)
    return dataclasses.replace(get_experiment(name), params=params)


def test_experiment_json_is_alone_on_stdout_and_the_same_lines_go_to_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sbl.cli.experiment_cmd, "get_experiment", _tiny)
    argv = ["experiment", "fig6a", "--seeds", "2", "--agents", "random", "--no-progress"]
    argv += ["--out", str(tmp_path)]
    text, _ = _sbl(argv, capsys)
    stdout, stderr = _sbl([*argv, "--json"], capsys)
    done = _one_document(stdout)
    assert stderr.replace("0 runs computed, 2 reused", "") == text.replace(
        "2 runs computed, 0 reused", ""
    )
    assert done["name"] == "fig6a" and (done["ran"], done["reused"]) == (0, 2)
    assert Path(done["csv"]).is_file() and f"data: {done['csv']}\n" in stderr
    assert done["plots"] and all(Path(plot).is_file() for plot in done["plots"])
    verdicts = [f"{c['verdict']} {c['claim']}: {c['detail']}" for c in done["checks"]]
    lines = text.splitlines()[1:]  # after the runs computed and reused: the data, plots, checks
    assert verdicts == [line for line in lines if not line.startswith(("data: ", "plot: "))]


def _into_closed_pipe(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    # `sbl ARGV | head -0`: the reader is gone before the first byte is written.
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        return subprocess.run(
            [sys.executable, "-m", "sbl", *argv],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            cwd=cwd,
            env={**os.environ, "PYTHONPATH": str(SRC)},
        )
    finally:
        os.close(write_end)


def test_learn_into_a_closed_pipe_ends_quietly_with_141(tmp_path: Path) -> None:
    (tmp_path / "run.jsonl").write_text(LOG, encoding="utf-8")
    for argv in (["learn", "run.jsonl"], ["learn", "run.jsonl", "--json"]):
        done = _into_closed_pipe(argv, tmp_path)
        assert (done.returncode, done.stderr) == (CLOSED_PIPE_STATUS, ""), argv


def test_run_json_into_a_closed_pipe_ends_quietly_and_its_folder_is_whole(tmp_path: Path) -> None:
    done = _into_closed_pipe(["run", *SHORT, "--out", "run", "--json"], tmp_path)
    assert done.returncode == CLOSED_PIPE_STATUS
    # The human lines went to standard error; no error line, no traceback followed them.
    assert done.stderr.startswith("trial 1: goal ") and "sbl: error" not in done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "run" / "summary.json").is_file()
    assert not (tmp_path / "run" / "INCOMPLETE").exists()


def test_run_json_piped_to_a_reader_of_ten_bytes(tmp_path: Path) -> None:
    # `sbl run --json | head -c 10`: the reader takes ten bytes and goes.
    with subprocess.Popen(
        [sys.executable, "-m", "sbl", "run", *SHORT, "--out", "run", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(SRC)},
    ) as sbl_run:
        assert sbl_run.stdout is not None and sbl_run.stderr is not None
        first = sbl_run.stdout.read(10)
        sbl_run.stdout.close()
        err = sbl_run.stderr.read().decode()
        code = sbl_run.wait(timeout=300)
    assert first == b'{"seed": 0'
    # Whether the line fitted in the pipe before the reader went is the kernel's race.
    assert code in (0, CLOSED_PIPE_STATUS), err
    assert "sbl: error" not in err and "Traceback" not in err
