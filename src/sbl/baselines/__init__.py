"""The agents compared in the experiments, selectable by name.

``make_agent(name, action_names, seed=..., env_config=...)`` builds a fresh agent; :data:`AGENTS`
lists the names, each with a one-line description:

* ``sbl`` -- Surprise-Based Learning (:mod:`sbl.agent`), imported only when asked for;
* ``random`` -- uniform random actions (:mod:`sbl.baselines.random_agent`);
* ``qlearning`` -- tabular Q-learning on discretised percepts, what SBL sees
  (:mod:`sbl.baselines.qlearning`);
* ``qlearning-pose`` -- the same on the true discretised pose (privileged: an upper bound for
  model-free learning);
* ``dynaq`` -- Dyna-Q, Q-learning plus a learned model replayed after every step, on the same
  percepts (:mod:`sbl.baselines.dynaq`): the model-based peer;
* ``dynaq-pose`` -- the same on the true discretised pose (privileged);
* ``oracle`` -- shortest path from the true pose, replanned every step (privileged: the physical
  limit; :mod:`sbl.baselines.oracle`).

``env_config`` is the arena's :class:`~sbl.arena.config.ArenaConfig`: the percept discretisation
needs the image size and the range sensor's reach, the pose grid the arena size, the oracle all
of it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Final

from sbl.contracts import Agent
from sbl.errors import ConfigError

__all__ = ["AGENTS", "agent_values", "make_agent", "parse_agents", "percept_states", "pose_states"]

Factory = Callable[[Sequence[str], int, Any], Agent]


def _sbl(
    action_names: Sequence[str],
    seed: int,
    env_config: Any,
    settings: Mapping[str, Any] | None = None,
) -> Agent:
    # Imported when asked for: the SBL agent (learner, planner) is not needed by the baselines.
    from sbl.agent import build_agent, with_overrides
    from sbl.agent.build import preset
    from sbl.arena import ArenaConfig

    name = "arena" if isinstance(env_config, ArenaConfig) else "general"
    return build_agent(action_names, seed=seed, preset=with_overrides(preset(name), settings or {}))


def _random(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.random_agent import RandomAgent

    return RandomAgent(action_names, seed=seed)


def percept_states(config: Any, env_config: Any) -> Any:
    """What ``qlearning`` and ``dynaq`` see: the percepts, binned by ``config``'s settings."""
    from sbl.baselines.qlearning import PerceptStates

    return PerceptStates(
        image_width=float(env_config.camera.width),
        image_height=float(env_config.camera.height),
        sensor_ranges={"range": (0.0, float(env_config.range_sensor.max_range))},
        x_bins=config.x_bins,
        size_split=config.size_split,
        sensor_bins=config.sensor_bins,
    )


def pose_states(config: Any, env_config: Any) -> Any:
    """What ``qlearning-pose`` and ``dynaq-pose`` see: the true pose on ``config``'s grid."""
    from sbl.baselines.qlearning import PoseStates

    size = float(env_config.arena.size)
    return PoseStates(size, size, cells=config.pose_cells, heading_bins=config.heading_bins)


