"""Every agent setting from the command line: ``--set KEY=VALUE``, ``--agent-config FILE``.

A setting is named by its dotted path in :class:`~sbl.agent.AgentConfig` (a part's own settings
under its name: ``goal.shown-panorama.patience``, ``planner.search.expansions``,
``explorer.sweep.lane``); :func:`setting_keys` lists them all, walked from the dataclasses. A
``--set`` value is a TOML value (``2``, ``0.5``, ``true``, ``"text"``), a bare word falling back to
a string (``--set planner.kind=regression``). A file (``.toml`` or ``.json``) holds a table per
section (``[goal.panorama]`` then ``lines = 4``). :func:`agent_overrides` reads both, over a preset,
the file first, then ``--planner``, then each ``--set`` in order, and checks every key and value as
it goes: an unknown key or a bad value is one :class:`~sbl.errors.ConfigError` line naming the
option (or the file and key), with "did you mean" where a known key or name is close.
:func:`agent_config_toml` prints a config as a commented TOML file that reads back
(``--agent-config``) to the same config.

>>> from sbl.agent.build import preset
>>> config = preset("arena")
>>> overrides = agent_overrides(config, sets=["explorer.sweep.rate=0.5", "planner.kind=regression"])
>>> overrides
{'explorer.sweep.rate': 0.5, 'planner.kind': 'regression'}
>>> agent_overrides(config, sets=["explorer.lanes=3"])  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
sbl.errors.ConfigError: --set explorer.lanes=3: ...; did you mean explorer.sweep.lane?
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import inspect
import re
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from sbl.agent.config import AgentConfig, settings_tree, with_overrides
from sbl.agent.parts import Registry
from sbl.arena.config_files import loads_toml
from sbl.arena.config_toml import field_docs, toml_comment, toml_value
from sbl.errors import ConfigError
from sbl.io import MAX_TEXT_BYTES, loads_json, read_text, shown

__all__ = [
    "agent_config_toml",
    "agent_overrides",
    "parse_set",
    "read_agent_config",
    "register_part",
    "setting_keys",
]

# A --set value that is not TOML but one word (a part's name, module:Class) is that string.
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_.:\-]*")


def _sections(settings: Any) -> Iterable[tuple[str, Any]]:
    # The sections right under ``settings``: nested settings, and each part's own by its name.
    return ((n, v) for n, v, _ in settings_tree(settings) if dataclasses.is_dataclass(v))


def _leaves(settings: Any) -> Iterable[dataclasses.Field[Any]]:
    return (
        item
        for _, value, item in settings_tree(settings)
        if item is not None and not dataclasses.is_dataclass(value)
    )


def setting_keys(config: AgentConfig | None = None) -> dict[str, dataclasses.Field[Any]]:
    """Every setting's dotted key, with its dataclass field, in the order of the classes.

    A part's own settings are under its name, for every part registered (``sbl.agent.PLANNERS``
    and the like): a part registered from Python brings its keys.

    >>> keys = setting_keys()
    >>> "goal.shown-panorama.patience" in keys, "planner.search.expansions" in keys
    (True, True)
    """
    keys: dict[str, dataclasses.Field[Any]] = {}

    def walk(settings: Any, prefix: str) -> None:
        for item in _leaves(settings):
            keys[prefix + item.name] = item
        for name, value in _sections(settings):
            walk(value, f"{prefix}{name}.")

    walk(AgentConfig() if config is None else config, "")
    return keys


def _section_names() -> frozenset[str]:
    names: set[str] = set()

    def walk(settings: Any, prefix: str) -> None:
        for name, value in _sections(settings):
            names.add(prefix + name)
            walk(value, f"{prefix}{name}.")

    walk(AgentConfig(), "")
    return frozenset(names)


def _did_you_mean(word: str, known: Iterable[str]) -> str:
    # "; did you mean X?" for the closest known word (a key with the same last part first).
    known = list(known)
    last = word.rsplit(".", 1)[-1]
    same_end = [k for k in known if k.rsplit(".", 1)[-1] == last]
    close = same_end[:3] or difflib.get_close_matches(word, known, n=1)
    if not close:
        close = difflib.get_close_matches(last, [k.rsplit(".", 1)[-1] for k in known], n=1)
        close = [k for k in known if close and k.rsplit(".", 1)[-1] == close[0]][:3]
    return f"; did you mean {' or '.join(close)}?" if close else ""


def _unknown(key: str) -> str:
    known = [*setting_keys(), *_section_names()]
    hint = _did_you_mean(key, known) or " (sbl run --print-agent-config lists every key)"
    return f"unknown agent setting {key!r}{hint}"


def parse_set(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` of ``--set`` as ``(key, value)``, the value read as TOML (or one word).

    >>> parse_set("goal.shown-panorama.patience=2"), parse_set("planner.kind=regression")
    (('goal.shown-panorama.patience', 2), ('planner.kind', 'regression'))

    Raises:
        ConfigError: no ``=``, no key, or a value that is neither TOML nor one word.
    """
    key, equals, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not equals or not key:
        raise ConfigError(f"--set {text}: expected KEY=VALUE, e.g. --set explorer.sweep.rate=0.1")
    try:
        return key, tomllib.loads(f"v = {raw}")["v"]
    except (ValueError, RecursionError):  # TOMLDecodeError, thousands of digits, of brackets
        if _WORD.fullmatch(raw):
            return key, raw
        raise ConfigError(
            f'--set {text}: {raw!r} is not a TOML value (a number, true/false, "text")'
        ) from None


