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

from sbl.contracts import (
    Agent,
    DwellingAgent,
    LearnerStats,
    LearningAgent,
    PrivilegedAgent,
    TrialEnv,
)
from sbl.errors import ConfigError
from sbl.percepts import Scene
from sbl.runlog import LogEntry

__all__ = [
    "MemoryRecorder",
    "OracleFn",
    "StepRecord",
    "TrialEnv",
    "TrialRecorder",
    "TrialResult",
    "TrialSpec",
    "run_trial",
    "run_trials",
]

Pose = tuple[float, float, float]
#: ``oracle(start_pose, platform_xy) -> the shortest number of actions, or None`` (the arena's
#: is :func:`sbl.arena.oracle.arena_oracle`).
OracleFn = Callable[[Pose, tuple[float, float]], int | None]


class TrialRecorder(Protocol):
    """Where a trial's log, trace and learner counts go as they are made.

    :func:`run_trial` hands every log entry, pose and count to its recorder the moment it has
    it: the default :class:`MemoryRecorder` keeps them for the :class:`TrialResult`; ``sbl run``
    writes them to disk, so that a run of any length takes bounded memory.
    """

    def entry(self, entry: LogEntry) -> None:
        """One line of the log (a scene, the action taken in it, the goal signal)."""

    def pose(self, pose: Pose, decision: str = "") -> None:
        """One pose of the trace (the start pose first), and how its action was chosen.

        ``decision`` is the agent's own word for it (the SBL agent's ``decision``: ``homing``,
        ``plan``, ``explore``, ``random``), empty for the start pose or an agent that says none.
        """

    def counts(self, rules: int, rejected: int, surprises: int) -> None:
        """The learner's statistics after one step (learning agents only)."""


