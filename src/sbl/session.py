"""The main job: an SBL agent learning from scratch in the arena and reaching a goal.

:func:`run_session` is what ``sbl run`` does, as a library function: build the world and the agent
from a seed and run the trials; :func:`write_outputs` writes the rules, the model, the log, the
trace and the learning curves. ``sbl run`` streams the log and the trace into the output folder
while the trials run (``recorder=`` a :class:`sbl.runfiles.RunFolder`), so memory stays bounded.
"""

from __future__ import annotations

import bisect
import contextlib
import contextvars
import io
import itertools
import math
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np

from sbl import seeds
from sbl.agent import AgentConfig, SblAgent, build_agent, with_overrides
from sbl.agent.build import preset
from sbl.arena import ArenaConfig, ArenaEnv, parse_faults
from sbl.arena.goal_view import goal_heading, goal_pose
from sbl.arena.motion import Pose
from sbl.arena.oracle import arena_oracle
from sbl.arena.starts import start_pose
from sbl.errors import ConfigError
from sbl.io import Staging
from sbl.learner import rules_text
from sbl.runfiles import RunFolder
from sbl.runner import StepRecord, TrialRecorder, TrialResult, run_trials

__all__ = [
    "DWELL",
    "GoalKind",
    "SessionResult",
    "check_counts",
    "draw_learning",
    "goal_heading",
    "run_env_session",
    "run_session",
    "summary",
    "write_outputs",
]

GoalKind = Literal["visible", "hidden"]

DWELL = 15
"""Actions on a found goal (hidden, or shown for an agent that asks to dwell there), not counted:
a full turn of 12 turns and 3 more, since finding the period needs pairs of views a full turn
apart, which 13 views cannot show more than once."""
"""Actions the robot stays on a hidden platform once found, looking around (not counted)."""


@dataclass(frozen=True)
class SessionResult:
    """What one run produced: the trials, the agent as it ended, and the files written."""

    seed: int
    goal: GoalKind
    trials: tuple[TrialResult, ...]
    agent: SblAgent
    folder: RunFolder | None = None
    """Where the log, trace and counts were streamed, if they were (the trials then lack them)."""
    goal_poses: tuple[Pose | None, ...] = ()
    """Per trial, the pose ``(x, y, heading)`` the visible goal is seen from, None for a trial
    without one; empty for a hidden goal and for another environment."""

    @property
    def rules_over_time(self) -> Sequence[int]:
        """Active rules after each action, all trials in a row."""
        if self.folder is not None:
            return self.folder.rules
        return tuple(n for trial in self.trials for n in trial.rules)

    @property
    def surprises_over_time(self) -> Sequence[int]:
        """Surprises so far after each action, all trials in a row."""
        if self.folder is not None:
            return self.folder.surprises
        return tuple(n for trial in self.trials for n in trial.surprises)


MAX_TRIALS = 100_000
"""Most trials one run takes (each needs its start drawn up front)."""

MAX_ACTIONS = 10_000_000
"""Most actions a trial may be capped at."""

MAX_SEED = 2**63 - 1
"""Largest seed (seeds are 0 to 2**63 - 1)."""


def check_counts(seed: int, trials: int, max_actions: int) -> None:
    """Refuse a seed, trial count or action cap out of range, naming ``sbl run``'s option.

    Raises:
        ConfigError: one line, the option and the allowed range.
    """
    if not 0 <= seed <= MAX_SEED:
        raise ConfigError(f"--seed must be between 0 and 2**63 - 1, got {seed}")
    for option, value, most in (
        ("--trials", trials, MAX_TRIALS),
        ("--max-actions", max_actions, MAX_ACTIONS),
    ):
        if value < 1:
            raise ConfigError(f"{option} must be at least 1, got {value}")
        if value > most:
            raise ConfigError(f"{option} must be at most {most:,}, got {value:,}")


