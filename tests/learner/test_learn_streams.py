"""Issue 22: ``sbl learn`` validates and replays a log a line at a time.

The figure (resident memory for 200,000 lines within 1.5x that for 20,000) is
``benchmarks/learn_memory.py``'s; here, the mechanism: while the last step is learned, only a
handful of the log's entries are alive, however long the log.
"""

from __future__ import annotations

import gc
from pathlib import Path

import pytest

from sbl.cli import main
from sbl.learner import Learner
from sbl.runlog import LogEntry


def _log(path: Path, steps: int) -> Path:
    lines = [
        f'{{"scene": {{"Red": {{"size": {10 + k % 7}, "x": {k % 5}, "y": 1}}}}, "action": "f"}}\n'
        for k in range(steps)
    ]
    path.write_text("".join(lines) + '{"scene": {"Red": {"size": 3, "x": 1, "y": 1}}}\n')
    return path


def test_only_a_few_entries_are_alive_while_the_log_is_replayed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    steps = 400
    alive: list[int] = []
    observe = Learner.observe

    def counting(self: Learner, *args: object, **kwargs: object) -> object:
        if self.steps == steps - 1:  # the last step: count what the replay holds
            alive.append(sum(isinstance(o, LogEntry) for o in gc.get_objects()))
        return observe(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Learner, "observe", counting)
    gc.collect()
    before = sum(isinstance(o, LogEntry) for o in gc.get_objects())  # other tests' entries
    with pytest.raises(SystemExit) as stop:
        main(["learn", str(_log(tmp_path / "run.jsonl", steps))])
        raise SystemExit(0)
    assert stop.value.code == 0, capsys.readouterr().err
    assert f"{steps} steps" in capsys.readouterr().out
    assert alive and alive[0] - before <= 4, (alive, before)


def test_a_bad_last_line_is_found_before_anything_is_learned(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    log = _log(tmp_path / "run.jsonl", 50)
    with log.open("a") as handle:
        handle.write('{"scene": 1}\n')
    learned: list[object] = []
    monkeypatch.setattr(Learner, "observe", lambda self, *a: learned.append(a))
    with pytest.raises(SystemExit) as stop:
        main(["learn", str(log)])
    assert stop.value.code == 2 and learned == []
    assert "run.jsonl:52" in capsys.readouterr().err
