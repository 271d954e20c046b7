"""The experiments' arena, agents and random streams: every run builds its own from its seed."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

from sbl.arena import ArenaConfig, ArenaEnv, parse_faults
from sbl.baselines import make_agent
from sbl.contracts import Agent
from sbl.seeds import derive as seeds_for  # the runs' streams: sbl.seeds owns them

__all__ = ["arena_config", "build", "pose_rad", "seeds_for"]


def arena_config(**changes: Any) -> ArenaConfig:
    """The experiments' arena: the defaults of :class:`ArenaConfig` with ``changes`` applied."""
    return dataclasses.replace(ArenaConfig(), **changes)


def pose_rad(pose_deg: Sequence[float]) -> tuple[float, float, float]:
    """``(x, y, heading_deg)`` -> ``(x, y, heading_rad)`` as the environment takes it."""
    x, y, heading = pose_deg
    return (float(x), float(y), math.radians(float(heading)))


def build(
    config: ArenaConfig,
    faults: str,
    agent: str,
    seed: int,
    settings: Sequence[tuple[str, Any]] = (),
) -> tuple[ArenaEnv, Agent]:
    """A fresh environment with ``faults`` and a fresh ``agent`` for run ``seed``.

    The agent is built with the run's seed, as ``sbl run`` builds it (:mod:`sbl.seeds`: the world
    is reset with it too). ``settings`` are the SBL agent's (a job's ``agent_settings``: dotted
    key, value).
    """
    env = ArenaEnv(config, faults=parse_faults(faults))
    return env, make_agent(
        agent,
        env.action_names,
        seed=seed,
        env_config=config,
        settings=dict(settings),
    )