def _start_schedule(
    config: ArenaConfig, trials: int, seed: int, goal: GoalKind
) -> list[dict[str, Any] | None]:
    # The first visible-goal trial starts where the config says; later ones start anywhere
    # (seeded), so that "later trials approach the limit" is not one memorised path. Every
    # hidden-goal trial starts at a seeded pose that does not face the platform (within ±30°):
    # the default start does, and driving straight ahead would find the goal.
    if goal == "hidden":
        assert config.platform is not None
        platform = [(config.platform.x, config.platform.y)]
        hidden_rng = np.random.default_rng(seeds.sequence(seed, "hidden starts"))
        return [{"start": start_pose(config, hidden_rng, platform)} for _ in range(trials)]
    rng = np.random.default_rng(seeds.sequence(seed, "visible starts"))
    # Anywhere off the platform: a start on it is a free win with no path to measure.
    goal_at = [(config.platform.x, config.platform.y)] if config.platform is not None else []
    later: list[dict[str, Any] | None] = [
        {"start": _off_the_goal(config, rng, goal_at)} for _ in range(trials - 1)
    ]
    return [None, *later]


def _off_the_goal(
    config: ArenaConfig, rng: np.random.Generator, goal_at: list[tuple[float, float]]
) -> tuple[float, float, float]:
    # A pose a platform's width off it; an arena too small for one has only poses on it.
    try:
        return start_pose(
            config, rng, goal_at, min_angle_deg=0.0, min_distance=2 * config.platform_radius
        )
    except ConfigError:
        return start_pose(config, rng, ())


def run_session(
    *,
    config: ArenaConfig | None = None,
    seed: int = 0,
    goal: GoalKind = "visible",
    faults: str = "",
    max_actions: int = 300,
    trials: int = 3,
    agent_config: AgentConfig | None = None,
    agent_overrides: Mapping[str, Any] | None = None,
    model_in: Path | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    agent: SblAgent | None = None,
    dwell: int = DWELL,
    folder: RunFolder | str | os.PathLike[str] | None = None,
) -> SessionResult:
    """Learn (from scratch, or from ``model_in``) and reach the goal ``trials`` times.

    A new agent (and one adopted from an ``sbl learn`` model) is built from ``agent_config``
    (default: the ``arena`` preset) with ``agent_overrides`` (:func:`sbl.agent.with_overrides`:
    ``{"planner.kind": "regression"}``); ``agent``, where given, is used as it is instead
    (benchmarks plug in one with a perfect model). After a hidden goal is found the robot dwells
    there for ``dwell`` actions (default :data:`DWELL`; on a shown goal, for an agent that asks to
    dwell there), not counted in the trial (see :class:`sbl.runner.TrialSpec`).
    ``folder``, where given, receives the log, trace and counts as they are made (a path is
    opened as a :class:`~sbl.runfiles.RunFolder` once every input has been checked).

    Raises:
        ConfigError: bad counts, faults, config or settings; settings for a saved agent (it
            keeps its own).
        ModelError: ``model_in`` cannot be read.
    """
    check_counts(seed, trials, max_actions)
    config = config or ArenaConfig()
    if config.platform is None:
        raise ConfigError("a run needs a platform (the goal): set [platform] in the arena config")
    env = ArenaEnv(config, faults=parse_faults(faults))
    if agent is None:
        agent = _agent(
            env.action_names, seed, agent_config or preset("arena"), agent_overrides, model_in
        )
    schedule = _start_schedule(config, trials, seed, goal)
    with _recording(folder) as recorder:
        results = run_trials(
            env,
            agent,
            trials=trials,
            max_actions=max_actions,
            seed=seed,
            schedule=schedule,
            visible=goal == "visible",
            oracle=arena_oracle(config),
            dwell=DWELL if dwell is None else dwell,
            on_step=on_step,
            recorder=recorder,
        )
    # The world's own goal view (ArenaEnv.goal_scene): from each trial's platform.
    goals = tuple(
        None if t.platform is None else goal_pose(config, t.platform)
        for t in results
        if goal == "visible"
    )
    return SessionResult(seed, goal, tuple(results), agent, recorder, goals)


