"""Every config key documented from its class (``sbl arena --print-config``); an example ships."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import pytest

from sbl.arena.config import SECTIONS, ArenaConfig
from sbl.arena.config_toml import config_toml, field_docs
from sbl.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "arena.toml"


def test_print_config_is_valid_toml_of_the_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    try:
        main(["arena", "--print-config"])
    except SystemExit as exc:  # click's exit 0, where main lets it through
        assert exc.code in (0, None)
    printed = capsys.readouterr().out
    assert printed == config_toml()
    assert ArenaConfig.from_mapping(tomllib.loads(printed)) == ArenaConfig()


def test_every_table_and_key_is_printed_with_its_meaning() -> None:
    lines = config_toml().splitlines()
    for name, cls in SECTIONS.items():
        table = lines.index(f"[{name}]")
        assert lines[table - 1].startswith("# "), name
        for item in dataclasses.fields(cls):
            assert item.name in field_docs(cls), f"{name}.{item.name} has no docstring"
            key = next(k for k in range(table, len(lines)) if lines[k].startswith(item.name + " ="))
            assert lines[key - 1].startswith("# "), f"{name}.{item.name}"
    assert any(line.startswith("actions = ") for line in lines)
    assert "platform = false" in config_toml()


def test_a_changed_config_prints_its_own_values() -> None:
    config = ArenaConfig.from_file(EXAMPLE)
    assert ArenaConfig.from_mapping(tomllib.loads(config_toml(config))) == config


def test_the_example_config_moves_the_platform_and_runs(tmp_path: Path) -> None:
    config = ArenaConfig.from_file(EXAMPLE)
    assert config.platform is not None
    assert (config.platform.x, config.platform.y) == (0.5, 1.5)
    assert config.camera.width == 80
    main(["arena", "--config", str(EXAMPLE), "--steps", "5", "--out", str(tmp_path / "a")])
    assert (tmp_path / "a" / "topdown.png").exists()
    out = tmp_path / "r"
    small = ["--trials", "1", "--max-actions", "5", "--out", str(out)]
    main(["run", "--config", str(EXAMPLE), "--goal", "hidden", *small])
    assert (out / "rules.txt").exists()


def test_the_docs_list_every_key_as_print_config_does() -> None:
    readme = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    assert "```toml\n" + config_toml() + "```" in readme
