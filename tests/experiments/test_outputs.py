"""Every failure of ``sbl experiment`` is one line and exit status 2; nothing is half-written.

Bad options, output paths that cannot be written (checked before any work, or failing on the way:
a full disk, a file-size limit), stored runs that are not valid runs, SIGTERM and SIGKILL of the
command. The in-process tests use tiny parameters and the random agent; the signal tests run the
real command in a subprocess.
"""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sbl.cli.experiment_cmd
from sbl.cli import main
from sbl.errors import ConfigError
from sbl.experiments import get_experiment
from sbl.experiments.backends import watch_parent
from sbl.experiments.outputs import INCOMPLETE, is_complete, sweep_temporaries
from sbl.experiments.spec import Experiment
from sbl.experiments.stats import median
from sbl.experiments.sweep import MAX_JOBS, MAX_SEEDS, run_experiment
from sbl.experiments.watermaze import WaterMazeParams
from sbl.experiments.worlds import seeds_for
from sbl.io import Staging

TINY = WaterMazeParams(trials=2, block=1, max_actions=6)
RUN: dict[str, Any] = {"seeds": 2, "agents": ("random",), "progress": False, "params": TINY}
PART = Path("fig6a") / "runs" / "start-moves" / "random" / "seed-1.json"
_COMMAND = [sys.executable, "-m", "sbl", "experiment", "--no-progress"]
_FIG6A = ["experiment", "fig6a", "--seeds", "2", "--agents", "random"]
_SWEEP = ["fig6b", "--seeds", "2", "--jobs", "2", "--agents", "sbl"]
#: Small fuzz runs; the machine's load must not fail them (too_slow), nor the fixtures they use.
FAST = settings(
    max_examples=30,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _tiny(name: str) -> Experiment:
    return dataclasses.replace(get_experiment(name), params=TINY)


def _cli(argv: Sequence[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str]]:
    """Run ``sbl ARGV`` in this process (fig6a/fig6b with tiny parameters): status, stderr lines."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(sbl.cli.experiment_cmd, "get_experiment", _tiny)
        try:
            main(list(argv))
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        else:
            code = 0
    return code, capsys.readouterr().err.strip().splitlines()


def _one_error_line(code: int, err: list[str], *fragments: str) -> None:
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("sbl: error: "), err
    assert "Traceback" not in err[0]
    for fragment in fragments:
        assert fragment in err[0], err


def _temporaries(root: Path) -> list[Path]:
    return list(root.rglob("*.tmp"))


# -- options --------------------------------------------------------------------------------


@FAST
@given(
    seeds=st.one_of(st.integers(max_value=0), st.integers(min_value=MAX_SEEDS + 1)),
    jobs=st.integers(min_value=-(10**30), max_value=10**30),
)
def test_seeds_out_of_range_exit_2_with_the_range(
    seeds: int, jobs: int, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, err = _cli(
        ["experiment", "fig6a", "--seeds", str(seeds), "--jobs", str(jobs), "--out", str(tmp_path)],
        capsys,
    )
    _one_error_line(code, err, f"--seeds must be at least 1 and at most {MAX_SEEDS}, got {seeds}")
    assert not any(tmp_path.iterdir())  # refused before any work


@FAST
@given(jobs=st.one_of(st.integers(max_value=0), st.integers(min_value=MAX_JOBS + 1)))
def test_jobs_out_of_range_exit_2_with_the_range(
    jobs: int, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, err = _cli(
        ["experiment", "fig6a", "--seeds", "1", "--jobs", str(jobs), "--out", str(tmp_path)], capsys
    )
    _one_error_line(code, err, f"--jobs must be at least 1 and at most {MAX_JOBS}, got {jobs}")


def test_the_largest_seed_count_is_refused_before_memory_runs_out(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, err = _cli(["experiment", "all", "--seeds", "1000000000", "--out", str(tmp_path)], capsys)
    _one_error_line(code, err, "at most 10000")
    assert not any(tmp_path.iterdir())


def test_a_negative_seed_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="seed -1: a run's seed is 0 or more"):
        seeds_for(-1, "env")


# -- output paths ---------------------------------------------------------------------------


def _bad_outs(tmp_path: Path) -> dict[str, tuple[str, str]]:
    """kind -> (--out, a fragment of the one error line)."""
    (tmp_path / "file").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere" / "at-all")
    return {
        "empty": ("", "--out: the path is empty"),
        "blank": ("  ", "--out: the path is empty"),
        "dev-null": ("/dev/null", "--out /dev/null: not a folder"),
        "under-a-file": (str(tmp_path / "file" / "x"), "is a file"),
        "dangling-symlink": (str(tmp_path / "dangling"), "is a dangling symbolic link"),
        "too-long": (str(tmp_path / ("n" * 300)), "File name too long"),
        "nul-byte": (str(tmp_path / "a\0b"), "NUL byte"),
    }


@pytest.mark.parametrize(
    "kind",
    ["empty", "blank", "dev-null", "under-a-file", "dangling-symlink", "too-long", "nul-byte"],
)
@pytest.mark.parametrize("name", ["fig6a", "all"])
def test_an_output_path_that_cannot_be_written_exits_2_before_any_work(
    kind: str,
    name: str,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    out, fragment = _bad_outs(tmp_path)[kind]
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    code, err = _cli(["experiment", name, "--seeds", "1", "--out", out], capsys)
    _one_error_line(code, err, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written anywhere


@FAST
@given(tail=st.text(min_size=1, max_size=30))
def test_fuzzed_output_paths_under_a_file_exit_2_with_one_line(
    tail: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "file").write_text("x")
    code, err = _cli(
        ["experiment", "fig6a", "--seeds", "1", "--out", str(tmp_path / "file") + "/" + tail],
        capsys,
    )
    _one_error_line(code, err)


def test_all_checks_every_experiments_folder_before_the_first_runs(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "training").write_text("not a folder")
    code, err = _cli(["experiment", "all", "--seeds", "1", "--out", str(tmp_path)], capsys)
    _one_error_line(code, err, f"{tmp_path / 'training'} is a file, not a folder")
    assert not (tmp_path / "fig5a" / "runs").exists()  # nothing ran


def test_a_folder_without_write_permission_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # As root every folder is writable: the refusal is the probe's, so make the probe fail.
    def refused(folder: Path) -> None:
        raise PermissionError(errno.EACCES, "Permission denied", str(folder / ".probe"))

    monkeypatch.setattr("sbl.experiments.outputs._probe", refused)
    code, err = _cli(["experiment", "fig6a", "--out", str(tmp_path / "out")], capsys)
    _one_error_line(code, err, "cannot write into", "(Permission denied)")
    assert not (tmp_path / "out" / "fig6a").exists()  # the folder it made is gone again


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_exits_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    (tmp_path / "ro").mkdir(mode=0o555)
    code, err = _cli(["experiment", "fig6a", "--out", str(tmp_path / "ro")], capsys)
    _one_error_line(code, err, "Permission denied")


def test_a_full_disk_while_writing_exits_2_and_leaves_the_folder_incomplete(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    csv = (tmp_path / "fig6a" / "fig6a.csv").read_bytes()

    real = Staging.write_bytes

    def full(self: Staging, path: Any, data: bytes) -> Path:
        if str(path).endswith(".png"):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, path, data)

    monkeypatch.setattr(Staging, "write_bytes", full)
    code, err = _cli(
        [*_FIG6A, "--out", str(tmp_path)],
        capsys,
    )
    _one_error_line(code, err, "fig6a.png: cannot write a plot (No space left on device)")
    assert (tmp_path / "fig6a" / INCOMPLETE).exists() and not is_complete(tmp_path / "fig6a")
    assert (tmp_path / "fig6a" / "fig6a.csv").read_bytes() == csv
    monkeypatch.undo()
    run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    assert is_complete(tmp_path / "fig6a")


def test_a_failed_writing_leaves_every_previous_output_byte_for_byte(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Issue 32, all or nothing: the CSV, the plots and the summary are staged and put in place
    # together; a run of other data failing at its last file (the summary) leaves the previous
    # run's files exactly as they were, and no temporary behind.
    run_experiment(_tiny("fig6a"), out=tmp_path, **{**RUN, "seeds": 1})
    folder = tmp_path / "fig6a"
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    real = Staging.write_bytes

    def full(self: Staging, path: Any, data: bytes) -> Path:
        if Path(path).name == "summary.md":
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, path, data)

    monkeypatch.setattr(Staging, "write_bytes", full)
    with pytest.raises(ConfigError, match=r"summary\.md"):
        run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)  # two seeds: another CSV
    after = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    assert INCOMPLETE in after
    del after[INCOMPLETE]
    assert after == {k: v for k, v in before.items() if k != INCOMPLETE}
    assert not [p for p in folder.iterdir() if p.name.endswith(".tmp")]
    monkeypatch.undo()
    run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    assert (folder / "fig6a.csv").read_bytes() != before["fig6a.csv"]


def _fsize_limit(limit: int) -> Callable[[], None]:
    def apply() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


@pytest.mark.skipif(sys.platform != "linux", reason="ulimit -f is a POSIX limit")
@pytest.mark.parametrize("limit", [0, 20_000])
def test_a_file_size_limit_exits_2_with_one_line(limit: int, tmp_path: Path) -> None:
    # limit 0: the check before any work fails; 20 kB: the stored runs fit, the plot does not.
    done = subprocess.run(
        [*_COMMAND, "fig6a", "--seeds", "1", "--agents", "random", "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        preexec_fn=_fsize_limit(limit),
        check=False,
        timeout=300,
    )
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(err) == 1 and "(File too large)" in err[0], err
    assert not _temporaries(tmp_path)
    folder = tmp_path / "out" / "fig6a"
    assert not folder.exists() if limit == 0 else (folder / INCOMPLETE).exists()


# -- the INCOMPLETE marker and temporaries ----------------------------------------------------


def test_the_folder_is_marked_incomplete_while_it_is_written(tmp_path: Path) -> None:
    seen: list[bool] = []
    experiment = _tiny("fig6a")

    def plot(rows: list[dict[str, str]], out_dir: Path) -> list[Path]:
        seen.append((out_dir / INCOMPLETE).exists())
        return experiment.plot(rows, out_dir)

    run_experiment(dataclasses.replace(experiment, plot=plot), out=tmp_path, **RUN)
    assert seen == [True]
    assert is_complete(tmp_path / "fig6a") and not (tmp_path / "fig6a" / INCOMPLETE).exists()


def test_a_killed_runs_leftovers_are_swept_and_the_rerun_is_byte_identical(tmp_path: Path) -> None:
    whole = run_experiment(_tiny("fig6a"), out=tmp_path / "whole", **RUN)
    run_experiment(_tiny("fig6a"), out=tmp_path / "killed", **RUN)
    killed = tmp_path / "killed" / "fig6a"
    # What a kill during the write phase leaves: a marker, temporaries, a stored run missing.
    (killed / INCOMPLETE).write_text("stopped\n")
    (killed / "fig6a.csv").write_text("half")
    stale = [
        killed / ".fig6a.csv.0123456789ab.tmp",
        killed / "runs" / "start-moves" / "random" / ".seed-1.json.ba9876543210.tmp",
    ]
    for path in stale:
        path.write_text("partial")
    (tmp_path / "killed" / PART).unlink()
    (killed / "keep.tmp").write_text("not ours")
    again = run_experiment(_tiny("fig6a"), out=tmp_path / "killed", **RUN)
    assert (again.ran, again.reused) == (1, 1)
    assert again.csv.read_bytes() == whole.csv.read_bytes()
    assert not any(path.exists() for path in stale) and (killed / "keep.tmp").exists()
    assert is_complete(killed)


def test_sweep_touches_only_the_temporaries_of_atomic_writes(tmp_path: Path) -> None:
    ours = [tmp_path / ".a.csv.0123456789ab.tmp", tmp_path / "sub" / ".b.0123456789ab.tmp"]
    theirs = [tmp_path / "a.tmp", tmp_path / ".a.tmp", tmp_path / ".a.0123456789AB.tmp"]
    for path in ours + theirs:
        path.parent.mkdir(exist_ok=True)
        path.write_text("x")
    assert sweep_temporaries(tmp_path) == 2
    assert not any(p.exists() for p in ours) and all(p.exists() for p in theirs)


def test_rerunning_one_experiment_marks_the_report_incomplete(tmp_path: Path) -> None:
    (tmp_path / "REPORT.md").write_text("# report\n")
    run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    assert "REPORT.md was written" in (tmp_path / INCOMPLETE).read_text()
    assert is_complete(tmp_path / "fig6a")


# -- stored runs ----------------------------------------------------------------------------


def _stored(tmp_path: Path) -> dict[str, Any]:
    run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    stored: dict[str, Any] = json.loads((tmp_path / PART).read_text())
    return stored


def _bad_part(stored: dict[str, Any], kind: str) -> bytes:
    rows = stored["rows"]
    changed: Any
    if kind == "zero-bytes":
        return b""
    if kind == "not-utf8":
        return b"\xff\xfe{}"
    if kind == "not-json":
        return b'{"key": '
    if kind == "no-key":
        changed = {"rows": rows}
    elif kind == "no-rows":
        changed = {"key": stored["key"], "rows": []}
    elif kind == "rows-not-a-list":
        changed = {"key": stored["key"], "rows": {"a": 1}}
    elif kind == "unlisted-column":
        changed = {"key": stored["key"], "rows": [*rows[:1], {**rows[1], "colour": "red"}]}
    elif kind == "another-seed":
        changed = {"key": stored["key"], "rows": [{**rows[0], "seed": 0}, *rows[1:]]}
    elif kind == "a-missing-column":
        changed = {
            "key": stored["key"],
            "rows": [{k: v for k, v in rows[0].items() if k != "start_x"}],
        }
    elif kind == "text-for-a-number":
        changed = {"key": stored["key"], "rows": [{**row, "actions": "many"} for row in rows]}
    elif kind == "a-list-in-a-cell":
        changed = {"key": stored["key"], "rows": [{**rows[0], "actions": [1, 2]}, *rows[1:]]}
    else:
        changed = {"key": stored["key"], "rows": [*rows[:1], 7]}
    return json.dumps(changed).encode()


@pytest.mark.parametrize(
    ("kind", "fragment"),
    [
        ("zero-bytes", "an empty stored run (0 bytes)"),
        ("not-utf8", "not UTF-8"),
        ("not-json", "not valid JSON"),
        ("no-key", "not a stored run (no key)"),
        ("no-rows", "no rows (its seed would be missing)"),
        ("rows-not-a-list", "without a list of rows"),
        ("unlisted-column", "rows[1] has columns fig6a does not have ['colour']"),
        ("another-seed", "rows[0] is of seed 0, not 1"),
        ("a-list-in-a-cell", "rows[0]: actions is a list"),
        ("a-missing-column", "rows[0] lacks columns ['start_x']"),
        ("not-an-object", "rows[1] is a int, not an object"),
    ],
)
def test_a_stored_run_that_is_not_a_run_is_refused_naming_the_part_file(
    kind: str, fragment: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / PART).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / PART).write_bytes(_bad_part(_stored(tmp_path), kind))
    code, err = _cli(
        [*_FIG6A, "--out", str(tmp_path)],
        capsys,
    )
    _one_error_line(code, err, f"{tmp_path / PART}", fragment)
    assert "fig6a.csv" not in err[0]
    # --fresh recomputes it, as the message says.
    code, err = _cli(
        [*_FIG6A, "--fresh", "--out", str(tmp_path)],
        capsys,
    )
    assert code == 0, err
    assert json.loads((tmp_path / PART).read_text())["rows"]


def test_a_stored_cell_the_summary_cannot_read_is_one_line_naming_the_runs(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / PART).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / PART).write_bytes(_bad_part(_stored(tmp_path), "text-for-a-number"))
    code, err = _cli([*_FIG6A, "--out", str(tmp_path)], capsys)
    _one_error_line(
        code, err, "cannot be read (could not convert string to float: 'many')", "--fresh"
    )
    assert str(tmp_path / "fig6a" / "runs") in err[0]
    assert (tmp_path / "fig6a" / INCOMPLETE).exists()


def test_a_stored_run_of_other_parameters_is_recomputed(tmp_path: Path) -> None:
    stored = _stored(tmp_path)
    stored["key"]["params"]["max_actions"] = 99
    (tmp_path / PART).write_text(json.dumps(stored))
    result = run_experiment(_tiny("fig6a"), out=tmp_path, **RUN)
    assert (result.ran, result.reused) == (1, 1)


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An output folder of a finished tiny fig6a run (copied by each example)."""
    out = tmp_path_factory.mktemp("finished")
    run_experiment(_tiny("fig6a"), out=out, **RUN)
    return out


_CELLS = st.one_of(
    st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False), st.text(max_size=5)
)
_ROWS = st.lists(st.dictionaries(st.text(max_size=12), _CELLS, max_size=4), max_size=3)