def _agent(
    actions: Sequence[str],
    seed: int,
    config: AgentConfig,
    overrides: Mapping[str, Any] | None,
    model_in: Path | None,
) -> SblAgent:
    # A new agent, or one read from model_in: an adopted model gets the settings a new agent
    # would; a saved agent keeps its own, so settings for it are refused, not ignored.
    settings = with_overrides(config, overrides or {})
    if model_in is None:
        return build_agent(actions, seed=seed, preset=settings)
    agent = SblAgent.load_or_adopt(model_in, actions, seed=seed, config=settings)
    if overrides and agent.config != settings:
        names = ", ".join(sorted(overrides))
        raise ConfigError(
            f"{model_in} is a saved agent with settings of its own; {names} cannot change "
            "them (they apply to a new agent or to a model from sbl learn)"
        )
    return agent


@contextlib.contextmanager
def _recording(folder: RunFolder | str | os.PathLike[str] | None) -> Iterator[RunFolder | None]:
    # The folder the trials stream into (a path is opened once every input has been checked).
    # A run that fails closes it, marked INCOMPLETE with the log so far on disk; a close that
    # fails as well (a full disk) must not hide the error that stopped the run.
    recorder = folder if folder is None or isinstance(folder, RunFolder) else RunFolder(folder)
    try:
        yield recorder
    except BaseException:
        if recorder is not None:
            with contextlib.suppress(OSError):
                recorder.close()
        raise


def summary(result: SessionResult) -> dict[str, Any]:
    """The ``--json`` object of ``sbl run`` (a contract: extend, never reshape).

    ``capped`` (rules refused at the learner's ``max_rules``) is there only when the cap bit.
    Each trial's ``platform`` (``[x, y]``, metres) and ``goal_pose`` (``[x, y, heading_deg]``:
    where the visible goal is seen from and which way it faces) are null where there is none
    (another environment; a hidden goal has no goal pose): ``trace.png`` marks both from here.
    """
    rules = result.rules_over_time
    learner = result.agent.learner
    goals = result.goal_poses or (None,) * len(result.trials)
    obj: dict[str, Any] = {
        "seed": result.seed,
        "trials": [
            {
                "reached": t.reached,
                "actions": t.actions,
                "oracle_actions": t.oracle_actions,
                "spl": None if t.spl is None else round(t.spl, 4),
                "dwelt": t.dwelt,
                "platform": None if t.platform is None else [float(v) for v in t.platform],
                "goal_pose": None if pose is None else _pose_deg(pose),
            }
            for t, pose in zip(result.trials, goals, strict=True)
        ],
        "rules": len(learner.rules),
        # The dwell after the last arrival learns too (it is not in the counts a step).
        "rules_max": max(max(rules, default=0), len(learner.rules)),
        "rules_avg": round(float(np.mean(rules)), 2) if rules else float(len(learner.rules)),
        "surprises": learner.surprise_count,
        "rejected": learner.rejected_count,
    }
    if learner.capped_count:
        obj["capped"] = learner.capped_count
    return obj


def _pose_deg(pose: Sequence[float]) -> list[float]:
    # (x, y, heading in radians) -> [x, y, heading in degrees], as summary.json holds a pose.
    return [float(pose[0]), float(pose[1]), round(math.degrees(pose[2]) % 360.0, 6)]


