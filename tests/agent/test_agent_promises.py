"""Issue 32: the library builds only agents it can reload.

``build_agent`` (the one way to build an agent) refuses what the state reader
(``SblAgent.from_json``) refuses — action names duplicated, empty or not strings — and a seed that
is negative, too large or not an integer, as ``ArenaEnv.reset`` does: a ``ConfigError`` (an
``SblError``) or a ``TypeError`` naming the argument, never numpy's ``ValueError`` from deep
inside.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sbl.agent import SblAgent, build_agent
from sbl.errors import ConfigError, SblError

ACTIONS = ["forward", "backward", "left", "right"]


@pytest.mark.parametrize(
    ("names", "error", "message"),
    [
        (["forward", "left", "forward"], ConfigError, "action_names[2] 'forward' is given twice"),
        (["forward", ""], ConfigError, "action_names[1] '' is empty"),
        (["forward", 3], TypeError, "action_names[1] must be a string, got 3"),
        (["forward", None], TypeError, "action_names[1] must be a string, got None"),
        ("forward", TypeError, "action_names must be a sequence of names, got str"),
        (4, TypeError, "action_names must be a sequence of names, got int"),
        ([], ConfigError, "SblAgent needs at least one action"),
    ],
)
def test_action_names_the_reader_would_refuse_are_refused(
    names: Any, error: type[Exception], message: str
) -> None:
    with pytest.raises(error) as raised:
        build_agent(names, seed=0)
    assert message in str(raised.value) and "\n" not in str(raised.value)
    if isinstance(names, list) and names:
        # The reader refuses the same names in a saved state: nothing built could not reload.
        state = build_agent(ACTIONS, seed=0).to_json()
        with pytest.raises(ConfigError, match="actions"):
            SblAgent.from_json({**state, "actions": names})


@pytest.mark.parametrize(
    ("seed", "error", "message"),
    [
        (-1, ConfigError, "seed must be between 0 and 2**63 - 1, got -1"),
        (2**63, ConfigError, f"seed must be between 0 and 2**63 - 1, got {2**63}"),
        (1.5, TypeError, "seed must be an integer, got float"),
        (True, TypeError, "seed must be an integer, got bool"),
        ("3", TypeError, "seed must be an integer, got str"),
        (None, TypeError, "seed must be an integer, got NoneType"),
    ],
)
def test_a_seed_out_of_range_or_not_an_integer_is_refused(
    seed: Any, error: type[Exception], message: str
) -> None:
    with pytest.raises(error) as raised:
        build_agent(ACTIONS, seed=seed)
    assert str(raised.value) == f"SblAgent: {message}"
    assert issubclass(error, TypeError) or isinstance(raised.value, SblError)


def test_what_is_built_saves_and_loads_exactly() -> None:
    names = ["avancer", "reculer", "gauche \u2190", "droite"]
    numpy_seed: Any = np.int64(7)  # what a seed drawn with numpy is
    for seed in (0, numpy_seed, 2**63 - 1):
        agent = build_agent(names, seed=seed, preset="arena")
        state = agent.to_json()
        again = SblAgent.from_json(state)
        assert again.actions == tuple(names) and again.to_json() == state
    # A numpy integer seed is the same seed as the int.
    assert build_agent(ACTIONS, seed=numpy_seed).to_json() == build_agent(ACTIONS, seed=7).to_json()


def test_build_agent_is_the_one_way_to_build_an_agent() -> None:
    # SblAgent's constructor is the builder's: nothing else calls it (its own class reads saved
    # states with cls(...)), not a test, a benchmark, an example, the README nor the docs.
    root = Path(__file__).resolve().parents[2]
    builder = root / "src" / "sbl" / "agent" / "build.py"
    direct = re.compile(r"(?<![\w.])SblAgent\(")
    paths = [root / "README.md"] + [
        path
        for folder in ("src", "tests", "benchmarks", "examples", "docs")
        for path in sorted((root / folder).rglob("*"))
        if path.suffix in {".py", ".md"} and path != builder
    ]
    found = [
        f"{path.relative_to(root)}:{number}"
        for path in paths
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if direct.search(line)
    ]
    assert found == []
