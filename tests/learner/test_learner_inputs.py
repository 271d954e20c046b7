"""Bad models, logs and library calls: one SblError naming the file (line, key), never a crash.

Each family of issue 12 has a regression test; the fuzz tests feed arbitrary JSON and bytes to
the model loader, the log reader and ``sbl learn`` and accept success or the documented error.
"""

from __future__ import annotations

import ast
import contextlib
import io
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from learner_paper_logs import FIG3, log_lines

from sbl.cli import main
from sbl.errors import LogError, ModelError, SceneError
from sbl.learner import Learner, LearnerState, replay, rule_line
from sbl.percepts import Scene
from sbl.runlog import read_log

LEARNER_SRC = Path(__file__).parents[2] / "src" / "sbl" / "learner"


def learned() -> Learner:
    learner = Learner()
    replay(learner, FIG3)
    return learner


MODEL = learned().to_json()


def model_lines() -> list[str]:
    return learned().dumps().splitlines()


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def rule_line_index(lines: list[str], key: str) -> int:
    return next(i for i, line in enumerate(lines) if key in line and line.startswith('{"id"'))


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
            code = 0
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else 1
    return code, out.getvalue(), err.getvalue()


# -- models: numbers that parse but are not valid --------------------------------------------


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e308", "-1e308", "1e400"])
def test_a_model_file_with_a_non_finite_or_huge_effect_names_file_and_line(
    tmp_path: Path, token: str
) -> None:
    lines = model_lines()
    target = rule_line_index(lines, '"effects": [[')
    rule_id = json.loads(lines[target].rstrip(","))["id"]
    lines[target] = re.sub(
        r'("effects": \[\["\w+", "\w+", \d+, )[^,]+', rf"\g<1>{token}", lines[target]
    )
    bad = write(tmp_path / "model.json", "\n".join(lines))
    with pytest.raises(ModelError) as info:
        Learner.load(bad)
    message = str(info.value)
    assert message.startswith(f"{bad}:{target + 1}: rule {rule_id} effects: expected a finite")
    assert "\n" not in message


def test_nan_in_a_model_object_names_where_and_never_reaches_a_save() -> None:
    obj = learned().to_json()
    obj["rules"][0]["effects"][0][3] = math.nan
    with pytest.raises(
        ModelError, match=r"^agent\.json\.learner: rule \d+ effects: expected a fin"
    ):
        Learner.from_json(obj, where="agent.json.learner")
    obj = learned().to_json()
    obj["state"]["ranges"][0][2] = math.inf
    with pytest.raises(ModelError, match=r"^m: state ranges: expected a finite number"):
        Learner.from_json(obj, where="m")
    obj = learned().to_json()
    obj["config"]["size_abs_tol"] = math.nan
    with pytest.raises(ModelError, match="size_abs_tol: expected a finite number"):
        Learner.from_json(obj, where="m")


def test_huge_values_in_scenes_are_refused_before_they_overflow_statistics() -> None:
    obj = learned().to_json()
    obj["rules"][0]["base_condition_scene"]["Red"]["size"] = 1e308
    with pytest.raises(ModelError, match=r"^m: rule \d+: percept 'Red' attribute 'size': expected"):
        Learner.from_json(obj, where="m")
    learner = Learner()
    huge = Scene.from_json({"Red": {"size": 1e12, "x": -1e12, "y": 1e12}})
    tiny = Scene.from_json({"Red": {"size": 0, "x": 1e12, "y": -1e12}})
    for _ in range(5):
        learner.observe(huge, "forward", tiny)
        learner.observe(tiny, "forward", huge)
    assert Learner.from_json(json.loads(learner.dumps())).to_json() == learner.to_json()


def test_integers_of_thousands_of_digits(tmp_path: Path) -> None:
    text = learned().dumps().replace('"steps": 3,', '"steps": ' + "9" * 5000 + ",", 1)
    bad = write(tmp_path / "model.json", text)
    with pytest.raises(ModelError, match=rf"^{re.escape(str(bad))}: an integer of 5000 digits"):
        Learner.load(bad)
    obj = learned().to_json()
    obj["state"]["steps"] = 10**5000
    with pytest.raises(ModelError) as info:
        Learner.from_json(obj, where="m")
    assert str(info.value) == (
        "m: state steps: expected a non-negative integer below 2**63, "
        "got an integer of more than 19 digits"
    )


def test_json_nested_thousands_deep(tmp_path: Path) -> None:
    deep = write(tmp_path / "deep.json", "[" * 5000 + "]" * 5000)
    with pytest.raises(ModelError, match=rf"^{re.escape(str(deep))}: nested more than 64"):
        Learner.load(deep)
    nested: Any = 0.0
    for _ in range(5000):
        nested = {"not": nested}
    obj = learned().to_json()
    obj["rules"][0]["conditions"] = [nested]
    with pytest.raises(ModelError, match=r"^m: nested more than 64 levels deep"):
        Learner.from_json(obj, where="m")


