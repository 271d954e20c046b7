"""The trial runner: one agent, one environment, one trial at a time.

A **trial** resets the environment (optionally moving the start pose and the platform), tells the
agent where it is (and, for a visible goal, what the goal looks like), then loops
``act`` → ``env.step`` → ``observe`` until the world says the robot stands on the platform
(``terminated``) or ``max_actions`` have been spent. Reaching the goal is always judged by the
world, never by the agent: the goal is reached when the world's goal signal comes (a reward above
0, or ``info["on_platform"]``); for a visible goal the platform region *is* the goal region. An
episode that ends otherwise (``terminated`` without the signal, or ``truncated``) ends the trial
unreached.

Any Gymnasium environment will do whose ``info`` carries a :class:`Scene` under ``"scene"`` and
whose actions have names (:attr:`TrialEnv.action_names`): the arena, or any image environment
wrapped in :class:`sbl.adapters.SceneAdapter`. The arena's extras are optional: ``platform`` and
``info["pose"]`` give the trial's start, trace and shortest path (:attr:`TrialResult.poses`,
:attr:`TrialResult.oracle_actions`), ``scene_at`` the view of a visible goal. They are looked up
through Gymnasium wrappers (``get_wrapper_attr``), so ``gymnasium.make``'s wrappers are no bar.

The environment is seeded on the first reset only (``seed=`` of :func:`run_trial`, passed by
:func:`run_trials` to its first trial); later trials continue the environment's own generator, as a
Gymnasium environment expects.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from sbl.arena.config import ArenaConfig
from sbl.arena.oracle import shortest_length
from sbl.contracts import Agent
from sbl.errors import ConfigError
from sbl.percepts import Scene
from sbl.runlog import LogEntry

__all__ = [
    "LogEntry",
    "OracleFn",
    "StepRecord",
    "TrialEnv",
    "TrialResult",
    "arena_oracle",
    "run_trial",
    "run_trials",
]

Pose = tuple[float, float, float]
#: ``oracle(start_pose, platform_xy) -> the shortest number of actions, or None``.
OracleFn = Callable[[Pose, tuple[float, float]], int | None]


class TrialEnv(Protocol):
    """What the runner needs of an environment: Gymnasium's ``reset`` and ``step``.

    ``info`` of ``reset`` and ``step`` must carry ``"scene"`` (a :class:`Scene`), and the
    environment (or a wrapper of it) must have ``action_names``, the name of each action index.
    Optional, as the arena's :class:`~sbl.arena.ArenaEnv` has them: ``info["pose"]``
    ``(x, y, heading)``, a ``platform`` attribute (the current platform ``(x, y, radius)`` or None)
    and ``scene_at(pose, noise=False, faults=False)``, the scene seen from a pose.
    """

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]: ...

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]: ...


@dataclass(frozen=True, slots=True)
class StepRecord:
    """What happened at one step; handed to ``on_step`` and summarised in :class:`TrialResult`."""

    index: int
    before: Scene
    action: str
    after: Scene
    reward: float
    info: Mapping[str, Any]
    rules: int | None
    rejected: int | None
    surprises: int | None


@dataclass(frozen=True, slots=True)
class TrialResult:
    """The outcome of one trial.

    Attributes:
        reached: the world reported the robot on the platform before the action cap.
        actions: actions executed in this trial.
        oracle_actions: the oracle's noise-free shortest path length from this trial's start pose
            to the platform, or None when no oracle was given, it found no path, or the
            environment reports no pose or platform.
        platform: the platform centre (x, y) of this trial, None without a platform.
        poses: the trace, the start pose first (``actions + 1`` poses); empty where the
            environment reports no pose.
        dwelt: actions spent on the platform after reaching a hidden goal (not counted in
            ``actions``; see ``dwell`` of :func:`run_trial`).
        log: one :class:`~sbl.runlog.LogEntry` per scene (``actions + dwelt + 1`` entries): what
            ``sbl learn`` replays (write it with :func:`sbl.runlog.write_log`).
        rules: active rule count after each step, when the agent exposes a learner (else empty).
        rejected: rejected rule count after each step, likewise.
        surprises: surprise count after each step, likewise.
    """

    reached: bool
    actions: int
    oracle_actions: int | None
    platform: tuple[float, float] | None
    poses: tuple[Pose, ...]
    log: tuple[LogEntry, ...] = field(repr=False)
    dwelt: int = 0
    rules: tuple[int, ...] = field(default=(), repr=False)
    rejected: tuple[int, ...] = field(default=(), repr=False)
    surprises: tuple[int, ...] = field(default=(), repr=False)

    @property
    def start(self) -> Pose:
        """The start pose (x, y, heading), the first of :attr:`poses`.

        Raises:
            ConfigError: the environment reports no pose.
        """
        if not self.poses:
            raise ConfigError("this trial's environment reports no pose (no info['pose'])")
        return self.poses[0]

    def log_lines(self) -> list[dict[str, Any]]:
        """The trial as ``sbl learn`` JSON-lines records."""
        return [entry.to_json() for entry in self.log]


def _pose(info: Mapping[str, Any]) -> Pose | None:
    if "pose" not in info:
        return None
    x, y, heading = info["pose"]
    return (float(x), float(y), float(heading))


def _extra(env: Any, name: str) -> Any:
    """The attribute ``name`` of ``env`` or of an environment it wraps, or None if none has it."""
    try:
        if hasattr(env, "get_wrapper_attr"):
            return env.get_wrapper_attr(name)
        return getattr(env, name)
    except AttributeError:
        return None


def _scene(info: Mapping[str, Any], when: str) -> Scene:
    scene = info.get("scene")
    if not isinstance(scene, Scene):
        raise ConfigError(
            f"the environment's info after {when} has no Scene under 'scene': wrap an image "
            "environment in sbl.adapters.SceneAdapter"
        )
    return scene


def _with_platform(info: Mapping[str, Any], platform: tuple[float, float] | None) -> dict[str, Any]:
    # Privileged agents (the oracle) read the platform from info, as they read the pose.
    return {**info, "platform": platform}


def _learner_counts(agent: Agent) -> tuple[int | None, int | None, int | None]:
    learner = getattr(agent, "learner", None)
    if learner is None:
        return None, None, None
    return len(learner.rules), int(learner.rejected_count), int(learner.surprise_count)


def _step(
    env: TrialEnv,
    agent: Agent,
    scene: Scene,
    action: str,
    index: int,
    platform: tuple[float, float] | None,
) -> tuple[Scene, dict[str, Any], float, bool, bool]:
    # One action in the world, and the agent told what came of it.
    _, reward, terminated, truncated, step_info = env.step(index)
    after_info = _with_platform(step_info, platform)
    after = _scene(after_info, "a step")
    agent.observe(scene, action, after, float(reward), after_info)
    return after, after_info, float(reward), bool(terminated), bool(truncated)


def run_trial(
    env: TrialEnv,
    agent: Agent,
    *,
    max_actions: int,
    visible: bool = False,
    goal_pose: Pose | None = None,
    goal_heading: float = 0.0,
    options: dict[str, Any] | None = None,
    seed: int | None = None,
    oracle: OracleFn | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    dwell: int = 0,
) -> TrialResult:
    """Run one trial of ``agent`` in ``env``.

    The ``info`` the agent gets is the environment's plus ``"platform"`` (the platform centre or
    None), for privileged agents such as the oracle.

    Args:
        env: the environment (reset here, with ``seed`` and ``options``).
        agent: the decision maker.
        max_actions: the action cap of this trial.
        visible: give the agent the goal scene (the view from ``goal_pose``); else the goal is
            hidden and only the platform's reward tells the agent where it is.
        goal_pose: the pose whose noise-free view (with the faults active at the trial's start) is
            the visible goal; default: the platform centre facing ``goal_heading`` (radians).
        goal_heading: the heading of the default goal pose.
        options: passed to ``env.reset`` (e.g. ``{"start": (x, y, h), "platform": (x, y)}``).
        seed: passed to ``env.reset``; give it on an environment's first trial only.
        oracle: shortest-path oracle for :attr:`TrialResult.oracle_actions`.
        on_step: called after every step with its :class:`StepRecord`.
        dwell: after reaching a hidden goal, up to this many more actions on the platform (the
            dwell ends if the robot steps off), not counted in :attr:`TrialResult.actions` (the
            agent's ``info`` then has ``"dwelling": True``); they are in the log, which then
            has more entries.

    Returns:
        The :class:`TrialResult`.

    Raises:
        ConfigError: ``max_actions`` is negative, or a visible goal has neither pose nor platform.
    """
    if max_actions < 0:
        raise ConfigError(f"max_actions must be >= 0, got {max_actions}")
    _, raw_info = env.reset(seed=seed, options=options)
    action_names = _extra(env, "action_names")
    if action_names is None:
        raise ConfigError(
            "the environment has no action_names: wrap it in sbl.adapters.SceneAdapter"
        )
    names = list(action_names)
    index_of = {name: i for i, name in enumerate(names)}
    disk = _extra(env, "platform")
    platform = None if disk is None else (float(disk[0]), float(disk[1]))
    info = _with_platform(raw_info, platform)
    scene = _scene(info, "reset")
    start = _pose(info)
    goal: Scene | None = None
    if visible:
        scene_at = _extra(env, "scene_at")
        if scene_at is None:
            raise ConfigError(
                "a visible goal is the view from the goal, and this environment has no "
                "scene_at to show it: use a hidden goal (its reward is the goal signal)"
            )
        pose = goal_pose
        if pose is None:
            if platform is None:
                raise ConfigError("a visible goal needs a goal pose or a platform")
            pose = (platform[0], platform[1], goal_heading)
        # What the robot would see standing there now: no noise, but the faults active now.
        goal = scene_at(pose, noise=False, faults=True)
    oracle_actions = None
    if oracle is not None and platform is not None and start is not None:
        oracle_actions = oracle(start, platform)

    agent.begin_trial(scene, info, goal)
    poses = [] if start is None else [start]
    log: list[LogEntry] = []
    rules: list[int] = []
    rejected: list[int] = []
    surprises: list[int] = []
    on_goal = bool(info.get("on_platform", False))
    reached = on_goal
    actions = 0
    while not reached and actions < max_actions:
        action = agent.act(scene, info)
        if action not in index_of:
            raise ConfigError(f"agent {agent.name!r} chose unknown action {action!r} ({names})")
        after, after_info, reward, terminated, truncated = _step(
            env, agent, scene, action, index_of[action], platform
        )
        log.append(LogEntry(scene, action, on_goal))
        actions += 1
        counts = _learner_counts(agent)
        if counts[0] is not None:
            rules.append(counts[0])
            rejected.append(counts[1] or 0)
            surprises.append(counts[2] or 0)
        if on_step is not None:
            on_step(StepRecord(actions, scene, action, after, float(reward), after_info, *counts))
        pose = _pose(after_info)
        if pose is not None and poses:
            poses.append(pose)
        scene, info = after, after_info
        # The goal signal: any reward (MiniGrid pays less than 1 for a slow arrival).
        on_goal = float(reward) > 0 or bool(info.get("on_platform", False))
        reached = on_goal
        if terminated or truncated:
            break
    dwelt = 0
    if reached and not visible:
        # Dwell (the Morris protocol): the robot stays on the platform for a while, looking
        # around, so that it can remember the place by as many views as it can.
        for _ in range(dwell):
            action = agent.act(scene, {**info, "dwelling": True})
            after, after_info, reward, _, _ = _step(
                env, agent, scene, action, index_of[action], platform
            )
            log.append(LogEntry(scene, action, on_goal))
            dwelt += 1
            scene, info = after, after_info
            on_goal = float(reward) > 0 or bool(info.get("on_platform", False))
            if not on_goal:
                break  # the robot stepped off: the dwell is over
    log.append(LogEntry(scene, None, on_goal))
    agent.end_trial(reached)
    return TrialResult(
        reached=reached,
        actions=actions,
        oracle_actions=oracle_actions,
        platform=platform,
        poses=tuple(poses),
        log=tuple(log),
        dwelt=dwelt,
        rules=tuple(rules),
        rejected=tuple(rejected),
        surprises=tuple(surprises),
    )


def run_trials(
    env: TrialEnv,
    agent: Agent,
    *,
    trials: int,
    max_actions: int,
    seed: int | None = None,
    schedule: Sequence[dict[str, Any] | None] | None = None,
    visible: bool = False,
    goal_heading: float = 0.0,
    oracle: OracleFn | None = None,
    dwell: int = 0,
) -> list[TrialResult]:
    """Run ``trials`` trials of one agent in one environment; the agent keeps what it learned.

    Args:
        env: the environment; seeded with ``seed`` on the first trial only.
        agent: the decision maker.
        trials: how many trials.
        max_actions: the action cap of each trial.
        seed: the seed of the first reset.
        schedule: reset options per trial (start / platform relocations); ``None`` entries (or a
            missing schedule) reset with the environment's defaults.
        visible: visible goal (see :func:`run_trial`).
        goal_heading: heading of the visible goal pose.
        oracle: shortest-path oracle for :attr:`TrialResult.oracle_actions`.
        dwell: actions on the platform after a hidden goal is reached (see :func:`run_trial`).

    Returns:
        One :class:`TrialResult` per trial.

    Raises:
        ConfigError: ``trials`` is negative or the schedule is shorter than ``trials``.
    """
    if trials < 0:
        raise ConfigError(f"trials must be >= 0, got {trials}")
    if schedule is not None and len(schedule) < trials:
        raise ConfigError(f"schedule has {len(schedule)} entries for {trials} trials")
    results = []
    for k in range(trials):
        results.append(
            run_trial(
                env,
                agent,
                max_actions=max_actions,
                visible=visible,
                goal_heading=goal_heading,
                options=None if schedule is None else schedule[k],
                seed=seed if k == 0 else None,
                oracle=oracle,
                dwell=dwell,
            )
        )
    return results


def arena_oracle(config: ArenaConfig) -> OracleFn:
    """The arena's noise-free shortest-path length as an :data:`OracleFn` for ``config``."""
    radius = config.platform_radius

    def oracle(start: Pose, platform: tuple[float, float]) -> int | None:
        return shortest_length(config, start, platform, radius)

    return oracle