def write_outputs(
    result: SessionResult,
    out: Path | RunFolder,
    config: ArenaConfig | None,
    model_out: Path | None,
) -> dict[str, Path]:
    """Write rules, model, log, trace and learning curves into ``out``; return what was written.

    ``out`` is a folder, or the :class:`~sbl.runfiles.RunFolder` the run streamed into (its
    log and trace are then written already). All or nothing: every file (``model_out`` too) is
    staged under a temporary name and renamed into place only once the last is written, so a run
    that fails (a full disk) leaves every file of the previous run byte for byte; the folder is
    marked ``INCOMPLETE`` until then. The trace picture needs the arena (``config``) and the
    poses it reports; another environment's run (``config`` None) has none.
    """
    folder = out if isinstance(out, RunFolder) else _replayed(result, out)
    try:
        files = _write_files(result, folder, config, model_out)
        folder.complete(trace="trace_csv" in files)
    except BaseException:
        with contextlib.suppress(OSError):  # the error that stopped the writing is the one to see
            folder.close()
        raise
    return files


def _replayed(result: SessionResult, out: Path) -> RunFolder:
    # A run kept in memory is written through the same folder a streamed run fills.
    folder = RunFolder(out)
    recorder: TrialRecorder = folder
    try:
        for trial in result.trials:
            for pose in trial.poses:
                recorder.pose(pose)
            for entry in trial.log:
                recorder.entry(entry)
            for counts in zip(trial.rules, trial.rejected, trial.surprises, strict=True):
                recorder.counts(*counts)
    except BaseException:
        with contextlib.suppress(OSError):
            folder.close()
        raise
    return folder


def _write_files(
    result: SessionResult, folder: RunFolder, config: ArenaConfig | None, model_out: Path | None
) -> dict[str, Path]:
    # Every file is staged; RunFolder.complete renames them all into place after the last.
    out = folder.path
    stage = folder.stage
    _STAGE.set(stage)  # where _png puts the pictures
    learner = result.agent.learner
    files: dict[str, Path] = {}
    text = rules_text(learner.rules).removesuffix("\n")  # the key to the notation, then the rules
    files["rules"] = stage.write_text(out / "rules.txt", text + "\n")
    # One rule a line, as `sbl learn --model-out` writes it, so an error in it names its line.
    files["model"] = stage.write_text(out / "model.json", learner.dumps())
    folder.end_streams()  # the log and the trace are complete
    files["log"] = folder.log_path
    # The summary is written last (it says the run is whole), but listed where it always was.
    files["summary"] = out / "summary.json"
    obj = summary(result)
    traced = config is not None and all(t.start_pose is not None for t in result.trials)
    if traced:
        assert config is not None
        files["trace"] = _plot_traces(obj, result.goal, folder, config, out / "trace.png")
    files["learning"] = _plot_learning(result, out / "learning.png")
    files["learning_csv"] = out / LEARNING_CSV
    if model_out is not None:
        files["agent"] = stage.write_json(model_out, result.agent.to_json(), indent=None)
    if traced:
        files["trace_csv"] = folder.trace_path  # put in place by RunFolder.complete
    stage.write_json(files["summary"], obj)
    return files


_STAGE: contextvars.ContextVar[Staging] = contextvars.ContextVar("_STAGE")


def _png(figure: Any, path: Path) -> Path:
    # Staged with the run's other outputs (_write_files sets where).
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    return _STAGE.get().write_bytes(path, buffer.getvalue())


def _plot_traces(
    obj: Mapping[str, Any],
    goal: str,
    folder: RunFolder,
    config: ArenaConfig,
    path: Path,
) -> Path:
    """Draw ``trace.png`` from what the run folder holds: ``trace.csv`` and ``summary.json``.

    ``obj`` is the summary (:func:`summary`): each trial's actions, platform and goal pose;
    the paths, the homing steps and the dwells' poses are ``trace.csv``'s.
    """
    from matplotlib.figure import Figure

    from sbl.arena.topdown import draw_arena

    figure = Figure(figsize=(5, 5.4))
    ax = figure.subplots()
    trials = obj["trials"]
    labels = [
        f"trial {k + 1}: {t['actions']} actions{'' if t['reached'] else ' (not reached)'}"
        for k, t in enumerate(trials)
    ]
    radius = config.platform_radius
    platforms = sorted(
        {
            (float(t["platform"][0]), float(t["platform"][1]), radius)
            for t in trials
            if t["platform"]
        }
    )
    goals = sorted(
        {(x, y, math.radians(h)) for x, y, h in (t["goal_pose"] for t in trials if t["goal_pose"])}
    )
    # A dwell on the goal takes the panorama there, its first view the arrival heading.
    ends = folder.last_poses()
    panoramas = [pose for pose, t in zip(ends, trials, strict=False) if t["dwelt"] > 0]
    draw_arena(
        ax,
        config,
        traces=folder.traces(),
        platforms=platforms,
        labels=labels,
        homing=folder.steps_by("homing"),
        panoramas=panoramas,
        goals=goals,
    )
    ax.set_title(f"sbl run: {goal} goal, seed {obj['seed']}")
    return _png(figure, path)