def read_agent_config(path: str | Path) -> dict[str, Any]:
    """The settings of an agent config file (``.toml`` or ``.json``), as it holds them.

    Raises:
        ConfigError: one line naming the file: not ``.toml``/``.json``, unreadable, not valid,
            or not a table at the top.
    """
    where = shown(str(path))
    suffix = Path(path).suffix.lower()
    if suffix not in (".json", ".toml"):  # before a byte is read
        raise ConfigError(f"--agent-config {where}: expected a .toml or .json file")
    text = read_text(Path(path), what="agent config", error=ConfigError, limit=MAX_TEXT_BYTES)
    raw = (
        loads_json(text, where=where, error=ConfigError)
        if suffix == ".json"
        else loads_toml(text, where)
    )
    if not isinstance(raw, dict):
        raise ConfigError(f"--agent-config {where}: expected a table of settings at the top level")
    return raw


def _flat(raw: Mapping[str, Any], prefix: str, where: str) -> Iterable[tuple[str, Any]]:
    # A file's (or a --set's) nested tables as (dotted key, value), each key checked.
    sections, keys = _section_names(), setting_keys()
    for name, value in raw.items():
        key = f"{prefix}{name}"
        if key in sections:
            if not isinstance(value, Mapping):
                raise ConfigError(f"{where}{key}: is a table of settings ([{key}]), got {value!r}")
            yield from _flat(value, f"{key}.", where)
        elif key in keys:
            yield key, value
        else:
            raise ConfigError(f"{where}{_unknown(key)}")


def _checked(config: AgentConfig, key: str, value: Any, where: str) -> AgentConfig:
    # ``config`` with one setting replaced; a bad value is one line starting with ``where``.
    meta = setting_keys(config)[key].metadata
    if meta.get("check") == "part" and isinstance(value, str) and value not in meta["registry"]:
        if ":" in value:  # a user's own part: imported and registered under that name
            register_part(meta["registry"], value, f"{where}{key}: ")
            return with_overrides(config, {key: value})
        names = sorted(meta["registry"])
        raise ConfigError(
            f"{where}unknown {meta['what']} {value!r} for {key}"
            f"{_did_you_mean(value, names)} (known: {', '.join(names)})"
        )
    try:
        return with_overrides(config, {key: value})
    except ConfigError as exc:
        raise ConfigError(f"{where}{exc}") from None


def register_part(registry: Registry[Any], entry: str, where: str = "") -> None:
    """Import the part ``module:Class`` and register it in ``registry`` under that name.

    This is how ``sbl run --planner mypkg.parts:MyPlanner`` (or ``--set explorer.kind=...``,
    ``goal.visible``, ``goal.hidden``) uses a part of the user's own, as
    :func:`sbl.agent.register_planner` and the like would from Python. The module is found on
    ``sys.path`` (an installed package, or ``PYTHONPATH``).

    Raises:
        ConfigError: one line starting with ``where``: not ``module:Class``, the module cannot
            be imported, it has no such class, or that is not a part of its kind.
    """
    module, _, name = entry.partition(":")
    if not module or not name or ":" in name:
        raise ConfigError(f"{where}expected a name or module:Class, got {entry!r}")
    try:
        part: Any = importlib.import_module(module)
        for attr in name.split("."):
            part = getattr(part, attr)
    except ImportError as exc:
        raise ConfigError(f"{where}cannot import {module!r} ({exc})") from None
    except AttributeError:
        raise ConfigError(f"{where}module {module!r} has no {name!r}") from None
    except Exception as exc:  # the user's module failed as it ran: say how, in one line
        raise ConfigError(
            f"{where}importing {module!r} failed: {type(exc).__name__}: {exc}"
        ) from None
    try:
        registry.register(entry, part)
    except ConfigError as exc:
        raise ConfigError(f"{where}{exc}") from None


