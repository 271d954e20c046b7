"""``sbl run``'s outputs: checked before any work, streamed, complete or visibly incomplete."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from session_runs import SHORT, sbl_run

from sbl.io import atomic_write_text
from sbl.runfiles import INCOMPLETE


def _bad_outputs(tmp_path: Path) -> list[tuple[list[str], str]]:
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere" / "at-all")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    return [
        (["--out", ""], "--out: the path is empty"),
        (["--out", "   "], "--out: the path is empty"),
        (["--out", str(a_file)], "not a folder"),
        (["--out", str(a_file / "under")], "is a file"),
        (["--out", "/dev/null"], "not a folder"),
        (["--out", str(dangling)], "dangling symbolic link"),
        (["--out", str(locked / "out")], "cannot write into"),
        (["--model-out", str(tmp_path)], "--model-out"),
        (["--model-out", str(a_file / "agent.json")], "--model-out"),
        (["--model-out", ""], "--model-out: the path is empty"),
        (["--seed", "-1"], "--seed must be between 0 and 2**63 - 1"),
        (["--seed", str(2**70)], "--seed must be between"),
        (["--trials", "1000000000"], "--trials must be at most"),
        (["--max-actions", "100000000000"], "--max-actions must be at most"),
    ]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into any folder")
def test_an_unwritable_folder_is_refused_before_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    code, err = sbl_run(["--out", str(locked / "out"), *SHORT], capsys)
    assert code == 2 and len(err) == 1 and "cannot write into" in err[0]


def test_bad_output_paths_and_counts_are_one_line_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for args, message in _bad_outputs(tmp_path):
        if "locked" in " ".join(args) and os.geteuid() == 0:
            continue  # root writes anywhere; the test above covers it for other users
        out = [] if "--out" in args else ["--out", str(tmp_path / "never")]
        code, err = sbl_run([*SHORT, *out, *args], capsys)
        assert code == 2, args
        assert len(err) == 1 and message in err[0], (args, err)
        assert not (tmp_path / "never").exists(), args
    assert not Path(INCOMPLETE).exists()


def test_a_finished_run_is_whole_and_a_failed_one_is_marked_and_keeps_the_old_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    code, _ = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 0
    names = {p.name for p in out.iterdir()}
    assert {"rules.txt", "model.json", "log.jsonl", "trace.csv", "summary.json"} <= names
    assert INCOMPLETE not in names and not any(n.endswith((".tmp", ".partial")) for n in names)
    old_log = (out / "log.jsonl").read_bytes()
    stale = out / ".rules.txt.0123456789ab.tmp"  # what a killed atomic write leaves
    atomic_write_text(stale, "half")
    # A model that cannot be read fails after the folder is checked but before the run.
    bad_model = tmp_path / "bad.json"
    bad_model.write_text("{")
    code, err = sbl_run(["--out", str(out), "--model-in", str(bad_model), *SHORT], capsys)
    assert code == 2 and len(err) == 1
    assert (out / "log.jsonl").read_bytes() == old_log
    assert stale.exists()  # nothing was started, so nothing was swept either
    code, _ = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 0 and not stale.exists()


def test_sigterm_leaves_no_temporary_and_marks_the_folder_incomplete(tmp_path: Path) -> None:
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "sbl", "run", "--out", str(out), "--max-actions", "100000"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )

    def partial() -> Path | None:
        found = sorted(out.glob(".log.jsonl.*.partial")) if out.is_dir() else []
        return found[0] if found else None

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        log = partial()
        if log is not None and log.stat().st_size >= 2000:
            break
        time.sleep(0.1)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143, err
    assert err.strip().splitlines()[-1] == "sbl: terminated"
    names = {p.name for p in out.iterdir()}
    assert INCOMPLETE in names and "summary.json" not in names
    assert not any(n.endswith(".tmp") for n in names)
    # The log so far is there and readable, line by line.
    log = partial()
    assert log is not None
    lines = log.read_text(encoding="utf-8").splitlines()
    assert len(lines) > 5 and all(line.startswith('{"scene"') for line in lines[:-1])


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE as on Linux")
def test_a_full_disk_is_one_line(tmp_path: Path) -> None:
    # ulimit -f: writes past the limit fail with EFBIG (Python ignores SIGXFSZ).
    script = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))\n"
        "from sbl.cli import main\n"
        f"main(['run', '--out', {str(tmp_path / 'out')!r}, '--trials', '1'])\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    err = done.stderr.strip().splitlines()
    assert len(err) == 1 and "File too large" in err[0] and "Traceback" not in done.stderr
    assert str(tmp_path / "out") in err[0]  # the file that could not be written is named
    assert (tmp_path / "out" / INCOMPLETE).exists()


@settings(max_examples=15)
@given(
    option=st.sampled_from(["--seed", "--trials", "--max-actions", "--dwell", "--out", "--faults"]),
    value=st.one_of(
        st.integers(min_value=-(2**80), max_value=2**80).map(str),
        st.text(max_size=12).filter(lambda t: not t.startswith("-")),
    ),
)
def test_any_option_value_runs_or_is_one_line(
    tmp_path_factory: pytest.TempPathFactory, option: str, value: str
) -> None:
    folder = tmp_path_factory.mktemp("fuzz")
    out = [] if option == "--out" else ["--out", str(folder / "out")]
    cap = [] if option in ("--trials", "--max-actions") else ["--max-actions", "2"]
    trials = [] if option == "--trials" else ["--trials", "1"]
    args = [option, value, *out, *cap, *trials]
    # Valid but long runs are cut: the fuzzing is about input handling, not learning.
    if option in ("--trials", "--max-actions") and value.isdigit() and int(value) > 5:
        return
    if option == "--out" and value.strip():
        args[1] = str(folder / value.replace("\x00", ""))
    done = subprocess.run(
        [sys.executable, "-m", "sbl", "run", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=folder,
    )
    assert done.returncode in (0, 2), (args, done.stderr)
    assert "Traceback" not in done.stderr, (args, done.stderr)
    if done.returncode == 2:
        assert len(done.stderr.strip().splitlines()) == 1, (args, done.stderr)
