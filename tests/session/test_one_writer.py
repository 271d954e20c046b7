"""Issue 22: no run corrupts another; a failed run leaves the previous one byte for byte.

One writer a folder (the lock of ``sbl run`` and ``sbl experiment``), temporaries that never
follow a planted symbolic link, every output staged and renamed only when the last is written
(tried on a real full file system: a small tmpfs), and ``--model-out`` refused where it would
overwrite one of the run's own files.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from session_runs import SHORT, sbl_run

from sbl.cli import main
from sbl.learner import Learner
from sbl.runfiles import INCOMPLETE

# The lock file's name (sbl.folderlock.LOCK_NAME; spelled out so that each test runs, and fails,
# on code without the lock).
LOCK_NAME = ".sbl-lock"

# A run long enough to be caught in the middle (it streams its log until killed).
LONG = ["--trials", "200", "--max-actions", "100000"]


def _contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.fixture
def long_run(tmp_path: Path) -> Iterator[tuple[subprocess.Popen[str], Path]]:
    out = tmp_path / "busy"
    process = subprocess.Popen(
        [sys.executable, "-m", "sbl", "run", "--out", str(out), *LONG],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any(out.glob(".log.jsonl.*.partial")):
        time.sleep(0.1)
    try:
        yield process, out
    finally:
        process.kill()
        process.communicate(timeout=60)


def test_a_second_run_into_a_busy_folder_ends_at_once_naming_the_holder(
    long_run: tuple[subprocess.Popen[str], Path], capsys: pytest.CaptureFixture[str]
) -> None:
    process, out = long_run
    assert (out / LOCK_NAME).read_text().strip() == str(process.pid)
    before = {p.name for p in out.iterdir()}
    started = time.monotonic()
    code, err = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 2 and len(err) == 1, err
    assert f"sbl process {process.pid} is writing this folder" in err[0]
    assert time.monotonic() - started < 30
    # Nothing of the refused run is in the folder: the busy one's files are its own.
    assert {p.name for p in out.iterdir()} == before
    assert process.poll() is None


def test_a_sweep_into_a_busy_folder_ends_at_once(
    long_run: tuple[subprocess.Popen[str], Path], capsys: pytest.CaptureFixture[str]
) -> None:
    process, out = long_run
    with pytest.raises(SystemExit) as info:
        main(["experiment", "fig5a", "--seeds", "1", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and len(err) == 1, err
    assert f"sbl process {process.pid}" in err[0]
    assert not (out / "fig5a").exists()


def test_two_sweeps_into_one_folder_are_one_writer(tmp_path: Path) -> None:
    from sbl.folderlock import hold_folder

    out = tmp_path / "sweep"
    out.mkdir()
    with hold_folder(out):  # as the first sweep holds it
        done = subprocess.run(
            [sys.executable, "-m", "sbl", "experiment", "fig5a", "--seeds", "1", "--out", str(out)],
            capture_output=True,
            text=True,
            timeout=300,
        )
    assert done.returncode == 2 and "is writing this folder" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (out / "fig5a").exists()


def test_the_lock_of_a_dead_process_is_taken_over(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    # A command killed by SIGKILL leaves its lock file, with its pid; the kernel dropped the lock.
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        text=True,
        capture_output=True,
        check=True,
    )
    out.mkdir()
    (out / LOCK_NAME).write_text(done.stdout)
    code, err = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 0, err
    assert (out / "summary.json").exists() and not (out / LOCK_NAME).exists()


def test_the_lock_is_reentrant_in_one_process_and_exclusive_between_processes(
    tmp_path: Path,
) -> None:
    from sbl.folderlock import LOCK_NAME as NAME
    from sbl.folderlock import lock_folder

    assert NAME == LOCK_NAME
    first = lock_folder(tmp_path)
    second = lock_folder(tmp_path)  # sbl experiment all, then each experiment
    second.release()
    probe = [
        sys.executable,
        "-c",
        f"from sbl.folderlock import lock_folder; lock_folder({str(tmp_path)!r})",
    ]
    held = subprocess.run(probe, capture_output=True, text=True)
    assert held.returncode != 0 and "is writing this folder" in held.stderr
    first.release()
    first.release()  # a second release does nothing
    assert subprocess.run(probe, capture_output=True, text=True).returncode == 0


def test_planted_symlinks_are_never_written_through(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "shared"
    out.mkdir()
    victim = tmp_path / "bashrc"
    victim.write_text("precious\n")
    names = [".log.jsonl.partial", ".trace.csv.partial", LOCK_NAME, ".rules.txt.partial"]
    for name in names:
        (out / name).symlink_to(victim)
    code, err = sbl_run(["--out", str(out), *SHORT], capsys)
    # The lock file is itself a planted link: refused (O_NOFOLLOW), never followed.
    assert code == 2 and len(err) == 1 and LOCK_NAME in err[0], err
    assert victim.read_text() == "precious\n"
    (out / LOCK_NAME).unlink()
    code, err = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 0, err
    assert victim.read_text() == "precious\n"
    assert (out / "log.jsonl").is_file() and not (out / "log.jsonl").is_symlink()


def test_model_out_onto_one_of_the_runs_outputs_is_refused_before_the_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    for name in ("log.jsonl", "model.json", "summary.json", "rules.txt"):
        code, err = sbl_run(["--out", str(out), "--model-out", str(out / name), *SHORT], capsys)
        assert code == 2 and len(err) == 1, err
        assert f"is the run's own {name}" in err[0]
        assert not out.exists()  # refused before any work
    # Through another spelling of the same path, and through a hard link.
    code, err = sbl_run(["--out", str(out), *SHORT], capsys)
    assert code == 0
    (tmp_path / "alias.json").hardlink_to(out / "model.json")
    for model_out in (str(out / ".." / "out" / "model.json"), str(tmp_path / "alias.json")):
        code, err = sbl_run(["--out", str(out), "--model-out", model_out, *SHORT], capsys)
        assert code == 2 and "is the run's own model.json" in err[0], err


def test_no_input_of_a_run_is_one_of_its_outputs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 32: the config and the saved state read are never replaced by the run.
    out = tmp_path / "out"
    code, _ = sbl_run(
        ["--out", str(out), "--model-out", str(tmp_path / "state.json"), *SHORT], capsys
    )
    assert code == 0
    state = tmp_path / "state.json"
    config = tmp_path / "arena.toml"
    config.write_text("# the arena as it is\n")
    (tmp_path / "hard.toml").hardlink_to(config)
    before = {p: p.read_bytes() for p in (state, config, out / "model.json")}
    cases = [
        (["--config", str(config), "--model-out", str(config)], "--model-out", "is the --config"),
        (
            ["--config", str(config), "--model-out", str(tmp_path / "hard.toml")],
            "--model-out",
            "is the --config",
        ),
        (["--model-in", str(state), "--model-out", str(state)], "--model-out", "is the --model-in"),
        (
            ["--model-in", str(out / "model.json")],
            f"--out {out}: {out / 'model.json'}",
            "is the --model-in",
        ),
        (
            ["--model-in", str(tmp_path / "out" / ".." / "out" / "log.jsonl")],
            "--out",
            "is the --model-in",
        ),
    ]
    # The lock file is written in place (its holder's pid): a state there would be overwritten.
    lock = out / ".sbl-lock"
    lock.write_bytes(state.read_bytes())
    before[lock] = lock.read_bytes()
    cases.append((["--model-in", str(lock)], f"--out {out}: {lock}", "is the --model-in"))
    for argv, option, what in cases:
        code, err = sbl_run(["--out", str(out), *argv, *SHORT], capsys)
        assert code == 2 and len(err) == 1, err
        assert err[0].startswith(f"sbl: error: {option}") and what in err[0], err
    assert {p: p.read_bytes() for p in before} == before


def test_model_json_has_one_rule_a_line_and_loads_as_a_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    code, _ = sbl_run(["--out", str(out), "--trials", "1", "--max-actions", "40"], capsys)
    assert code == 0
    text = (out / "model.json").read_text(encoding="utf-8")
    learner = Learner.load(out / "model.json")
    assert len(learner.rules) > 1
    assert len(text.splitlines()) == len(learner.rules) + 6  # 4 head lines, rules [ and ]}
    assert text == learner.dumps()


def _mount_tmpfs(folder: Path, size: str) -> None:
    if sys.platform != "linux" or os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs Linux and root")
    folder.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "4m")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def _fill(disk: Path, leave: int) -> None:
    # Everything but ``leave`` bytes of the file system taken by one file.
    stats = os.statvfs(disk)
    free = stats.f_bavail * stats.f_frsize
    with (disk / "filler").open("wb") as handle:
        os.posix_fallocate(handle.fileno(), 0, max(0, free - leave))


def test_a_run_that_fails_on_a_full_disk_leaves_the_previous_run_byte_for_byte(
    small_disk: Path,
) -> None:
    out = small_disk / "out"
    args = [sys.executable, "-m", "sbl", "run", "--out", str(out), "--trials", "1"]
    args += ["--max-actions", "40", "--model-out", str(small_disk / "agent.json")]
    first = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    before = _contents(out)
    agent_before = (small_disk / "agent.json").read_bytes()
    page = 4096
    pages = sum(-(-len(data) // page) for name, data in before.items() if not name.endswith("png"))
    # Room for the marker, the streamed log and trace, rules.txt and model.json: not the plots.
    _fill(small_disk, (pages + 2) * page)
    # The same run one action shorter: other files of about the same size (another seed may
    # reach its goal at once and write files small enough to fit).
    shorter = [a if a != "40" else "39" for a in args]
    second = subprocess.run(shorter, capture_output=True, text=True, timeout=300)
    err = second.stderr.strip().splitlines()
    assert second.returncode == 2 and len(err) == 1, second.stderr
    assert "No space left on device" in err[0]
    after = _contents(out)
    assert INCOMPLETE in after  # marked, so nobody takes it for a finished run
    assert {name: after.get(name) for name in before} == before
    # Besides: the marker and the failed run's log so far, kept for a look.
    extra = set(after) - set(before) - {INCOMPLETE}
    assert extra and all(name.endswith(".partial") for name in extra), extra
    assert (small_disk / "agent.json").read_bytes() == agent_before
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_every_output_name_is_listed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from sbl.runfiles import RUN_OUTPUTS

    out = tmp_path / "out"
    code, _ = sbl_run(["--out", str(out), "--json", *SHORT], capsys)
    assert code == 0
    assert {p.name for p in out.iterdir()} <= set(RUN_OUTPUTS)
    assert json.loads((out / "summary.json").read_text())["seed"] == 0