@FAST
@given(
    content=st.one_of(
        st.binary(max_size=40),
        st.builds(lambda rows: {"rows": rows}, _ROWS),
        _CELLS,
        st.lists(st.lists(_CELLS, max_size=3), max_size=3),
    )
)
def test_fuzzed_part_files_are_reused_recomputed_or_refused_in_one_line(
    content: Any,
    capsys: pytest.CaptureFixture[str],
    tmp_path_factory: pytest.TempPathFactory,
    finished_run: Path,
) -> None:
    tmp_path = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(finished_run, tmp_path, dirs_exist_ok=True)
    stored = json.loads((tmp_path / PART).read_text())
    if isinstance(content, bytes):
        data = content
    elif isinstance(content, dict):
        data = json.dumps({"key": stored["key"], **content}).encode()
    else:
        data = json.dumps(content).encode()
    (tmp_path / PART).write_bytes(data)
    code, err = _cli(
        [*_FIG6A, "--out", str(tmp_path)],
        capsys,
    )
    if code == 0:
        assert not err and is_complete(tmp_path / "fig6a")
    else:
        _one_error_line(code, err, str(tmp_path / PART))


# -- signals and workers --------------------------------------------------------------------


def _children(pid: int) -> set[int]:
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@contextmanager
def _sweep_running(out: Path) -> Iterator[subprocess.Popen[bytes]]:
    """``sbl experiment fig6b`` with the real SBL agent on 2 workers: jobs of many seconds.

    Its standard error goes to ``out/stderr.txt``, not a pipe, which surviving workers would
    hold open.
    """
    out.mkdir(parents=True, exist_ok=True)
    with (out / "stderr.txt").open("wb") as stderr:
        process = subprocess.Popen(
            [*_COMMAND, *_SWEEP, "--out", str(out / "out")],
            stdout=subprocess.DEVNULL,
            stderr=stderr,
        )
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()


