"""The main job: an SBL agent learning from scratch in the arena and reaching a goal.

:func:`run_session` is what ``sbl run`` does, as a library function: build the world and the agent
from a seed, run the trials, and write the rules, the log, the trace and the learning curves.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sbl.agent import ARENA_AGENT, AgentConfig, SblAgent
from sbl.arena import ArenaConfig, ArenaEnv, parse_faults
from sbl.arena.starts import start_pose
from sbl.errors import ConfigError
from sbl.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from sbl.runlog import LogEntry, write_log
from sbl.runner import StepRecord, TrialResult, arena_oracle, run_trial

__all__ = ["GoalKind", "SessionResult", "goal_heading", "run_session", "summary"]

GoalKind = Literal["visible", "hidden"]

DWELL = 12
"""Actions the robot stays on a hidden platform once found, looking around (not counted)."""


@dataclass(frozen=True)
class SessionResult:
    """What one run produced: the trials, the agent as it ended, and the files written."""

    seed: int
    goal: GoalKind
    trials: tuple[TrialResult, ...]
    agent: SblAgent

    @property
    def rules_over_time(self) -> tuple[int, ...]:
        """Active rules after each action, all trials in a row."""
        return tuple(n for trial in self.trials for n in trial.rules)

    @property
    def surprises_over_time(self) -> tuple[int, ...]:
        """Surprises so far after each action, all trials in a row."""
        return tuple(n for trial in self.trials for n in trial.surprises)


def goal_heading(config: ArenaConfig) -> float:
    """The heading of the visible goal pose: from the platform towards the nearest corner.

    Two walls meet in that view, so where their boundary and sizes fall tells the pose apart;
    a view of one wall filling the image would look the same all along that wall.
    """
    if config.platform is None:
        raise ConfigError("a goal needs a platform: set [platform] in the arena config")
    px, py, size = config.platform.x, config.platform.y, config.arena.size
    corner_x = size if px >= size / 2 else 0.0
    corner_y = size if py >= size / 2 else 0.0
    return math.atan2(corner_y - py, corner_x - px) % (2 * math.pi)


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
        hidden_rng = np.random.default_rng([seed, 11])
        return [{"start": start_pose(config, hidden_rng, platform)} for _ in range(trials)]
    rng = np.random.default_rng([seed, 7])
    margin = config.robot.radius * 2
    high = config.arena.size - margin
    schedule: list[dict[str, Any] | None] = [None]
    for _ in range(trials - 1):
        x, y = (float(v) for v in rng.uniform(margin, high, size=2))
        schedule.append({"start": (x, y, float(rng.uniform(0, 2 * math.pi)))})
    return schedule


def run_session(
    *,
    config: ArenaConfig | None = None,
    seed: int = 0,
    goal: GoalKind = "visible",
    faults: str = "",
    max_actions: int = 300,
    trials: int = 3,
    agent_config: AgentConfig | None = None,
    model_in: Path | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    agent: SblAgent | None = None,
    dwell: int = DWELL,
) -> SessionResult:
    """Learn (from scratch, or from ``model_in``) and reach the goal ``trials`` times.

    ``agent``, where given, is used as it is instead of a new one (``agent_config`` and
    ``model_in`` are then ignored). After a hidden goal is found the robot dwells there
    for that many actions, not counted in the trial (see :func:`sbl.runner.run_trial`).

    Raises:
        ConfigError: bad counts, faults or config.
        ModelError: ``model_in`` cannot be read.
    """
    if trials < 1:
        raise ConfigError(f"--trials must be at least 1, got {trials}")
    if max_actions < 1:
        raise ConfigError(f"--max-actions must be at least 1, got {max_actions}")
    config = config or ArenaConfig()
    if config.platform is None:
        raise ConfigError("a run needs a platform (the goal): set [platform] in the arena config")
    env = ArenaEnv(config, faults=parse_faults(faults))
    if agent is not None:
        pass  # the caller's agent (benchmarks plug in one with a perfect model)
    elif model_in is not None:
        agent = SblAgent.load_or_adopt(model_in, env.action_names, seed=seed)
    else:
        agent = SblAgent(env.action_names, seed=seed, config=agent_config or ARENA_AGENT)
    oracle = arena_oracle(config)
    heading = goal_heading(config)
    results: list[TrialResult] = []
    for k, options in enumerate(_start_schedule(config, trials, seed, goal)):
        results.append(
            run_trial(
                env,
                agent,
                max_actions=max_actions,
                visible=goal == "visible",
                goal_heading=heading,
                options=options,
                seed=seed if k == 0 else None,
                oracle=oracle,
                on_step=on_step,
                dwell=dwell,
            )
        )
    return SessionResult(seed, goal, tuple(results), agent)


def summary(result: SessionResult) -> dict[str, Any]:
    """The ``--json`` object of ``sbl run`` (a contract: extend, never reshape)."""
    rules = result.rules_over_time
    learner = result.agent.learner
    return {
        "seed": result.seed,
        "trials": [
            {
                "reached": t.reached,
                "actions": t.actions,
                "oracle_actions": t.oracle_actions,
                "dwelt": t.dwelt,
            }
            for t in result.trials
        ],
        "rules": len(learner.rules),
        "rules_max": max(rules, default=len(learner.rules)),
        "rules_avg": round(float(np.mean(rules)), 2) if rules else float(len(learner.rules)),
        "surprises": learner.surprise_count,
        "rejected": learner.rejected_count,
    }


def write_outputs(
    result: SessionResult, out: Path, config: ArenaConfig | None, model_out: Path | None
) -> dict[str, Path]:
    """Write rules, log, trace and learning curves into ``out``; return what was written.

    The trace needs the arena (``config``) and the poses it reports; another environment's run
    (``config`` None) has none.
    """
    out.mkdir(parents=True, exist_ok=True)
    learner = result.agent.learner
    files: dict[str, Path] = {}
    text = "\n".join(
        f"{rule.id:>5}  {rule.text()}  [{rule.successes} ok, {rule.failures} failed]"
        for rule in learner.rules
    )
    files["rules"] = atomic_write_text(out / "rules.txt", text + "\n")
    files["model"] = atomic_write_json(out / "model.json", learner.to_json(), indent=None)
    entries: list[LogEntry] = [
        LogEntry(e.scene, e.action, e.goal) for t in result.trials for e in t.log
    ]
    files["log"] = write_log(out / "log.jsonl", entries)
    files["summary"] = atomic_write_json(out / "summary.json", summary(result))
    if config is not None and all(t.poses for t in result.trials):
        files["trace"] = _plot_traces(result, config, out / "trace.png")
    files["learning"] = _plot_learning(result, out / "learning.png")
    if model_out is not None:
        files["agent"] = result.agent.save(model_out)
    return files


def _png(figure: Any, path: Path) -> Path:
    import io

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    return atomic_write_bytes(path, buffer.getvalue())


def _plot_traces(result: SessionResult, config: ArenaConfig, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sbl.arena.topdown import draw_arena

    figure, ax = plt.subplots(figsize=(5, 5))
    traces = [[(p[0], p[1]) for p in t.poses] for t in result.trials]
    labels = [
        f"trial {k + 1}: {t.actions} actions{'' if t.reached else ' (not reached)'}"
        for k, t in enumerate(result.trials)
    ]
    radius = config.platform_radius
    platforms = sorted({(*t.platform, radius) for t in result.trials if t.platform is not None})
    draw_arena(ax, config, traces=traces, platforms=platforms, labels=labels)
    ax.set_title(f"sbl run: {result.goal} goal, seed {result.seed}")
    try:
        return _png(figure, path)
    finally:
        plt.close(figure)


def _plot_learning(result: SessionResult, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(7, 3.5))
    steps = np.arange(1, len(result.rules_over_time) + 1)
    ax.plot(steps, result.rules_over_time, label="active rules")
    ax.plot(steps, result.surprises_over_time, label="surprises (total)")
    ends = np.cumsum([t.actions for t in result.trials])[:-1]
    for end in ends:
        ax.axvline(end, color="grey", linewidth=0.8, linestyle=":")
    ax.set_xlabel("action")
    ax.set_ylabel("count")
    ax.legend(loc="upper left")
    ax.set_title("rules and surprises over time (dotted: trial boundaries)")
    try:
        return _png(figure, path)
    finally:
        plt.close(figure)


def run_env_session(
    env: Any,
    *,
    seed: int = 0,
    max_actions: int = 300,
    trials: int = 3,
    model_in: Path | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
) -> SessionResult:
    """``sbl run --env``: learn in any environment with scenes and reach its goal ``trials`` times.

    ``env`` is an environment whose ``info`` carries scenes and whose actions have names (an
    image environment in :class:`sbl.adapters.SceneAdapter`). Its reward is the goal signal, so
    the goal is hidden: the agent learns what the goal looks like from where the reward comes.
    The environment is seeded once, on the first trial; each trial is one episode.

    Raises:
        ConfigError: bad counts.
        ModelError: ``model_in`` cannot be read.
    """
    if trials < 1:
        raise ConfigError(f"--trials must be at least 1, got {trials}")
    if max_actions < 1:
        raise ConfigError(f"--max-actions must be at least 1, got {max_actions}")
    names = env.get_wrapper_attr("action_names")
    if model_in is not None:
        agent = SblAgent.load_or_adopt(model_in, names, seed=seed)
    else:
        agent = SblAgent(names, seed=seed)
    results = [
        run_trial(
            env,
            agent,
            max_actions=max_actions,
            seed=seed if k == 0 else None,
            on_step=on_step,
        )
        for k in range(trials)
    ]
    return SessionResult(seed, "hidden", tuple(results), agent)