def _thinned(values: Sequence[int], steps: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    # A curve of a million actions looks the same drawn from 20,000 of them (sliced first: a
    # long run's column is never copied whole).
    every = max(1, math.ceil(len(values) / 20_000))
    return np.asarray(steps[::every], dtype=np.int64), np.asarray(values[::every])


def _plot_learning(result: SessionResult, path: Path) -> Path:
    """Write ``learning.csv`` and draw ``learning.png`` from its data (:func:`draw_learning`)."""
    from matplotlib.figure import Figure

    table = _learning_table(result)
    _write_learning_csv(table, path.with_name(LEARNING_CSV))
    figure = Figure(figsize=(7, 3.5))
    draw_learning(figure.subplots(), table)
    return _png(figure, path)


def draw_learning(ax: Any, table: Mapping[str, Sequence[int]]) -> None:
    """Draw the learning plot on ``ax`` from ``learning.csv``'s columns (name -> values).

    The active rules and the surprises so far after each action; a dotted line where a trial
    ends (the next row is another trial's), and a green line, "goal signal", at each step
    whose ``goal`` is 1: the action with which the goal signal came.
    """
    steps, trials, goals = (table[k] for k in ("step", "trial", "goal"))
    ax.plot(*_thinned(table["rules"], steps), label="active rules")
    ax.plot(*_thinned(table["surprises"], steps), label="surprises (total)")
    # One pass over the columns, keeping only the trials' ends and the goal steps.
    ends: list[int] = []
    goal_steps: list[int] = []
    last: tuple[int, int] | None = None
    for step, trial, goal in zip(steps, trials, goals, strict=True):
        if last is not None and trial != last[1]:
            ends.append(last[0])
        if goal:
            goal_steps.append(step)
        last = (step, trial)
    for end in ends:
        ax.axvline(end, color="grey", linewidth=0.8, linestyle=":")
    if goal_steps:
        ax.vlines(
            np.asarray(goal_steps, dtype=np.int64),
            0.0,
            1.0,
            transform=ax.get_xaxis_transform(),
            colors="tab:green",
            linewidth=1.2,
            label="goal signal",
        )
    ax.set_xlabel("action")
    ax.set_ylabel("count")
    ax.legend(loc="upper left")
    ax.set_title("rules and surprises over time (dotted: trial boundaries)")


#: The data behind ``learning.png``, one row per counted action.
LEARNING_CSV = "learning.csv"
LEARNING_COLUMNS = ("step", "trial", "rules", "surprises", "rejected", "goal")


class _TrialColumn(Sequence[int]):
    """A column of ``learning.csv`` made from the trials' lengths, a value a row, never stored.

    The trial's number (``goal=False``), or 1 at a reached trial's last row (``goal=True``).
    """

    def __init__(self, lengths: Sequence[int], reached: Sequence[bool], *, goal: bool) -> None:
        self._ends = list(itertools.accumulate(lengths))
        self._reached = list(reached)
        self._goal = goal

    def __len__(self) -> int:
        return self._ends[-1] if self._ends else 0

    def _value(self, row: int, trial: int) -> int:
        if not self._goal:
            return trial + 1
        return int(self._reached[trial] and row == self._ends[trial] - 1)

    def __iter__(self) -> Iterator[int]:
        start = 0
        for trial, end in enumerate(self._ends):
            for row in range(start, end):
                yield self._value(row, trial)
            start = end

    @overload
    def __getitem__(self, index: int) -> int: ...

    @overload
    def __getitem__(self, index: slice) -> list[int]: ...

    def __getitem__(self, index: int | slice) -> int | list[int]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(len(self)))]
        row = index + len(self) if index < 0 else index
        if not 0 <= row < len(self):
            raise IndexError(index)
        return self._value(row, bisect.bisect_right(self._ends, row))


