"""Every key of an arena config file, with its meaning and value: ``sbl arena --print-config``.

The text is made from the config classes themselves (:data:`sbl.arena.config.SECTIONS`, each
field's docstring read from the source), so it cannot drift from what a file may hold; it is
valid TOML, and read back it is the config it was made from.

>>> import tomllib
>>> from sbl.arena.config import ArenaConfig
>>> ArenaConfig.from_mapping(tomllib.loads(config_toml())) == ArenaConfig()
True
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import itertools
import json
import textwrap
from typing import Any

from sbl.arena.config import ACTION_NAMES, NAMED_COLOURS, SECTIONS, ArenaConfig

__all__ = ["config_toml", "field_docs", "toml_comment", "toml_value"]

#: What the keys of ``[arena]`` that name colours may be.
_COLOUR_KEYS = ("walls", "floor")


@functools.cache
def field_docs(cls: type) -> dict[str, str]:
    """``field -> docstring`` of a dataclass whose fields carry docstrings (in its source).

    >>> from sbl.arena.config import RobotConfig
    >>> field_docs(RobotConfig)["radius"]
    'Body radius, metres: the centre stays this far from every wall.'
    """
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body if isinstance(tree.body[0], ast.ClassDef) else []
    docs: dict[str, str] = {}
    for here, following in itertools.pairwise(body):
        if (
            isinstance(here, ast.AnnAssign)
            and isinstance(here.target, ast.Name)
            and isinstance(following, ast.Expr)
            and isinstance(following.value, ast.Constant)
            and isinstance(following.value.value, str)
        ):
            docs[here.target.id] = " ".join(following.value.value.split())
    return docs


def toml_value(value: Any) -> str:
    """TOML's form of a config value: a boolean, a number, a string or a list of them.

    >>> toml_value(True), toml_value(0.5), toml_value("sweep"), toml_value(("a", "b"))
    ('true', '0.5', '"sweep"', '["a", "b"]')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    return "[" + ", ".join(toml_value(v) for v in value) + "]"


def toml_comment(text: str) -> list[str]:
    """``text`` as TOML comment lines (``# ...``), wrapped at 96 characters."""
    return ["# " + line for line in textwrap.wrap(text.replace("``", "`"), width=96)]


def config_toml(config: ArenaConfig | None = None) -> str:
    """A commented TOML file of every table and key, with ``config``'s values (the defaults).

    Every key is preceded by a comment saying what it is; each table by what it is for.
    """
    config = ArenaConfig() if config is None else config
    lines = [
        "# sbl arena config: every table and key, with its default. A file needs only the keys",
        "# it changes (sbl run --config FILE, sbl arena --config FILE, ArenaEnv(config=FILE)).",
        "# Lengths in metres, angles in degrees; x grows east, y north, (0, 0) the south-west",
        "# corner.",
        "",
        *toml_comment(f"The robot's actions, a subset in order, of: {', '.join(ACTION_NAMES)}."),
        f"actions = {toml_value(config.actions)}",
    ]
    for name, cls in SECTIONS.items():
        section = getattr(config, name)
        lines.append("")
        doc = inspect.getdoc(cls) or ""
        lines += toml_comment(doc.split("\n\n")[0].replace("\n", " "))
        if name == "platform":
            lines += toml_comment(
                "`platform = false` (a top-level key, in place of this table) means no platform: "
                "no reward, and no episode ever ends."
            )
            section = section if section is not None else cls()
        lines.append(f"[{name}]")
        docs = field_docs(cls)
        for item in dataclasses.fields(cls):
            text = docs.get(item.name, "")
            if name == "arena" and item.name in _COLOUR_KEYS:
                text += " Colours: " + ", ".join(NAMED_COLOURS) + "."
            lines += toml_comment(text)
            lines.append(f"{item.name} = {toml_value(getattr(section, item.name))}")
    return "\n".join(lines) + "\n"