def _wait_for_workers(process: subprocess.Popen[bytes], count: int) -> set[int]:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        workers = {
            pid
            for pid in _children(process.pid)
            if "popen_loky" in Path(f"/proc/{pid}/cmdline").read_text(errors="replace")
        }
        if len(workers) >= count:
            time.sleep(1.0)  # let them start their jobs
            return workers
        assert process.poll() is None, "the command ended before its workers started"
        time.sleep(0.1)
    raise AssertionError("the workers did not start")


needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")


@needs_proc
def test_sigterm_exits_143_with_one_line_and_no_temporaries(tmp_path: Path) -> None:
    with _sweep_running(tmp_path) as process:
        workers = _wait_for_workers(process, 2)
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=30) == 143
        lines = (tmp_path / "stderr.txt").read_text().strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("sbl: terminated"), lines
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers)
    assert not _temporaries(tmp_path)
    assert (tmp_path / "out" / "fig6b" / INCOMPLETE).exists()


@needs_proc
def test_workers_end_soon_after_the_command_is_killed(tmp_path: Path) -> None:
    with _sweep_running(tmp_path) as process:
        workers = _wait_for_workers(process, 2)
        process.kill()
        process.wait()
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "workers outlived the killed command"
    assert (tmp_path / "out" / "fig6b" / INCOMPLETE).exists()