def test_names_that_would_break_a_line_are_refused_in_models() -> None:
    for name in ("Red\nWall", "\ud800", "x" * 65):
        obj = learned().to_json()
        obj["state"]["actions"][0] = name
        with pytest.raises(ModelError, match=r"^m: state actions: "):
            Learner.from_json(obj, where="m")
        obj = learned().to_json()
        obj["rules"][0]["conditions"][0]["feature"][0] = name
        with pytest.raises(ModelError, match=r"^m: rule \d+: "):
            Learner.from_json(obj, where="m")


# -- logs -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("[" * 5000 + "]" * 5000, "nested more than 64 levels deep"),
        ('{"scene": {"range": {"value": ' + "9" * 5000 + "}}}", "an integer of 5000 digits"),
        ('{"scene": {"range": {"value": NaN}}}', "NaN is not a number sbl accepts"),
        ('{"scene": {"range": {"value": 1e308}}}', "is beyond ±1e+12"),
        ('{"scene": {"Red\\nWall": {"value": 1}}}', "a name must be printable"),
        ('{"scene": {"\\ud800": {"value": 1}}}', "a name must be printable"),
    ],
)
def test_a_bad_log_line_is_one_line_naming_file_and_line(
    tmp_path: Path, line: str, message: str
) -> None:
    good = json.dumps(log_lines(FIG3)[0])
    log = write(tmp_path / "log.jsonl", f"{good}\n{line}\n{good}\n")
    with pytest.raises(LogError) as info:
        read_log(log)
    assert str(info.value).startswith(f"{log}:2: ") and message in str(info.value)
    code, out, err = run_cli(["learn", str(log)])
    assert code == 2 and out == ""
    assert err.startswith(f"sbl: error: {log}:2: ") and err.count("\n") == 1
    err.encode("utf-8")  # printable on any UTF-8 terminal: no lone surrogate


def test_the_command_line_never_shows_a_traceback(tmp_path: Path) -> None:
    log = write(tmp_path / "log.jsonl", '{"scene": {"\\ud800": {"value": 1}}}\n' + "[" * 5000)
    model = write(tmp_path / "model.json", learned().dumps().replace("1300.0", "NaN", 1))
    for argv in (["learn", str(log)], ["learn", str(log), "--model-in", str(model)]):
        done = subprocess.run(
            [sys.executable, "-m", "sbl", *argv],
            capture_output=True,
            text=True,
            env={**os.environ, "PYTHONIOENCODING": "utf-8"},
            check=False,
        )
        assert done.returncode == 2, done.stderr
        assert "Traceback" not in done.stderr and done.stderr.count("\n") == 1
        assert done.stderr.startswith("sbl: error: ")


def test_sbl_learn_lists_rules_with_rule_line(tmp_path: Path) -> None:
    log = write(tmp_path / "log.jsonl", "".join(json.dumps(x) + "\n" for x in log_lines(FIG3)))
    code, out, _ = run_cli(["learn", str(log), "--ascii"])
    assert code == 0
    assert out.splitlines()[:-1] == [rule_line(rule, ascii=True) for rule in learned().rules]
    assert (
        rule_line(learned().rules[0]) == "    2  (Red,%,0) → FORWARD → (Red,y↑)  [1 ok, 0 failed]"
    )


# -- library calls ----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [{"Red": {"size": 1, "x": 2, "y": 3}}, None, np.zeros(3)])
def test_observe_names_an_argument_that_is_no_scene(bad: object) -> None:
    learner = Learner()
    scene = FIG3[0].scene
    with pytest.raises(TypeError, match=r"^observe: before must be a Scene .*got "):
        learner.observe(bad, "forward", scene)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^observe: after must be a Scene"):
        learner.observe(scene, "forward", bad)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^observe: action must be a string"):
        learner.observe(scene, bad, scene)  # type: ignore[arg-type]
    with pytest.raises(SceneError, match=r"^observe: action 'a\\nb': a name must be printable"):
        learner.observe(scene, "a\nb", scene)
    assert learner.steps == 0 and learner.actions == ()


# -- the public state -------------------------------------------------------------------------


def test_state_is_a_snapshot_and_from_state_goes_on_identically() -> None:
    learner = learned()
    state = learner.state()
    rebuilt = Learner.from_state(state, learner.config)
    assert rebuilt.to_json() == learner.to_json()
    before = learner.to_json()
    learner.observe(FIG3[0].scene, "forward", FIG3[1].scene)
    assert Learner.from_state(state, learner.config).to_json() == before  # not changed
    rebuilt.observe(FIG3[0].scene, "forward", FIG3[1].scene)
    assert rebuilt.to_json() == learner.to_json()


def test_from_state_refuses_a_broken_state() -> None:
    state = learned().state()
    broken = LearnerState(
        steps=state.steps,
        next_id=2,
        actions=state.actions,
        relevance=state.relevance,
        rules=state.rules,
    )
    with pytest.raises(ModelError, match=r"^learner state: rule 2: its id is not below next_id"):
        Learner.from_state(broken)


