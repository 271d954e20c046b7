"""One way to build the SBL agent: a named preset, with settings overridden by concern."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sbl.agent.agent import PredictorFactory, SblAgent
from sbl.agent.config import PRESETS, AgentConfig, with_overrides
from sbl.errors import ConfigError

__all__ = ["build_agent", "preset"]


def preset(name: str) -> AgentConfig:
    """The configuration called ``name`` in :data:`sbl.agent.PRESETS`.

    Raises:
        ConfigError: no preset has that name.
    """
    if name not in PRESETS:
        raise ConfigError(f"unknown agent preset {name!r} (known: {', '.join(sorted(PRESETS))})")
    return PRESETS[name]


def build_agent(
    action_names: Sequence[str],
    *,
    seed: int,
    preset: str | AgentConfig = "general",
    predictor: PredictorFactory | None = None,
    **overrides: Any,
) -> SblAgent:
    """A new SBL agent for ``action_names``, from a preset with ``overrides``.

    ``preset`` names a configuration of :data:`~sbl.agent.PRESETS` (``arena`` for the built-in
    arena, ``general`` for any other environment) or is an :class:`AgentConfig`. Each override
    replaces one section or some of its settings, by the section's name: ``planner={"kind":
    "regression"}``, ``goal=GoalSettings(...)``; a part's own settings are reached by its name
    (``planner={"search": {"expansions": 200}}``, ``explorer={"sweep": {"lane": 4}}``).

    >>> agent = build_agent(["forward", "left"], seed=0, preset="arena", planner={"kind": "search"})
    >>> agent.config.planner.kind, agent.config.explorer.of("sweep").run
    ('search', 8)

    Raises:
        ConfigError: an unknown preset or setting, or a value a setting refuses.
    """
    config = preset if isinstance(preset, AgentConfig) else _preset(preset)
    return SblAgent(
        action_names, seed=seed, config=with_overrides(config, overrides), predictor=predictor
    )


_preset = preset