def test_the_command_itself_is_never_watched() -> None:
    assert watch_parent(os.getpid()) is False


def test_a_worker_whose_parent_is_gone_when_it_starts_ends_at_once() -> None:
    # Killed right after spawning its workers, the command is no longer their parent (nor is
    # this test's pid the parent of the child below).
    script = (
        "import time; from sbl.experiments.backends import watch_parent; "
        f"watch_parent({os.getpid() + 1}); time.sleep(60)"
    )
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", script], check=False, timeout=60)
    assert done.returncode == 3 and time.monotonic() - started < 30


@needs_proc
def test_a_worker_ends_when_its_parent_dies(tmp_path: Path) -> None:
    # parent.py starts child.py, which watches it; parent.py is killed: child.py must end.
    (tmp_path / "child.py").write_text(
        "import os, sys, time\n"
        "from sbl.experiments.backends import watch_parent\n"
        "assert watch_parent(os.getppid())\n"
        "print(os.getpid(), flush=True)\n"
        "time.sleep(60)\n"
    )
    (tmp_path / "parent.py").write_text(
        "import subprocess, sys, time\n"
        f"subprocess.Popen([sys.executable, {str(tmp_path / 'child.py')!r}])\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, str(tmp_path / "parent.py")])
    try:
        deadline = time.monotonic() + 30
        while not (child := _children(parent.pid)) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(2.0)  # the child has imported sbl and watches its parent
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 10
        while any(_alive(pid) for pid in child) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert child and not any(_alive(pid) for pid in child)
    finally:
        if parent.poll() is None:
            parent.kill()


# -- library calls leave global state alone -------------------------------------------------


def test_plotting_keeps_the_callers_matplotlib_backend(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    before = matplotlib.get_backend()
    try:
        matplotlib.use("svg")
        for name in ("fig6a", "fig7"):
            run_experiment(_tiny(name), out=tmp_path, **{**RUN, "agents": ("random",)})
        assert matplotlib.get_backend() == "svg"
        assert plt.get_fignums() == []
    finally:
        matplotlib.use(before)
    assert (tmp_path / "fig7" / "fig7-random.png").read_bytes()[:4] == b"\x89PNG"


def _old_median(values: Sequence[float]) -> float:
    # The two copies that stats.median replaced (watermaze.py, training.py).
    ordered = sorted(values)
    n = len(ordered)
    if not n:
        return math.nan
    return ordered[n // 2] if n % 2 else (ordered[n // 2 - 1] + ordered[n // 2]) / 2


@settings(max_examples=200, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.one_of(st.floats(allow_nan=False, width=32), st.integers(0, 50), st.just(math.inf)),
        max_size=9,
    )
)
def test_median_is_the_old_median_for_odd_and_even_counts(values: list[float]) -> None:
    def same(a: float, b: float) -> bool:  # NaN (inf and -inf in the middle) equals NaN here
        return (math.isnan(a) and math.isnan(b)) or (a == b and type(a) is type(b))

    assert same(_old_median(values), median(values))
    if values:
        assert same(median(values), statistics.median(values))
