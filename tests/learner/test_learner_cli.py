"""``sbl learn``: the --json shape, exit 2 with file:line on bad input, nothing written then."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from learner_paper_logs import FIG3, log_lines

from sbl.cli import main


def write_lines(path: Path, lines: list[dict[str, object]]) -> Path:
    path.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    return path


def run(argv: list[str]) -> int:
    with pytest.raises(SystemExit) as stop:
        main(argv)
        raise SystemExit(0)
    code = stop.value.code
    return code if isinstance(code, int) else 1


def test_json_output_shape(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = write_lines(tmp_path / "fig3.jsonl", log_lines(FIG3))
    assert run(["learn", str(log), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"rules", "rejected", "surprises"}
    assert out["rejected"] == 0 and out["surprises"] == 1
    assert all(
        set(rule) == {"id", "action", "text", "successes", "failures", "sibling"}
        for rule in out["rules"]
    )
    texts = [rule["text"] for rule in out["rules"] if rule["action"] == "forward"]
    assert "(Red,%,0) ∧ ¬(White,%,0) → FORWARD → ¬(Red,↑) ∧ (White,~)" in texts
    siblings = {rule["id"]: rule["sibling"] for rule in out["rules"]}
    assert siblings[7] == 8 and siblings[8] == 7 and siblings[2] is None


def test_model_out_then_in_continues(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    lines = log_lines(FIG3)
    whole = write_lines(tmp_path / "whole.jsonl", lines)
    first = write_lines(tmp_path / "first.jsonl", lines[:3])
    rest = write_lines(tmp_path / "rest.jsonl", lines[2:])
    model = tmp_path / "model.json"
    assert run(["learn", str(whole), "--json"]) == 0
    expected = json.loads(capsys.readouterr().out)
    assert run(["learn", str(first), "--model-out", str(model)]) == 0
    assert "rules" in capsys.readouterr().out
    assert run(["learn", str(rest), "--model-in", str(model), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == expected


def test_malformed_line_exit_2_names_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = log_lines(FIG3)
    log = tmp_path / "log.jsonl"
    text = "".join(json.dumps(line) + "\n" for line in lines)
    log.write_text(text.replace('"size": 1300.0', '"size": "big"', 1), encoding="utf-8")
    model = tmp_path / "out.json"
    assert run(["learn", str(log), "--model-out", str(model)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"sbl: error: {log}:2: ") and err.count("\n") == 1
    assert not model.exists()


def test_truncated_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "log.jsonl"
    text = "".join(json.dumps(line) + "\n" for line in log_lines(FIG3))
    log.write_text(text[: len(text) - 20], encoding="utf-8")
    assert run(["learn", str(log)]) == 2
    assert f"{log}:4: not valid JSON" in capsys.readouterr().err


def test_unknown_operator_in_model_in(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = write_lines(tmp_path / "log.jsonl", log_lines(FIG3))
    model = tmp_path / "model.json"
    assert run(["learn", str(log), "--model-out", str(model)]) == 0
    capsys.readouterr()
    lines = model.read_text(encoding="utf-8").splitlines()
    bad = next(i for i, line in enumerate(lines) if '"id": 8,' in line)
    lines[bad] = lines[bad].replace('"op": "gt"', '"op": "bigger"', 1)
    model.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "out.json"
    assert run(["learn", str(log), "--model-in", str(model), "--model-out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"sbl: error: {model}:{bad + 1}: rule 8: unknown operator 'bigger'")
    assert not out.exists()


def test_text_output_lists_rules(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = write_lines(tmp_path / "log.jsonl", log_lines(FIG3))
    assert run(["learn", str(log), "--ascii"]) == 0
    out = capsys.readouterr().out
    assert "(Red,%,0) ^ !(White,%,0) -> FORWARD -> !(Red,up) ^ (White,~)" in out
    assert out.strip().splitlines()[-1].startswith("7 rules, 0 rejected, 1 surprises")


def test_unwritable_model_out_is_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = write_lines(tmp_path / "log.jsonl", log_lines(FIG3))
    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    assert run(["learn", str(log), "--model-out", str(blocker / "model.json")]) == 2
    assert (
        "--model-out" in (err := capsys.readouterr().err) and "cannot write the file there" in err
    )


def test_model_out_onto_the_log_or_the_model_in_is_refused_before_the_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 32: the input is often the only copy; no spelling of it is an output.
    log = write_lines(tmp_path / "log.jsonl", log_lines(FIG3))
    original = log.read_bytes()
    (tmp_path / "linked.jsonl").symlink_to(log)
    (tmp_path / "hard.jsonl").hardlink_to(log)
    (tmp_path / "sub").mkdir()
    for spelled in (log, tmp_path / "sub" / ".." / "log.jsonl", tmp_path / "linked.jsonl"):
        assert run(["learn", str(log), "--model-out", str(spelled)]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and captured.err.count("\n") == 1, captured
        assert f"--model-out {spelled}: is the input log" in captured.err
    assert run(["learn", str(tmp_path / "hard.jsonl"), "--model-out", str(log)]) == 2
    assert f"is the input log ({tmp_path / 'hard.jsonl'})" in capsys.readouterr().err
    assert log.read_bytes() == original
    model = tmp_path / "model.json"
    assert run(["learn", str(log), "--model-out", str(model)]) == 0
    capsys.readouterr()
    saved = model.read_bytes()
    assert run(["learn", str(log), "--model-in", str(model), "--model-out", str(model)]) == 2
    assert f"--model-out {model}: is the --model-in model" in capsys.readouterr().err
    assert model.read_bytes() == saved and log.read_bytes() == original
