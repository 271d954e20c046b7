"""``sbl run``: learn from scratch in the arena and reach a goal (the main job).

With ``--env ENV_ID`` the world is any installed Gymnasium environment with image observations,
seen through :class:`sbl.adapters.SceneAdapter`; its reward is the goal signal.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
from tqdm import tqdm

from sbl.agent import PLANNERS
from sbl.arena import ArenaConfig
from sbl.errors import ConfigError
from sbl.folderlock import LOCK_NAME
from sbl.io import shown
from sbl.runfiles import (
    check_output_file,
    check_output_folder,
    check_outputs_apart,
    run_outputs,
    same_file,
)
from sbl.runner import StepRecord
from sbl.session import (
    DWELL,
    SessionResult,
    check_counts,
    run_env_session,
    run_session,
    summary,
    write_outputs,
)


@click.command()
@click.option(
    "--config",
    "config_path",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Arena config (TOML or JSON); defaults to the built-in arena.",
)
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Seed of world and agent.",
)
@click.option(
    "--goal",
    type=click.Choice(["visible", "hidden"]),
    default=None,
    help="visible (the arena's default): the agent is shown the goal scene; hidden: the "
    "water-maze platform, found by its signal (always so with --env).",
)
@click.option(
    "--faults",
    default="",
    help="Faults and the step each starts, e.g. random-sensors=2,rotate-camera=90@150.",
)
@click.option(
    "--max-actions",
    type=int,
    default=300,
    show_default=True,
    help="Cap per trial.",
)
@click.option(
    "--trials",
    type=int,
    default=3,
    show_default=True,
    help="Trials in a row.",
)
@click.option(
    "--model-in",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Start from a saved agent state (or an `sbl learn` model) instead of from scratch.",
)
@click.option(
    "--model-out",
    "model_out_text",
    type=click.Path(),
    help="Save the agent's whole state (model, goal scenes, counters) here.",
)
@click.option(
    "--out",
    "out_text",
    type=click.Path(),
    default="sbl-out/run",
    show_default=True,
    help="Folder for rules, log, trace and plots; holds a file INCOMPLETE until it is whole.",
)
@click.option(
    "--planner",
    metavar="[" + "|".join(sorted(PLANNERS)) + "|module:Class]",
    default=None,
    help="The agent's planner (sbl.agent.PLANNERS) [default: the preset's, search]: search, "
    "best-first over the scenes the rules predict; regression, the paper's goal regression "
    "over abstracted rules; or module:Class, a planner of your own (imported and registered "
    "under that name; also for --set explorer.kind, goal.visible, goal.hidden).",
)
@click.option(
    "--set",
    "set_texts",
    multiple=True,
    metavar="KEY=VALUE",
    help="An agent setting by its dotted key, the value in TOML (a bare word is a string), e.g. "
    "goal.shown-panorama.patience=2 or planner.kind=regression; may be repeated, applied after "
    "--agent-config and --planner. For a new agent or an adopted model.",
)
@click.option(
    "--agent-config",
    "agent_config_path",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Agent settings (TOML or JSON, a table per section: [goal.panorama] lines = 4) over the "
    "preset (arena, or general with --env).",
)
@click.option(
    "--print-agent-config",
    is_flag=True,
    help="Print the agent's settings, every key with its meaning and value (TOML, commented: "
    "the preset with --agent-config, --planner and --set applied), and exit.",
)
@click.option(
    "--dwell",
    type=click.IntRange(min=0),
    default=None,
    help=f"Actions spent on a found platform looking around (a shown goal: where the agent's goal "
    f"source asks for it), not counted; at most --max-actions [default: {DWELL}].",
)
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="Standard output holds one JSON summary line, the other lines go to standard error.",
)
@click.option(
    "--env",
    "env_id",
    help="Any installed Gymnasium environment with image observations instead of the arena, "
    "e.g. MiniGrid-Empty-Random-6x6-v0 (PACKAGE:ID imports its package); reward > 0 is the goal.",
)
@click.option(
    "--palette",
    default=None,
    help="With --env: colour classes NAME=#rrggbb,...; default: found in the env's own images.",
)
@click.option(
    "--actions",
    "actions_text",
    default=None,
    help="With --env: the actions to use, by name or number, e.g. left,right,forward.",
)
@click.option(
    "--wrapper",
    "wrapper_names",
    multiple=True,
    help="With --env: a Gymnasium wrapper (module:Class) to apply first; may be repeated.",
)
def run(
    config_path: Path | None,
    seed: int,
    goal: str | None,
    faults: str,
    max_actions: int,
    trials: int,
    model_in: Path | None,
    model_out_text: str | None,
    out_text: str,
    planner: str | None,
    set_texts: tuple[str, ...],
    agent_config_path: Path | None,
    print_agent_config: bool,
    dwell: int | None,
    as_json: bool,
    env_id: str | None,
    palette: str | None,
    actions_text: str | None,
    wrapper_names: tuple[str, ...],
) -> None:
    """Learn a world model from surprises and use it to reach the goal, TRIALS times."""
    from sbl.agent import with_overrides
    from sbl.agent.build import preset
    from sbl.cli.agent_settings import agent_config_toml, agent_overrides

    preset_name = "arena" if env_id is None else "general"
    overrides = agent_overrides(
        preset(preset_name), file=agent_config_path, planner=planner, sets=set_texts
    )
    if print_agent_config:
        config_text = agent_config_toml(with_overrides(preset(preset_name), overrides), preset_name)
        click.echo(config_text, nl=False)
        return
    check_counts(seed, trials, max_actions)  # one line each, before any work
    # Every output is checked before any work starts: a bad path fails now, not after the run.
    check_output_folder(out_text, option="--out")
    model_out = (
        None if model_out_text is None else check_output_file(model_out_text, option="--model-out")
    )
    if model_out is not None:
        _check_not_an_output(model_out, out_text)
    # No input is an output: neither the agent's state nor a file of the run replaces them.
    inputs = [
        (what, path)
        for what, path in (
            ("the --config arena config", config_path),
            ("the --model-in state", model_in),
            ("the --agent-config agent config", agent_config_path),
        )
        if path is not None
    ]
    outputs = [
        (f"--out {shown(out_text)}:", path)
        for path in [*run_outputs(out_text), Path(out_text) / LOCK_NAME]  # the lock is written
    ]
    for output in [*([("--model-out", model_out)] if model_out is not None else []), *outputs]:
        check_outputs_apart([output], inputs)  # (the run's own files: _check_not_an_output)
    if dwell is not None and env_id is not None:
        raise ConfigError(
            "--dwell is the stay on a found platform in the arena; it does not go with --env "
            "(an --env episode ends at its reward)"
        )
    if dwell is not None and dwell > max_actions:
        # Dwell actions are outside the cap: bounded by it, a trial's log stays bounded too.
        raise ConfigError(f"--dwell must be at most --max-actions ({max_actions:,}), got {dwell:,}")
    config: ArenaConfig | None = None
    if env_id is None:
        for given, name in ((palette, "--palette"), (actions_text, "--actions")):
            if given is not None:
                raise ConfigError(
                    f"{name} is for --env; the arena's colours and actions are set by --config"
                )
        if wrapper_names:
            raise ConfigError("--wrapper is for --env")
        config = ArenaConfig.from_file(config_path) if config_path is not None else ArenaConfig()
    elif config_path is not None:
        raise ConfigError("--config sets up the arena; it does not go with --env")
    elif goal == "visible":
        raise ConfigError(
            "--env: the goal is the environment's reward, so it is hidden; a visible goal needs "
            "the arena's view from the goal"
        )
    with tqdm(
        total=trials * max_actions, desc="sbl run", unit="action", leave=False, disable=None
    ) as bar:

        def on_step(record: StepRecord) -> None:
            if not record.dwelling:
                bar.update(1)
            bar.set_postfix(rules=record.rules, surprises=record.surprises, refresh=False)

        result: SessionResult
        if env_id is not None:
            result = _run_env(
                env_id,
                palette,
                actions_text,
                wrapper_names,
                faults,
                seed,
                max_actions,
                trials,
                model_in,
                on_step,
                out_text,
                overrides,
            )
        else:
            result = run_session(
                config=config,
                seed=seed,
                goal="hidden" if goal == "hidden" else "visible",
                faults=faults,
                max_actions=max_actions,
                trials=trials,
                model_in=model_in,
                on_step=on_step,
                agent_overrides=overrides,
                dwell=DWELL if dwell is None else dwell,
                folder=out_text,
            )
    # The folder streamed the log and the trace; it is marked INCOMPLETE until this ends.
    assert result.folder is not None
    files = write_outputs(result, result.folder, config, model_out)
    obj = summary(result)
    for k, trial in enumerate(obj["trials"], start=1):
        status = "reached" if trial["reached"] else "NOT reached"
        shortest = trial["oracle_actions"]
        click.echo(
            f"trial {k}: goal {status} in {trial['actions']} actions"
            + ("" if shortest is None else f" (shortest possible: {shortest})"),
            err=as_json,  # with --json, standard output holds the JSON line only
        )
    click.echo(
        f"model: {obj['rules']} rules (max {obj['rules_max']}, avg {obj['rules_avg']}), "
        f"{obj['surprises']} surprises, {obj['rejected']} rejected",
        err=as_json,
    )
    for name, path in files.items():
        click.echo(f"{name:>9}: {shown(str(path))}", err=as_json)
    if as_json:
        click.echo(json.dumps(obj))


def _check_not_an_output(model_out: Path, out: str) -> None:
    # The agent's state and the run's own files cannot share a name: one would silently lose.
    for output in [*run_outputs(out), Path(out) / LOCK_NAME]:
        if same_file(output, model_out):
            raise ConfigError(
                f"--model-out {shown(str(model_out))}: is the run's own {output.name} in --out; "
                "save the agent elsewhere"
            )


def _run_env(
    env_id: str,
    palette: str | None,
    actions_text: str | None,
    wrapper_names: tuple[str, ...],
    faults: str,
    seed: int,
    max_actions: int,
    trials: int,
    model_in: Path | None,
    on_step: Callable[[StepRecord], None],
    folder: str,
    overrides: dict[str, Any],
) -> SessionResult:
    from sbl.adapters import SceneAdapter, make_env, parse_palette
    from sbl.arena.faults import apply_faults, parse_faults

    actions: list[str | int] | None = None
    if actions_text is not None:
        actions = [int(a) if a.strip().isdigit() else a.strip() for a in actions_text.split(",")]
    adapted = SceneAdapter(
        make_env(env_id, wrappers=wrapper_names),
        None if palette is None else parse_palette(palette),
        actions=actions,
    )
    env = apply_faults(adapted, parse_faults(faults), adapted.action_names)
    try:
        return run_env_session(
            env,
            seed=seed,
            max_actions=max_actions,
            trials=trials,
            model_in=model_in,
            on_step=on_step,
            folder=folder,
            agent_overrides=overrides,
        )
    finally:
        env.close()
