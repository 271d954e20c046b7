"""Issue 22: only regular files are read, each reader within its limit, nothing silent.

Special files (a FIFO, a device, a folder) are one error line before a byte is read; a file past
its reader's limit is one line; a key given twice in any JSON input is refused naming the key; a
UTF-8 byte order mark is accepted; U+2028 inside a JSON string is no line break; every path in a
message is escaped; a rewritten file keeps its mode.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbl.agent import SblAgent, build_agent
from sbl.arena import ArenaConfig
from sbl.errors import ConfigError, LogError, ModelError, SblError
from sbl.io import atomic_write_bytes, atomic_write_text, loads_json, read_text
from sbl.learner import Learner
from sbl.percepts import Scene
from sbl.runlog import LogEntry, read_log, write_log

LINE = '{"scene": {"Red": {"size": 9, "x": 3, "y": 1}}, "action": "forward"}\n'
LAST = '{"scene": {"Red": {"size": 12, "x": 3, "y": 1}}}\n'


def _readers(tmp_path: Path) -> dict[str, Callable[[Path], object]]:
    return {
        "config": ArenaConfig.from_file,
        "log": read_log,
        "model": Learner.load,
        "agent state": SblAgent.load,
    }


@pytest.mark.parametrize("kind", ["config", "log", "model", "agent state"])
def test_a_fifo_a_device_and_a_folder_are_one_line(tmp_path: Path, kind: str) -> None:
    read = _readers(tmp_path)[kind]
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)  # an open for reading would wait for a writer for ever
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")  # read whole, a MemoryError
    folder = tmp_path / "folder.json"
    folder.mkdir()
    for path in (fifo, zero, folder):
        with pytest.raises(SblError) as info:
            read(path)
        message = str(info.value)
        assert "\n" not in message and path.name in message
        assert "regular file" in message or "folder" in message


def test_the_config_suffix_is_checked_before_reading(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"/dev/zero: expected a \.toml or \.json file"):
        ArenaConfig.from_file("/dev/zero")


@pytest.mark.parametrize(
    ("kind", "size", "error"),
    [("config", (1 << 20) + 1, ConfigError), ("model", (64 << 20) + 1, ModelError)],
)
def test_a_file_past_its_readers_limit_is_one_line(
    tmp_path: Path, kind: str, size: int, error: type[SblError]
) -> None:
    path = tmp_path / "big.json"
    with path.open("wb") as handle:
        handle.write(b"{" + b" " * (size - 2) + b"}")
    read = _readers(tmp_path)[kind]
    with pytest.raises(error, match="larger than"):
        read(path)


def test_a_log_line_past_its_limit_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "long.jsonl"
    path.write_text(LINE + '{"scene": {}, "action": "' + "f" * (1 << 20) + '"}\n')
    with pytest.raises(LogError, match=r"long\.jsonl:2: a line longer than 1 MiB"):
        read_log(path)


def test_duplicate_keys_are_refused_naming_the_key(tmp_path: Path) -> None:
    with pytest.raises(SblError, match="the key 'a' is given twice"):
        loads_json('{"a": 1, "b": {"a": 2}, "a": 3}', where="x.json", error=SblError)
    log = tmp_path / "dup.jsonl"
    log.write_text(LINE + '{"scene": {}, "scene": {"Red": {"size": 1}}}\n')
    with pytest.raises(LogError, match=r"dup\.jsonl:2: the key 'scene' is given twice"):
        read_log(log)
    config = tmp_path / "dup.json"
    config.write_text('{"arena": {"size": 2}, "arena": {"size": 3}}')
    with pytest.raises(ConfigError, match="the key 'arena' is given twice"):
        ArenaConfig.from_file(config)


def test_a_hand_merged_model_with_a_second_rules_list_is_refused(tmp_path: Path) -> None:
    learner = Learner()
    red = [Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150)]
    learner.observe(red[0], "forward", red[1])
    text = learner.dumps()
    assert learner.rules
    merged = tmp_path / "merged.json"
    merged.write_text(text.rstrip().removesuffix("}") + ',\n"rules": []}\n')
    with pytest.raises(ModelError, match=r"merged\.json:\d+: the key 'rules' is given twice"):
        Learner.load(merged)
    state = tmp_path / "state.json"
    agent = build_agent(("forward", "left"), seed=0)
    raw = json.dumps(agent.to_json())
    state.write_text(raw[:-1] + ', "format": "sbl-agent"}')
    with pytest.raises(ModelError, match="the key 'format' is given twice"):
        SblAgent.load(state)


def test_a_byte_order_mark_is_accepted(tmp_path: Path) -> None:
    bom = b"\xef\xbb\xbf"
    log = tmp_path / "bom.jsonl"
    log.write_bytes(bom + (LINE + LAST).encode())
    assert [entry.action for entry in read_log(log)] == ["forward", None]
    config = tmp_path / "bom.toml"
    config.write_bytes(bom + b"[arena]\nsize = 2.5\n")
    assert ArenaConfig.from_file(config).arena.size == 2.5
    config_json = tmp_path / "bom.json"
    config_json.write_bytes(bom + b'{"arena": {"size": 2.5}}')
    assert ArenaConfig.from_file(config_json).arena.size == 2.5
    model = tmp_path / "bom-model.json"
    model.write_bytes(bom + Learner().dumps().encode())
    assert list(Learner.load(model).rules) == []


def test_a_line_separator_inside_a_name_is_no_line_break(tmp_path: Path) -> None:
    log = tmp_path / "u2028.jsonl"
    # A valid name cannot hold U+2028 (names are printable), so the line is refused: naming
    # line 1, as the file has it, and not "not valid JSON".
    log.write_text('{"scene": {"a\u2028b": {"value": 1}}, "action": "f"}\n' + LAST)
    with pytest.raises(LogError) as info:
        read_log(log)
    assert ":1:" in str(info.value) and "not valid JSON" not in str(info.value)
    # In the action (printable check aside), lines keep their numbers.
    ok = tmp_path / "ok.jsonl"
    ok.write_text('{"scene": {"x": {"value": 1}}, "action": "f", "goal": false}\n' * 2 + LAST)
    assert len(read_log(ok)) == 3
    broken = tmp_path / "broken.jsonl"
    broken.write_text('{"scene": {"x": {"value": 1}}, "action": "\u2028"}\n' + LINE + "{\n")
    with pytest.raises(LogError, match=r"broken\.jsonl:1:"):
        read_log(broken)


@settings(max_examples=40, deadline=None)
@given(st.text(min_size=1, max_size=12))
def test_every_path_in_a_message_is_escaped(name: str) -> None:
    path = "/nonexistent-22/" + name.replace("/", "_").replace("\0", "_") + ".jsonl"
    for read in (read_log, Learner.load, SblAgent.load, ArenaConfig.from_file):
        with pytest.raises(SblError) as info:
            read(path)
        assert str(info.value).isprintable(), str(info.value)


def test_a_rewrite_keeps_the_files_mode_and_a_new_file_follows_the_umask(tmp_path: Path) -> None:
    private = tmp_path / "private.json"
    private.write_text("old")
    private.chmod(0o600)
    atomic_write_text(private, "new")
    assert stat.S_IMODE(private.stat().st_mode) == 0o600
    shared = tmp_path / "shared.bin"
    shared.write_bytes(b"")
    shared.chmod(0o664)
    atomic_write_bytes(shared, b"x")
    assert stat.S_IMODE(shared.stat().st_mode) == 0o664
    old = os.umask(0o027)
    try:
        assert stat.S_IMODE(atomic_write_text(tmp_path / "new.txt", "n").stat().st_mode) == 0o640
    finally:
        os.umask(old)


def test_read_text_names_the_limit_and_reads_only_that_much(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text("a = 1\n" * 100)
    assert read_text(path, what="config", error=ConfigError, limit=600) == "a = 1\n" * 100
    with pytest.raises(ConfigError, match="larger than 599 bytes"):
        read_text(path, what="config", error=ConfigError, limit=599)


def test_write_log_and_read_log_round_trip_through_the_streamed_reader(tmp_path: Path) -> None:
    entries = [
        LogEntry(Scene.from_json({"range": {"value": float(k)}}), "forward" if k < 4 else None)
        for k in range(5)
    ]
    path = write_log(tmp_path / "run.jsonl", entries)
    assert read_log(path) == entries