def _qlearning(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.qlearning import QLEARNING, QLearningAgent

    states = percept_states(QLEARNING, env_config)
    return QLearningAgent(
        action_names, seed=seed, states=states, config=QLEARNING, name="qlearning"
    )


def _qlearning_pose(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.qlearning import QLEARNING_POSE, QLearningAgent

    states = pose_states(QLEARNING_POSE, env_config)
    return QLearningAgent(
        action_names, seed=seed, states=states, config=QLEARNING_POSE, name="qlearning-pose"
    )


def _dynaq(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.dynaq import DYNAQ, DynaQAgent

    states = percept_states(DYNAQ, env_config)
    return DynaQAgent(action_names, seed=seed, states=states, config=DYNAQ, name="dynaq")


def _dynaq_pose(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.dynaq import DYNAQ_POSE, DynaQAgent

    states = pose_states(DYNAQ_POSE, env_config)
    return DynaQAgent(action_names, seed=seed, states=states, config=DYNAQ_POSE, name="dynaq-pose")


def _oracle(action_names: Sequence[str], seed: int, env_config: Any) -> Agent:
    from sbl.baselines.oracle import OracleAgent

    return OracleAgent(action_names, seed=seed, env_config=env_config)


_FACTORIES: Final[dict[str, Factory]] = {
    "sbl": _sbl,
    "random": _random,
    "qlearning": _qlearning,
    "qlearning-pose": _qlearning_pose,
    "dynaq": _dynaq,
    "dynaq-pose": _dynaq_pose,
    "oracle": _oracle,
}

#: Every agent name, with a one-line description.
AGENTS: Final[Mapping[str, str]] = {
    "sbl": "Surprise-Based Learning: learns prediction rules from its surprises",
    "random": "uniform random actions",
    "qlearning": "tabular Q-learning on discretised percepts (what SBL sees)",
    "qlearning-pose": "tabular Q-learning on the true discretised pose (privileged)",
    "dynaq": "Dyna-Q: Q-learning plus a learned model replayed, on the same percepts",
    "dynaq-pose": "Dyna-Q on the true discretised pose (privileged)",
    "oracle": "shortest path from the true pose, replanned each step (privileged)",
}


def make_agent(
    name: str,
    action_names: Sequence[str],
    *,
    seed: int,
    env_config: Any,
    settings: Mapping[str, Any] | None = None,
) -> Agent:
    """A fresh agent called ``name`` for an arena with ``action_names``.

    ``settings`` (dotted key to value, :func:`sbl.agent.with_overrides`) change the ``sbl``
    agent's preset; the other agents have none.

    >>> make_agent("random", ["forward", "left"], seed=1, env_config=None).name
    'random'
    >>> make_agent("greedy", ["forward"], seed=1, env_config=None)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    sbl.errors.ConfigError: unknown agent 'greedy' (known: dynaq, dynaq-pose, ...)

    Raises:
        ConfigError: ``name`` is not in :data:`AGENTS`; settings for an agent other than
            ``sbl``, or settings the SBL agent refuses.
    """
    factory = _FACTORIES.get(name)
    if factory is None:
        raise ConfigError(f"unknown agent {name!r} (known: {', '.join(sorted(AGENTS))})")
    if settings:
        if name != "sbl":
            raise ConfigError(f"agent {name!r} has no settings to change (only sbl has)")
        return _sbl(tuple(action_names), seed, env_config, settings)
    return factory(tuple(action_names), seed, env_config)


def agent_values(name: str) -> dict[str, Any] | None:
    """The hyper-parameters baseline ``name`` is built with, as JSON; None for an agent with none.

    Stored experiment runs are keyed on them, so a run of other values is not reused.

    >>> agent_values("qlearning")["alpha"], agent_values("random")
    (0.1, None)
    """
    import dataclasses

    from sbl.baselines.dynaq import DYNAQ, DYNAQ_POSE
    from sbl.baselines.qlearning import QLEARNING, QLEARNING_POSE

    values = {
        "qlearning": QLEARNING,
        "qlearning-pose": QLEARNING_POSE,
        "dynaq": DYNAQ,
        "dynaq-pose": DYNAQ_POSE,
    }.get(name)
    return None if values is None else dataclasses.asdict(values)


def parse_agents(text: str) -> tuple[str, ...]:
    """Agent names from a comma-separated list, validated, duplicates dropped, order kept.

    >>> parse_agents("sbl, qlearning,sbl")
    ('sbl', 'qlearning')

    Raises:
        ConfigError: an unknown or empty name.
    """
    names: list[str] = []
    for raw in text.split(","):
        name = raw.strip()
        if name not in AGENTS:
            raise ConfigError(f"unknown agent {name!r} (known: {', '.join(sorted(AGENTS))})")
        if name not in names:
            names.append(name)
    return tuple(names)
