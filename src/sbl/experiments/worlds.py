"""The experiments' arena, agents and random streams: every run builds its own from its seed."""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Sequence
from typing import Any

from sbl.arena import ArenaConfig, ArenaEnv, parse_faults
from sbl.baselines import make_agent
from sbl.contracts import Agent
from sbl.errors import ConfigError

__all__ = ["arena_config", "build", "pose_rad", "seeds_for"]


def seeds_for(seed: int, purpose: str) -> int:
    """An independent seed for one purpose (``"env"``, ``"agent"``, ``"actions"``…) of a run.

    Every run draws its environment, agent and scripted actions from separate streams derived
    from the run's seed, so changing one part never shifts another's random numbers.

    >>> seeds_for(0, "env") == seeds_for(0, "env") != seeds_for(0, "agent")
    True

    Raises:
        ConfigError: ``seed`` is negative.
    """
    import numpy as np

    if seed < 0:
        raise ConfigError(f"seed {seed}: a run's seed is 0 or more")
    sequence = np.random.SeedSequence([seed, zlib.crc32(purpose.encode("utf-8"))])
    return int(sequence.generate_state(1)[0])


def arena_config(**changes: Any) -> ArenaConfig:
    """The experiments' arena: the defaults of :class:`ArenaConfig` with ``changes`` applied."""
    return dataclasses.replace(ArenaConfig(), **changes)


def pose_rad(pose_deg: Sequence[float]) -> tuple[float, float, float]:
    """``(x, y, heading_deg)`` -> ``(x, y, heading_rad)`` as the environment takes it."""
    x, y, heading = pose_deg
    return (float(x), float(y), math.radians(float(heading)))


def build(config: ArenaConfig, faults: str, agent: str, seed: int) -> tuple[ArenaEnv, Agent]:
    """A fresh environment with ``faults`` and a fresh ``agent`` for run ``seed``."""
    env = ArenaEnv(config, faults=parse_faults(faults))
    return env, make_agent(
        agent, env.action_names, seed=seeds_for(seed, "agent"), env_config=config
    )