def _learning_table(result: SessionResult) -> dict[str, Sequence[int]]:
    """The columns of ``learning.csv`` (:data:`LEARNING_COLUMNS`): one value per counted action.

    Columns: step (from 1, over all trials), trial (from 1), the learner's counts after that
    action, and ``goal``: 1 where the goal signal came on with it (a trial's last action, when
    the trial reached its goal; a trial goes on only while the signal is off). Nothing a step is
    copied: the counts are the run's own arrays (4 bytes a value), the other columns are made
    from the trials' lengths as they are read.
    """
    rules = result.rules_over_time
    surprises = result.surprises_over_time
    rejected = (
        result.folder.rejected
        if result.folder is not None
        else tuple(n for trial in result.trials for n in trial.rejected)
    )
    lengths: list[int] = []
    left = len(rules)
    for trial in result.trials:  # each trial's counted actions, as far as the counts go
        lengths.append(min(trial.actions, left))
        left -= lengths[-1]
    rows = sum(lengths)
    reached = [trial.reached for trial in result.trials]
    return {
        "step": range(1, rows + 1),
        "trial": _TrialColumn(lengths, reached, goal=False),
        "rules": rules[:rows] if len(rules) != rows else rules,
        "surprises": surprises[:rows] if len(surprises) != rows else surprises,
        "rejected": rejected[:rows] if len(rejected) != rows else rejected,
        "goal": _TrialColumn(lengths, reached, goal=True),
    }


def _write_learning_csv(table: Mapping[str, Sequence[int]], path: Path) -> Path:
    """Write ``learning.csv``, the data of ``learning.png`` (:func:`_learning_table`)."""
    columns = [table[name] for name in LEARNING_COLUMNS]

    def lines() -> Iterator[str]:  # a line a step, written as made (no list of them all)
        yield ",".join(LEARNING_COLUMNS)
        for row in zip(*columns, strict=True):
            yield ",".join(str(v) for v in row)

    return _STAGE.get().write_lines(path, lines())  # staged with the rest


def run_env_session(
    env: Any,
    *,
    seed: int = 0,
    max_actions: int = 300,
    trials: int = 3,
    model_in: Path | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    folder: RunFolder | str | os.PathLike[str] | None = None,
    agent_overrides: Mapping[str, Any] | None = None,
) -> SessionResult:
    """``sbl run --env``: learn in any environment with scenes and reach its goal ``trials`` times.

    ``env`` is an environment whose ``info`` carries scenes and whose actions have names (an
    image environment in :class:`sbl.adapters.SceneAdapter`). Its reward is the goal signal, so
    the goal is hidden: the agent learns what the goal looks like from where the reward comes.
    The environment is seeded once, on the first trial; each trial is one episode. The agent
    is the ``general`` preset with ``agent_overrides`` (see :func:`run_session`).

    Raises:
        ConfigError: bad counts.
        ModelError: ``model_in`` cannot be read.
    """
    check_counts(seed, trials, max_actions)
    names = env.get_wrapper_attr("action_names")
    agent = _agent(names, seed, preset("general"), agent_overrides, model_in)
    with _recording(folder) as recorder:
        results = run_trials(
            env,
            agent,
            trials=trials,
            max_actions=max_actions,
            seed=seed,
            on_step=on_step,
            recorder=recorder,
        )
    return SessionResult(seed, "hidden", tuple(results), agent, recorder)