def agent_overrides(
    config: AgentConfig,
    *,
    file: str | Path | None = None,
    planner: str | None = None,
    sets: Iterable[str] = (),
) -> dict[str, Any]:
    """The settings of ``--agent-config``, ``--planner`` and ``--set``, checked over ``config``.

    The result maps dotted keys to values (:func:`sbl.agent.with_overrides` takes it); a key
    given twice keeps its last value (``--set`` after ``--planner`` after the file).

    Raises:
        ConfigError: one line naming the option (and for a file, the file and the key): an
            unknown key or a bad value, with "did you mean" where one is close.
    """
    given: list[tuple[str, Any, str]] = []
    if file is not None:
        where = f"--agent-config {shown(str(file))}: "
        given += [(k, v, where) for k, v in _flat(read_agent_config(file), "", where)]
    if planner is not None:
        given.append(("planner.kind", planner, "--planner: "))
    for text in sets:
        key, value = parse_set(text)
        where = f"--set {text}: "
        given += [(k, v, where) for k, v in _flat(_nested({key: value}), "", where)]
    overrides: dict[str, Any] = {}
    for key, value, where in given:
        config = _checked(config, key, value, where)
        overrides.pop(key, None)  # the last given, last in order
        overrides[key] = value
    return overrides


def _nested(raw: Mapping[str, Any]) -> dict[str, Any]:
    # {"a.b.c": v} as {"a": {"b": {"c": v}}}, for _flat to walk like a file's tables.
    nested: dict[str, Any] = {}
    for key, value in raw.items():
        *heads, last = key.split(".")
        inner = nested
        for head in heads:
            inner = inner.setdefault(head, {})
        inner[last] = value
    return nested


def _docs(cls: type) -> dict[str, str]:
    # ``field -> text`` from the ``Attributes:`` sections of the class and of the classes it
    # extends (a part's settings extend another's), or from docstrings under fields.
    docs: dict[str, str] = {}
    for base in reversed(cls.__mro__[:-1]):
        if dataclasses.is_dataclass(base):
            docs |= _own_docs(base)
    return docs


def _own_docs(cls: type) -> dict[str, str]:
    docs = dict(field_docs(cls))
    text = cls.__doc__ or ""
    text = inspect.cleandoc(text)
    if "Attributes:" in text:
        name = None
        for line in text.split("Attributes:", 1)[1].splitlines():
            match = re.fullmatch(r" {4}(\w+): (.*)", line)
            if match:
                name = match.group(1)
                docs[name] = match.group(2).strip()
            elif name is not None and line.startswith(" " * 8):
                docs[name] += " " + line.strip()
            elif line.strip():
                break
    return {k: re.sub(r":\w+:`~?([^`]*)`", r"`\1`", v) for k, v in docs.items()}


def agent_config_toml(config: AgentConfig, name: str) -> str:
    """``config`` as a commented TOML file of every key (``sbl run --print-agent-config``).

    ``name`` is the preset it came from, said in the first line. Read back
    (:func:`agent_overrides` with ``file=``) over that preset, it is ``config`` again.
    """
    lines = [
        f"# sbl agent config: every table and key of the {name} preset, with its value. A file",
        "# needs only the keys it changes (sbl run --agent-config FILE); one key:",
        "# --set SECTION.KEY=VALUE, e.g. --set planner.search.expansions=100.",
    ]

    def table(settings: Any, prefix: str, doc: str) -> None:
        if not dataclasses.fields(settings):
            return  # a part with no settings
        lines.append("")
        lines.extend(toml_comment(doc))
        lines.append(f"[{prefix}]")
        docs = _docs(type(settings))
        for item in _leaves(settings):
            lines.extend(toml_comment(docs.get(item.name, "")))
            lines.append(f"{item.name} = {toml_value(getattr(settings, item.name))}")
        for name, value in _sections(settings):
            inner = docs.get(name) or _summary(type(value))
            table(value, f"{prefix}.{_toml_key(name)}", inner)

    top = _docs(AgentConfig)
    for name, value in _sections(config):
        table(value, name, top.get(name, ""))
    return "\n".join(lines) + "\n"


def _summary(cls: type) -> str:
    # The first line of a class's docstring: what a part's own table of settings is.
    return (inspect.getdoc(cls) or "").split("\n", 1)[0]


def _toml_key(name: str) -> str:
    # A part's name as a TOML key: bare where it can be (``search``, ``shown-panorama``).
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else toml_value(name)
