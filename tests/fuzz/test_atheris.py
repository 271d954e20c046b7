"""The atheris fuzzer of the file readers, with a small budget (skipped without atheris)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("atheris")

HARNESS = Path(__file__).with_name("atheris_inputs.py")
RUNS = 2000


def test_fuzzing_the_file_readers_finds_no_crash(tmp_path: Path) -> None:
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    # Seeds: one valid input of each kind, so that the fuzzer starts inside the formats.
    seeds = {
        "config": "[arena]\nsize = 2.0\n[camera]\nwidth = 32\n",
        "json": json.dumps({"arena": {"size": 2.0}}),
        "log": '{"scene": {"Red": {"size": 9, "x": 3, "y": 1}}, "action": "forward"}\n',
        "model": json.dumps({"format": "sbl-model", "version": 1, "rules": []}),
        "faults": "random-sensors=2@10,swap-left-right",
        "bom": "\ufeff" + '{"scene": {"a": {"value": 1}}, "action": "f"}\n{"scene": {}}\n',
        "dup": '{"format": "sbl-model", "format": "sbl-model", "rules": []}',
        "u2028": '{"scene": {"a\u2028b": {"value": 1}}}\n',
    }
    for name, text in seeds.items():
        (corpus / name).write_text(text, encoding="utf-8")
    done = subprocess.run(
        [sys.executable, str(HARNESS), f"-runs={RUNS}", "-seed=1", "-max_len=512", str(corpus)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert f"Done {RUNS} runs" in done.stderr or "DONE" in done.stderr, done.stderr[-2000:]
