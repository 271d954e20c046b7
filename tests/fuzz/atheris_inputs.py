"""Coverage-guided fuzzing (atheris) of everything ``sbl`` reads from a user's files.

Run: ``python tests/fuzz/atheris_inputs.py -runs=2000`` (any libFuzzer option). Each input is
taken as the text of an arena config (TOML and JSON), a log (read whole and streamed line by
line), a learner model, an agent state, a fault spec, and through the bounded readers of
:mod:`sbl.io` (a file within a size limit, JSON with unique keys); reading it must succeed or raise
an :class:`~sbl.errors.SblError` whose message is one line. Anything else (another exception, a
message of several lines) is a crash, which atheris reports with the input that caused it.
``tests/fuzz/test_atheris.py`` runs it in CI.
"""

from __future__ import annotations

import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

try:
    import atheris
except ImportError:
    if __name__ == "__main__":
        raise
    # `pytest --doctest-modules` imports this file too; where atheris has no wheel (macOS, ARM,
    # Python 3.14) the collection skips it, saying why, rather than failing the whole run.
    import pytest

    pytest.skip("atheris is not installed (it has no wheel here)", allow_module_level=True)

with atheris.instrument_imports(include=["sbl"]):
    from sbl.agent import SblAgent
    from sbl.arena import ArenaConfig, parse_faults
    from sbl.errors import SblError
    from sbl.io import loads_json, read_text
    from sbl.learner import Learner
    from sbl.runlog import iter_log, read_log

FOLDER = Path(tempfile.mkdtemp(prefix="sbl-atheris-"))


def _file(name: str, data: bytes) -> Path:
    path = FOLDER / name
    path.write_bytes(data)
    return path


READERS: list[Callable[[bytes], object]] = [
    lambda data: ArenaConfig.from_file(_file("config.toml", data)),
    lambda data: ArenaConfig.from_file(_file("config.json", data)),
    lambda data: read_log(_file("log.jsonl", data)),
    lambda data: sum(1 for _ in iter_log(_file("streamed.jsonl", data))),
    lambda data: read_text(_file("small.txt", data), what="file", error=SblError, limit=256),
    lambda data: loads_json(data.decode("utf-8", errors="replace"), where="x", error=SblError),
    lambda data: Learner.load(_file("model.json", data)),
    lambda data: SblAgent.load(_file("agent.json", data)),
    lambda data: parse_faults(data.decode("utf-8", errors="replace")),
]


def test_one_input(data: bytes) -> None:
    """Read ``data`` every way ``sbl`` reads a file: success or one line of SblError."""
    for read in READERS:
        try:
            read(data)
        except SblError as exc:
            if "\n" in str(exc):
                raise AssertionError(f"a message of several lines: {exc!r}") from None


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
