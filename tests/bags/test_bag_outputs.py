"""Issue 32: ``sbl learn BAG`` never writes over its input, and its outputs are all or nothing.

An output naming the bag, a file of a bag folder (its ``metadata.yaml``, a storage file it names),
the ``--model-in`` model or the other output, spelled directly, through ``..``, a symbolic link
or a hard link, is refused in one line before any work, every input byte for byte as it was. A
failure after the log is written (the disk fills while the model is written) leaves the previous
``--log-out`` and ``--model-out`` both as they were. A FIFO where a bag or one of its files
belongs is refused before it is opened (it would hang the reader).
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")

from bag_recordings import (  # walk_fixture: a fixture pytest finds here
    COLOURS,
    Step,
    record,
    run,
    walk_fixture,  # noqa: F401
)

from sbl.learner import Learner


def _contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    code = run(["learn", *argv])
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("sbl: error: "), captured
    assert captured.out == ""
    return lines[0]


@pytest.fixture
def folder_bag(walk: list[Step], tmp_path: Path) -> Path:
    return record(tmp_path / "walk", "mcap", walk)


def _storage(bag: Path) -> Path:
    return next(p for p in bag.iterdir() if p.suffix == ".mcap")


def test_an_output_onto_a_file_of_the_bag_folder_is_refused_before_the_work(
    folder_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = _contents(folder_bag)
    metadata = folder_bag / "metadata.yaml"
    storage = _storage(folder_bag)
    (tmp_path / "linked.yaml").symlink_to(metadata)
    os.link(storage, tmp_path / "hard.mcap")
    cases = [
        ("--log-out", str(metadata)),
        ("--model-out", str(metadata)),
        ("--log-out", str(folder_bag / ".." / "walk" / "metadata.yaml")),
        ("--log-out", str(tmp_path / "linked.yaml")),
        ("--model-out", str(storage)),
        ("--model-out", str(tmp_path / "hard.mcap")),
    ]
    for option, path in cases:
        line = _refused([str(folder_bag), *COLOURS, option, path], capsys)
        assert f"{option} {path}: is the file " in line, line
        assert f"of the input bag {folder_bag}" in line, line
        assert "an output never replaces an input" in line
        assert _contents(folder_bag) == before  # nothing written, no temporary beside it
    assert storage.read_bytes() == (tmp_path / "hard.mcap").read_bytes()


def test_an_output_onto_a_bag_file_is_refused(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "run.bag", "ros1", walk)
    data = bag.read_bytes()
    for option in ("--model-out", "--log-out"):
        for spelled in (str(bag), str(tmp_path / "." / "run.bag")):
            line = _refused([str(bag), *COLOURS, option, spelled], capsys)
            assert line.startswith(f"sbl: error: {option} {spelled}: is the input bag"), line
    assert bag.read_bytes() == data
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.bag"]


def test_log_out_and_model_out_one_file_and_model_in_as_output_are_refused(
    folder_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "both.json").write_text("previous\n")
    os.link(out / "both.json", out / "alias.json")
    for model in (out / "both.json", out / "alias.json", out / "sub" / ".." / "both.json"):
        line = _refused(
            [
                str(folder_bag),
                *COLOURS,
                "--log-out",
                str(out / "both.json"),
                "--model-out",
                str(model),
            ],
            capsys,
        )
        assert "--log-out" in line and f"is also --model-out {model}" in line, line
    # A new file under two spellings (it does not exist yet: compared as resolved paths).
    line = _refused(
        [
            str(folder_bag),
            *COLOURS,
            "--log-out",
            str(out / "new"),
            "--model-out",
            str(tmp_path / "out" / "." / "new"),
        ],
        capsys,
    )
    assert "is also --model-out" in line
    # --model-in read, then replaced: refused.
    model = tmp_path / "model.json"
    Learner().save(model)
    saved = model.read_bytes()
    line = _refused(
        [str(folder_bag), *COLOURS, "--model-in", str(model), "--model-out", str(model)], capsys
    )
    assert f"--model-out {model}: is the --model-in model" in line
    assert model.read_bytes() == saved
    assert _contents(out) == {"alias.json": b"previous\n", "both.json": b"previous\n"}


def test_a_failure_after_the_log_leaves_both_previous_outputs(
    folder_bag: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "log.jsonl").write_text("the previous log\n")
    (out / "model.json").write_text("the previous model\n")
    outputs = ["--log-out", str(out / "log.jsonl"), "--model-out", str(out / "model.json")]

    def full_disk(self: Learner) -> str:
        raise OSError(errno.ENOSPC, "No space left on device")

    with monkeypatch.context() as patched:
        patched.setattr(Learner, "dumps", full_disk)
        line = _refused([str(folder_bag), *COLOURS, *outputs], capsys)
    assert "No space left on device" in line
    assert _contents(out) == {  # no temporary left, and neither file replaced
        "log.jsonl": b"the previous log\n",
        "model.json": b"the previous model\n",
    }
    # And when everything succeeds, both are replaced together: a pair that belongs together.
    assert run(["learn", str(folder_bag), *COLOURS, *outputs]) == 0
    capsys.readouterr()
    assert sorted(_contents(out)) == ["log.jsonl", "model.json"]
    learned = Learner.load(out / "model.json")
    assert run(["learn", str(out / "log.jsonl"), "--model-out", str(tmp_path / "again.json")]) == 0
    capsys.readouterr()
    replayed = Learner.load(tmp_path / "again.json")
    assert len(learned.rules) > 0 and learned.dumps() == replayed.dumps()


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    disk = tmp_path / "disk"
    if sys.platform != "linux" or os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs Linux and root")
    disk.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(disk)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def test_a_full_disk_leaves_the_previous_log_and_model(
    folder_bag: Path, small_disk: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The sizes of this bag's outputs, written where there is room.
    roomy = tmp_path / "roomy"
    assert (
        run(
            [
                "learn",
                str(folder_bag),
                *COLOURS,
                "--log-out",
                str(roomy / "log.jsonl"),
                "--model-out",
                str(roomy / "model.json"),
            ]
        )
        == 0
    )
    capsys.readouterr()
    log_size = (roomy / "log.jsonl").stat().st_size
    model_size = (roomy / "model.json").stat().st_size
    (small_disk / "log.jsonl").write_text("the previous log\n")
    (small_disk / "model.json").write_text("the previous model\n")
    # Room for the new log (and its last page), not for the model beside it.
    stats = os.statvfs(small_disk)
    page = stats.f_frsize
    leave = (log_size // page + 2) * page + min(model_size // 2, page)
    free = stats.f_bavail * stats.f_frsize
    assert model_size > 2 * page and free > leave
    with (small_disk / "filler").open("wb") as handle:
        os.posix_fallocate(handle.fileno(), 0, free - leave)
    outputs = [
        "--log-out",
        str(small_disk / "log.jsonl"),
        "--model-out",
        str(small_disk / "model.json"),
    ]
    done = subprocess.run(
        [sys.executable, "-m", "sbl", "learn", str(folder_bag), *COLOURS, *outputs],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")},
    )
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "No space left on device" in done.stderr and "model.json" in done.stderr
    assert (small_disk / "log.jsonl").read_text() == "the previous log\n"
    assert (small_disk / "model.json").read_text() == "the previous model\n"
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "log.jsonl", "model.json"]


def test_a_fifo_named_as_a_bag_or_in_a_bag_folder_is_refused_not_waited_on(
    folder_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "pipe.bag"
    os.mkfifo(fifo)
    line = _refused([str(fifo), *COLOURS], capsys)
    assert line == f"sbl: error: {fifo}: the bag is not a regular file; give a regular file"
    metadata = folder_bag / "metadata.yaml"
    text = metadata.read_bytes()
    metadata.unlink()
    os.mkfifo(metadata)
    line = _refused([str(folder_bag), *COLOURS], capsys)
    assert (
        line
        == f"sbl: error: {metadata}: the bag metadata is not a regular file; give a regular file"
    )
    metadata.unlink()
    metadata.write_bytes(text)
    storage = _storage(folder_bag)
    storage.unlink()
    os.mkfifo(storage)
    line = _refused([str(folder_bag), *COLOURS], capsys)
    assert (
        line
        == f"sbl: error: {storage}: the bag storage file is not a regular file; give a regular file"
    )
    # A folder where the storage file belongs, and a storage file named nowhere but present.
    storage.unlink()
    storage.mkdir()
    line = _refused([str(folder_bag), *COLOURS], capsys)
    assert line == f"sbl: error: {storage}: the bag storage file is a folder; give a regular file"