class MemoryRecorder:
    """A :class:`TrialRecorder` that keeps everything in lists (one trial's worth)."""

    def __init__(self) -> None:
        self.log: list[LogEntry] = []
        self.poses: list[Pose] = []
        self.rules: list[int] = []
        self.rejected: list[int] = []
        self.surprises: list[int] = []

    def entry(self, entry: LogEntry) -> None:
        """Keep a log entry."""
        self.log.append(entry)

    def pose(self, pose: Pose, decision: str = "") -> None:
        """Keep a pose (how it was reached is only streamed to disk)."""
        self.poses.append(pose)

    def counts(self, rules: int, rejected: int, surprises: int) -> None:
        """Keep the learner's counts."""
        self.rules.append(rules)
        self.rejected.append(rejected)
        self.surprises.append(surprises)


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
    dwelling: bool = False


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
            environment reports no pose, or where a ``recorder`` was given to :func:`run_trial`
            (it has them), as for ``log``, ``rules``, ``rejected`` and ``surprises``.
        dwelt: actions spent on the platform after reaching the goal (not counted in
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
    start_pose: Pose | None = None

    @property
    def spl(self) -> float | None:
        """Success weighted by path length (Anderson et al. 2018): S·oracle/max(actions, oracle).

        1 for a trial reached by a shortest path, 0 for one not reached; None where there is no
        oracle path (no oracle, or a start on the goal).
        """
        if not self.oracle_actions:
            return None
        if not self.reached:
            return 0.0
        return self.oracle_actions / max(self.actions, self.oracle_actions)

    @property
    def start(self) -> Pose:
        """The start pose (x, y, heading).

        Raises:
            ConfigError: the environment reports no pose.
        """
        if self.start_pose is None:
            raise ConfigError("this trial's environment reports no pose (no info['pose'])")
        return self.start_pose

    def log_lines(self) -> list[dict[str, Any]]:
        """The trial as ``sbl learn`` JSON-lines records."""
        return [entry.to_json() for entry in self.log]


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """What one trial is: its action cap, its goal, how the environment is reset, the dwell.

    Attributes:
        max_actions: the action cap of this trial.
        visible: give the agent the goal scene; else the goal is hidden and only the platform's
            reward tells the agent where it is. The goal scene is the world's own
            (``env.goal_scene()``: in the arena, the view from the platform towards its nearest
            corner), unless ``goal_pose`` or ``goal_heading`` asks for another.
        goal_pose: a pose whose noise-free view (with the faults active at the trial's start) is
            the visible goal instead of the world's.
        goal_heading: the heading (radians) of the goal pose on the platform's centre, instead
            of the world's.
        options: passed to ``env.reset`` (e.g. ``{"start": (x, y, h), "platform": (x, y)}``).
        seed: passed to ``env.reset``; give it on an environment's first trial only.
        dwell: after reaching a hidden goal, up to this many more actions on the platform, for
            a :class:`~sbl.contracts.DwellingAgent` (on a shown goal: one whose
            ``dwells_on_shown_goal`` is true) in an environment that lets the episode go
            on (``supports_dwell``: the arena's ``reset(options={"dwell": N})``); the dwell ends
            when the episode does (N steps after arrival, or the robot steps off). Dwell actions
            are not counted in :attr:`TrialResult.actions` nor traced; they are in the log.
    """

    max_actions: int
    visible: bool = False
    goal_pose: Pose | None = None
    goal_heading: float | None = None
    options: Mapping[str, Any] | None = None
    seed: int | None = None
    dwell: int = 0

    def __post_init__(self) -> None:
        for name in ("max_actions", "dwell"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ConfigError(f"{name} must be >= 0, got {value!r}")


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


def _learner_counts(learner: LearnerStats | None) -> tuple[int | None, int | None, int | None]:
    if learner is None:
        return None, None, None
    return len(learner.rules), int(learner.rejected_count), int(learner.surprise_count)


def _goal_scene(
    env: TrialEnv,
    platform: tuple[float, float] | None,
    goal_pose: Pose | None,
    goal_heading: float | None,
) -> Scene:
    # The world owns what its goal looks like (goal_scene); a caller may ask for another pose.
    world_goal = _extra(env, "goal_scene")
    if goal_pose is None and goal_heading is None and world_goal is not None:
        scene = world_goal()
        if not isinstance(scene, Scene):
            raise ConfigError("a visible goal needs a platform, and this world has none now")
        return scene
    scene_at = _extra(env, "scene_at")
    if scene_at is None:
        raise ConfigError(
            "a visible goal is the view from the goal, and this environment has no "
            "scene_at to show it: use a hidden goal (its reward is the goal signal)"
        )
    if goal_pose is None:
        if platform is None:
            raise ConfigError("a visible goal needs a goal pose or a platform")
        if goal_heading is None:
            raise ConfigError(
                "this environment does not say what its goal looks like (no goal_scene): "
                "give run_trial a goal_pose or a goal_heading"
            )
        goal_pose = (platform[0], platform[1], goal_heading)
    # What the robot would see standing there now: no noise, but the faults active now.
    scene = scene_at(goal_pose, noise=False, faults=True)
    assert isinstance(scene, Scene)
    return scene


def _decision(agent: Agent) -> str:
    # How the agent chose its last action, where it says (the SBL agent does): for the trace.
    decision = getattr(agent, "decision", "")
    return decision if isinstance(decision, str) and decision.isidentifier() else ""


def _on_goal(reward: float, info: Mapping[str, Any]) -> bool:
    # The goal signal: any reward (MiniGrid pays less than 1 for a slow arrival).
    return reward > 0 or bool(info.get("on_platform", False))


class _Trial:
    """One trial under way: the one routine that takes a step, in the trial and in the dwell."""

    def __init__(
        self,
        env: TrialEnv,
        agent: Agent,
        platform: tuple[float, float] | None,
        record: TrialRecorder,
        on_step: Callable[[StepRecord], None] | None,
    ) -> None:
        self.env, self.agent, self.record, self.on_step = env, agent, record, on_step
        names = _extra(env, "action_names")
        if names is None:
            raise ConfigError(
                "the environment has no action_names: wrap it in sbl.adapters.SceneAdapter"
            )
        self.names = list(names)
        self.index_of = {name: i for i, name in enumerate(self.names)}
        # Privileged extras (the platform) go only to the agents that ask for them.
        wanted = agent.privileged_info if isinstance(agent, PrivilegedAgent) else frozenset()
        self.extras: dict[str, Any] = {"platform": platform} if "platform" in wanted else {}
        # Whether the agent learns rules is asked once a trial (a runtime check is not free).
        self.learner = agent.learner if isinstance(agent, LearningAgent) else None
        self.steps = 0
        self.ended = False  # the episode is over (terminated or truncated): no step after it

    def info(self, raw: Mapping[str, Any]) -> dict[str, Any]:
        return {**raw, **self.extras} if self.extras else dict(raw)

    def take(
        self, scene: Scene, on_goal: bool, action: str, *, dwelling: bool
    ) -> tuple[Scene, dict[str, Any], bool]:
        """Carry out ``action``, tell the agent, record it; the scene, info, signal after."""
        assert not self.ended, "a step after the episode ended"
        if action not in self.index_of:
            raise ConfigError(
                f"agent {self.agent.name!r} chose unknown action {action!r} ({self.names})"
            )
        _, raw_reward, terminated, truncated, raw_info = self.env.step(self.index_of[action])
        reward = float(raw_reward)
        info = self.info(raw_info)
        after = _scene(info, "a step")
        self.agent.observe(scene, action, after, reward, info)
        self.record.entry(LogEntry(scene, action, on_goal))
        self.steps += 1
        counts = _learner_counts(self.learner)
        if not dwelling:  # the dwell is neither counted nor traced
            if counts[0] is not None:
                self.record.counts(counts[0], counts[1] or 0, counts[2] or 0)
            pose = _pose(info)
            if pose is not None:
                self.record.pose(pose, _decision(self.agent))
        if self.on_step is not None:
            self.on_step(
                StepRecord(self.steps, scene, action, after, reward, info, *counts, dwelling)
            )
        self.ended = bool(terminated) or bool(truncated)
        return after, info, _on_goal(reward, info)


def run_trial(
    env: TrialEnv,
    agent: Agent,
    spec: TrialSpec | None = None,
    *,
    oracle: OracleFn | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    recorder: TrialRecorder | None = None,
    **fields: Any,
) -> TrialResult:
    """Run one trial of ``agent`` in ``env``.

    The trial is ``spec``, or a :class:`TrialSpec` of the keywords ``fields``
    (``run_trial(env, agent, max_actions=300, visible=True, seed=0)``). The environment is
    never stepped after it reports ``terminated`` or ``truncated``.

    Args:
        env: the environment (reset here, with the spec's ``seed`` and ``options``).
        agent: the decision maker.
        spec: the trial (see :class:`TrialSpec`).
        oracle: shortest-path oracle for :attr:`TrialResult.oracle_actions`.
        on_step: called after every step with its :class:`StepRecord`; dwell steps have
            ``dwelling`` set.
        recorder: where the log, the trace and the learner counts go as they are made (see
            :class:`TrialRecorder`); the result then leaves them empty. Default: kept in the
            result.
        **fields: the fields of a :class:`TrialSpec`, where ``spec`` is not given.

    Returns:
        The :class:`TrialResult`.

    Raises:
        ConfigError: a bad spec, an agent's unknown action, or a visible goal with neither pose
            nor platform.
    """
    if spec is None:
        try:
            spec = TrialSpec(**fields)
        except TypeError as exc:
            raise ConfigError(f"run_trial: {exc}") from None
    elif fields:
        raise ConfigError(f"run_trial: give a spec or its fields, not both ({sorted(fields)})")
    disk = _extra(env, "platform")
    dwells = (
        spec.dwell > 0
        and isinstance(agent, DwellingAgent)
        and (not spec.visible or getattr(agent, "dwells_on_shown_goal", False) is True)
        and _extra(env, "supports_dwell") is True
    )
    options = None if spec.options is None else dict(spec.options)
    if dwells:
        options = {**(options or {}), "dwell": spec.dwell}
    _, raw_info = env.reset(seed=spec.seed, options=options)
    disk = _extra(env, "platform")
    platform = None if disk is None else (float(disk[0]), float(disk[1]))
    memory = MemoryRecorder()  # stays empty where the caller records
    record: TrialRecorder = memory if recorder is None else recorder
    trial = _Trial(env, agent, platform, record, on_step)
    info = trial.info(raw_info)
    scene = _scene(info, "reset")
    start = _pose(info)
    goal = _goal_scene(env, platform, spec.goal_pose, spec.goal_heading) if spec.visible else None
    oracle_actions = None
    if oracle is not None and platform is not None and start is not None:
        oracle_actions = oracle(start, platform)

    agent.begin_trial(scene, info, goal)
    if start is not None:
        record.pose(start)
    on_goal = _on_goal(0.0, info)
    reached = on_goal
    while not reached and trial.steps < spec.max_actions and not trial.ended:
        scene, info, on_goal = trial.take(scene, on_goal, agent.act(scene, info), dwelling=False)
        reached = on_goal
    actions = trial.steps
    if reached and dwells:
        assert isinstance(agent, DwellingAgent)
        # Dwell (the Morris protocol): the robot stays on the platform for a while, looking
        # around, so that it can remember the place by as many views as it can.
        while on_goal and not trial.ended and trial.steps - actions < spec.dwell:
            action = agent.dwell(scene, info)
            scene, info, on_goal = trial.take(scene, on_goal, action, dwelling=True)
    record.entry(LogEntry(scene, None, on_goal))
    agent.end_trial(reached)
    return TrialResult(
        reached=reached,
        actions=actions,
        oracle_actions=oracle_actions,
        platform=platform,
        poses=tuple(memory.poses),
        log=tuple(memory.log),
        dwelt=trial.steps - actions,
        rules=tuple(memory.rules),
        rejected=tuple(memory.rejected),
        surprises=tuple(memory.surprises),
        start_pose=start,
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
    goal_heading: float | None = None,
    oracle: OracleFn | None = None,
    dwell: int = 0,
    on_step: Callable[[StepRecord], None] | None = None,
    recorder: TrialRecorder | None = None,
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
        goal_heading: heading of the visible goal pose, instead of the world's goal.
        oracle: shortest-path oracle for :attr:`TrialResult.oracle_actions`.
        dwell: actions on the platform after a hidden goal is reached (see :func:`run_trial`).
        on_step: called after every step of every trial (see :func:`run_trial`).
        recorder: where every trial's log, trace and counts go (see :func:`run_trial`).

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
        spec = TrialSpec(
            max_actions=max_actions,
            visible=visible,
            goal_heading=goal_heading,
            options=None if schedule is None else schedule[k],
            seed=seed if k == 0 else None,
            dwell=dwell,
        )
        results.append(
            run_trial(env, agent, spec, oracle=oracle, on_step=on_step, recorder=recorder)
        )
    return results