def imported_modules(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def test_model_io_does_not_import_the_learner() -> None:
    imported = imported_modules(LEARNER_SRC / "model_io.py")
    assert not {"sbl.learner.learner", "sbl.learner.Learner", "sbl.learner.checks"} & imported
    assert "sbl.learner.model_io" in imported_modules(LEARNER_SRC / "learner.py")


def test_no_private_attribute_is_read_across_modules() -> None:
    for path in sorted(LEARNER_SRC.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
            ):
                # Only a class's own methods may touch privates of its own instances.
                assert path.name == "learner.py" and getattr(node.value, "id", "") == "learner", (
                    f"{path.name}:{node.lineno}: {ast.unparse(node)}"
                )


# -- fuzz -------------------------------------------------------------------------------------

leaves = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(),
    st.sampled_from([1e308, -1e308, 1e12, 1e13, 2**63, -1, 0.5]),
    st.text(max_size=6),
    st.sampled_from(["\ud800", "a\nb", "x" * 65, "Red", "forward", "gt", "exists"]),
)
keys = st.text(max_size=6) | st.sampled_from(["\ud800", "a\nb", "Red", "value", "size", "not"])
json_values = st.recursive(
    leaves,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(keys, inner, max_size=3),
    max_leaves=8,
)


def paths(obj: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    found = [prefix]
    if isinstance(obj, dict):
        for key, value in obj.items():
            found += paths(value, (*prefix, key))
    elif isinstance(obj, list):
        for index, value in enumerate(obj):
            found += paths(value, (*prefix, index))
    return found


MODEL_PATHS = paths(MODEL)[1:]


def replaced(obj: Any, path: tuple[Any, ...], value: Any) -> Any:
    copy = json.loads(json.dumps(obj))
    here = copy
    for key in path[:-1]:
        here = here[key]
    here[path[-1]] = value
    return copy


def goes_on(learner: Learner) -> None:
    """A loaded model saves, reloads as itself and learns on."""
    again = Learner.from_json(json.loads(learner.dumps()))
    assert again.to_json() == learner.to_json()
    replay(again, FIG3)
    again.dumps()


def nudged(original: Any, how: str) -> Any:
    """``original`` changed a little, keeping its type, so that some fuzzed models load."""
    if isinstance(original, bool) or not isinstance(original, int | float):
        return original
    if how == "scale":
        return original * 3.5
    if how == "negate":
        return -original
    return original + 1 if how == "increment" else original


@settings(max_examples=50)
@given(
    path=st.sampled_from(MODEL_PATHS),
    value=json_values,
    how=st.sampled_from(["replace", "keep", "scale", "negate", "increment"]),
)
def test_fuzz_a_model_with_one_part_replaced(path: tuple[Any, ...], value: Any, how: str) -> None:
    if how != "replace":
        here: Any = MODEL
        for key in path:
            here = here[key]
        value = nudged(here, how)
    obj = replaced(MODEL, path, value)
    try:
        learner = Learner.from_json(obj, where="m")
    except ModelError as exc:
        event("refused")
        assert str(exc).startswith("m: ") and "\n" not in str(exc)
    else:
        event("loaded")
        goes_on(learner)
    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "model.json"
        model.write_text(json.dumps(obj), encoding="utf-8")
        try:
            goes_on(Learner.load(model))
        except ModelError as exc:
            assert str(exc).startswith(str(model)) and "\n" not in str(exc)


@settings(max_examples=50)
@given(
    data=st.binary(max_size=200)
    | st.text(max_size=200).map(lambda t: t.encode("utf-8", "surrogatepass"))
)
def test_fuzz_model_files_of_arbitrary_bytes(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "model.json"
        model.write_bytes(data)
        with pytest.raises(ModelError, match=rf"^{re.escape(str(model))}"):
            Learner.load(model)


LOG_LINE = log_lines(FIG3)[1]
LOG_PATHS = paths(LOG_LINE)


@settings(max_examples=50)
@given(
    path=st.sampled_from(LOG_PATHS),
    value=json_values,
    noise=st.binary(max_size=40),
)
def test_fuzz_sbl_learn_on_logs(path: tuple[Any, ...], value: Any, noise: bytes) -> None:
    line = json.dumps(value if not path else replaced(LOG_LINE, path, value))
    good = "".join(json.dumps(x) + "\n" for x in log_lines(FIG3))
    with tempfile.TemporaryDirectory() as folder:
        log = Path(folder) / "log.jsonl"
        for data in ((good + line + "\n" + good).encode("utf-8"), good.encode("utf-8") + noise):
            log.write_bytes(data)
            code, out, err = run_cli(["learn", str(log)])
            event(f"exit {code}")
            assert (code, err) == (0, "") or (
                code == 2 and err.startswith(f"sbl: error: {log}") and err.count("\n") == 1
            ), err
            (out + err).encode("utf-8")
            if code == 0:
                rules = out.splitlines()[:-1]
                assert all(
                    re.fullmatch(r" *\d+  .* → .* → .*  \[\d+ ok, \d+ failed\]", r) for r in rules
                )
