# ruff: noqa: E501  (the cases are long literal inputs, clearer on one line each)
"""Every family of bad input of issues 12, 22 and 32, tried on the real command line: exit 2, one line?

Run: ``python benchmarks/bad_inputs.py``. Prints a Markdown table, one row a case: the family,
the case, the exit status, whether it ended as promised (status 2, one line on standard error,
no traceback, nothing unprintable in it) and that line. The library calls at the end are made in
this process and must raise an ``SblError`` or a ``TypeError`` of one line. Issue 22's promises
that are not an exit 2 (a second writer refused while the first goes on, a planted symbolic link
not followed, a failed run leaving the previous one byte for byte, a mode kept, a byte order
mark accepted, a warning line) are checked by the functions of the second table. The closing
lines count the cases tried and handled by family. Issue 32 adds the families "input is output"
(``sbl learn`` and ``sbl run`` refusing an output that is an input, through ``..``, symbolic and
hard links), "bounds" (``--dwell`` at most ``--max-actions``, NaN and infinities in the float
options), a FIFO where a bag or one of its files belongs, the library's agent builders, and two
promises: a cp1252 standard output, and a failed ``sbl learn`` keeping an earlier model; then
misbehaving ``--env`` environments (raising, the old gym API, float or resized images, NaN and
string rewards), ``--wrapper`` entry points that are no wrapper, a typo of a known package, and
the promise that an env failing mid-run leaves its log so far. Its second round: ``sbl arena``'s
and ``sbl experiment``'s inputs that are outputs (and ``sbl run``'s agent config, config and
the folder's lock), every count option past its maximum, FIFOs and ``/dev/zero`` where ``arena``,
``experiment``, ``run`` and ``rules`` read, and the promise that a refused input is kept byte for
byte (173 cases tried, 173 held, on this code). The regression tests of each family are in
``tests/`` (``test_run_outputs.py``, ``test_one_writer.py``, ``test_bounded_reading.py``,
``test_cli_one_line.py``, ``test_learner_inputs.py``, ``test_fuzz.py``, ...).
"""

import json
import math
import os
import resource
import shutil
import stat
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from sbl.agent import SblAgent, build_agent
from sbl.arena import ArenaEnv
from sbl.errors import SblError
from sbl.io import atomic_write_text, shown
from sbl.learner import Learner
from sbl.runlog import read_log

D = Path(tempfile.mkdtemp(prefix="sbl-bad-inputs-"))
print("| family | case | exit | as promised | message |")
print("| --- | --- | --- | --- | --- |")


def w(name, data):
    p = D / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    return str(p)


# fixtures
subprocess.run(
    [
        sys.executable,
        "-m",
        "sbl",
        "run",
        "--trials",
        "1",
        "--max-actions",
        "30",
        "--out",
        str(D / "base"),
        "--model-out",
        str(D / "state.json"),
    ],
    capture_output=True,
)
state = json.loads((D / "state.json").read_text())
model = json.loads((D / "base" / "model.json").read_text())
log_lines = (D / "base" / "log.jsonl").read_text().splitlines()
_n = [0]


def st(mut):
    s = json.loads(json.dumps(state))
    mut(s)
    _n[0] += 1
    return w(f"st{_n[0]}.json", json.dumps(s))


def state_text(old, new):
    t = json.dumps(state)
    assert old in t, old
    return w("stx.json", t.replace(old, new, 1))


afile = w("afile", "x")
if not (D / "dangling").is_symlink():
    os.symlink(D / "nowhere" / "x", D / "dangling")
cases = [
    ("files", "config not UTF-8", ["run", "--config", w("c.toml", b"[arena]\nsize = 2\xff\n")]),
    (
        "files",
        "config JSON nested 10,000 deep",
        ["run", "--config", w("c.json", '{"arena": ' + "[" * 10000 + "]" * 10000 + "}")],
    ),
    (
        "files",
        "config TOML nested 10,000 deep",
        ["run", "--config", w("d.toml", "a = " + "[" * 10000 + "]" * 10000)],
    ),
    (
        "files",
        "config integer of 5,000 digits",
        ["run", "--config", w("i.toml", "[arena]\nsize = " + "9" * 5000)],
    ),
    ("files", "config value 1e308", ["run", "--config", w("f.toml", "[arena]\nsize = 1e308")]),
    (
        "files",
        "log nested 10,000 deep",
        ["learn", w("l.jsonl", '{"scene": ' + "[" * 10000 + "]" * 10000 + "}\n")],
    ),
    (
        "files",
        "log integer of 5,000 digits",
        ["learn", w("l2.jsonl", '{"scene": {"range": {"value": ' + "9" * 5000 + "}}}\n")],
    ),
    (
        "files",
        "log value -1e308",
        [
            "learn",
            w(
                "l3.jsonl",
                '{"scene": {"range": {"value": -1e308}}, "action": "f"}\n{"scene": {"range": {"value": 1e308}}}\n',
            ),
        ],
    ),
    (
        "files",
        "percept name with a newline",
        [
            "learn",
            w(
                "l4.jsonl",
                '{"scene": {"a\\nb": {"value": 1}}, "action": "f"}\n{"scene": {"a\\nb": {"value": 2}}}\n',
            ),
        ],
    ),
    (
        "files",
        "percept name with a lone surrogate",
        [
            "learn",
            w(
                "l5.jsonl",
                '{"scene": {"a\\ud800": {"value": 1}}, "action": "f"}\n{"scene": {"a\\ud800": {"value": 2}}}\n',
            ),
        ],
    ),
    (
        "files",
        "model nested 10,000 deep",
        [
            "learn",
            log_lines and w("ok.jsonl", "\n".join(log_lines[:5]) + "\n"),
            "--model-in",
            w("m.json", "[" * 10000 + "]" * 10000),
        ],
    ),
    (
        "files",
        "agent state integer of 5,000 digits",
        [
            "run",
            "--model-in",
            w("s.json", '{"format": "sbl-agent", "version": ' + "9" * 5000 + "}"),
            "--out",
            str(D / "o1"),
        ],
    ),
    (
        "models",
        "model with NaN",
        [
            "learn",
            str(D / "ok.jsonl"),
            "--model-in",
            w("mn.json", json.dumps(model).replace('"successes": 0', '"successes": NaN', 1)),
        ],
    ),
    (
        "models",
        "model with Infinity in an effect",
        [
            "learn",
            str(D / "ok.jsonl"),
            "--model-in",
            w(
                "mi.json",
                json.dumps(model).replace(
                    '["Red", "exists", 3, 0.0', '["Red", "exists", 3, Infinity', 1
                ),
            ),
        ],
    ),
    (
        "models",
        "state commit_steps = 0",
        [
            "run",
            "--model-in",
            st(lambda s: s["config"].__setitem__("commit_steps", 0)),
            "--out",
            str(D / "o2"),
        ],
    ),
    (
        "models",
        "state explore_rate a string",
        [
            "run",
            "--model-in",
            st(lambda s: s["config"].__setitem__("explore_rate", "0.1")),
            "--out",
            str(D / "o3"),
        ],
    ),
    (
        "models",
        "state NaN scales",
        [
            "run",
            "--model-in",
            state_text('"x_span": ', '"x_span": NaN, "y": '),
            "--out",
            str(D / "o4"),
        ],
    ),
    (
        "models",
        "state planner.expansions = 1e9",
        [
            "run",
            "--model-in",
            st(lambda s: s["config"]["planner"].__setitem__("expansions", 1e9)),
            "--out",
            str(D / "o5"),
        ],
    ),
    (
        "worlds",
        "arena smaller than 4 robot radii",
        [
            "run",
            "--config",
            w(
                "small.toml",
                "[arena]\nsize = 0.3\n[robot]\nradius = 0.1\n[start]\nx = 0.15\ny = 0.15\n[platform]\nx = 0.15\ny = 0.15\n",
            ),
            "--out",
            str(D / "o6"),
        ],
    ),
    (
        "worlds",
        "camera 10^17 pixels wide",
        [
            "run",
            "--config",
            w("cam.toml", "[camera]\nwidth = 100000000000000000\n"),
            "--out",
            str(D / "o7"),
        ],
    ),
    (
        "worlds",
        "arena of 100 m",
        ["run", "--config", w("big.toml", "[arena]\nsize = 100\n"), "--out", str(D / "o8")],
    ),
    (
        "worlds",
        "constant-sensors=20000",
        ["run", "--faults", "constant-sensors=20000", "--out", str(D / "o9")],
    ),
    ("worlds", "fault count ²", ["run", "--faults", "constant-sensors=²", "--out", str(D / "o10")]),
    ("outputs", "--out under a file", ["run", "--out", afile + "/x"]),
    ("outputs", "--out /dev/null", ["run", "--out", "/dev/null"]),
    ("outputs", "--out a dangling symlink", ["run", "--out", str(D / "dangling")]),
    ("outputs", '--out ""', ["run", "--out", ""]),
    (
        "outputs",
        "--model-out at an impossible path",
        ["run", "--model-out", afile + "/agent.json", "--out", str(D / "o11")],
    ),
    (
        "outputs",
        "sbl experiment --out under a file",
        ["experiment", "fig5a", "--seeds", "1", "--out", afile + "/x"],
    ),
    ("outputs", 'sbl experiment --out ""', ["experiment", "fig5a", "--seeds", "1", "--out", ""]),
    ("outputs", "sbl arena --out /dev/null", ["arena", "--steps", "3", "--out", "/dev/null"]),
    (
        "outputs",
        "sbl learn --model-out under a file",
        ["learn", str(D / "ok.jsonl"), "--model-out", afile + "/m.json"],
    ),
    ("seeds", "sbl run --seed -1", ["run", "--seed", "-1", "--out", str(D / "o12")]),
    (
        "seeds",
        "sbl arena --seed -1",
        ["arena", "--seed", "-1", "--steps", "3", "--out", str(D / "o13")],
    ),
    (
        "seeds",
        "sbl experiment --seeds 1000000000",
        ["experiment", "fig5a", "--seeds", "1000000000", "--out", str(D / "o14")],
    ),
    (
        "seeds",
        "sbl experiment --seed -1",
        ["experiment", "fig5a", "--seed", "-1", "--out", str(D / "o15")],
    ),
]

# -- issue 22 ---------------------------------------------------------------------------------
os.mkfifo(D / "fifo.jsonl")
os.mkfifo(D / "fifo.toml")
(D / "zero.json").symlink_to("/dev/zero")
(D / "urandom.json").symlink_to("/dev/urandom")
(D / "adir.json").mkdir()
NASTY = "evil\nsbl: ok\x1b[2J\u2028"
w(NASTY + ".jsonl", '{"scene": 1}\n')
w(NASTY + ".toml", "[arena]\nsize = -1\n")
w("out" + NASTY, "a file")
big_config = D / "big.json"
with big_config.open("wb") as _handle:
    _handle.write(b"{" + b" " * (1 << 20) + b"}")
big_model = D / "big-model.json"
with big_model.open("wb") as _handle:
    _handle.write(b"{" + b" " * (64 << 20) + b"}")
model_text = (D / "base" / "model.json").read_text()
cases += [
    ("special files", "log /dev/zero", ["learn", "/dev/zero"]),
    ("special files", "log a FIFO", ["learn", str(D / "fifo.jsonl")]),
    ("special files", "config /dev/zero (no suffix)", ["run", "--config", "/dev/zero"]),
    ("special files", "config zero.json -> /dev/zero", ["run", "--config", str(D / "zero.json")]),
    ("special files", "config a FIFO", ["run", "--config", str(D / "fifo.toml")]),
    (
        "special files",
        "sbl arena --config a FIFO",
        ["arena", "--config", str(D / "fifo.toml"), "--out", str(D / "a1")],
    ),
    (
        "special files",
        "model /dev/urandom",
        ["learn", str(D / "ok.jsonl"), "--model-in", str(D / "urandom.json")],
    ),
    (
        "special files",
        "agent state /dev/zero",
        ["run", "--model-in", str(D / "zero.json"), "--out", str(D / "o17")],
    ),
    (
        "special files",
        "model a folder",
        ["learn", str(D / "ok.jsonl"), "--model-in", str(D / "adir.json")],
    ),
    ("limits", "config of 1 MiB + 2 bytes", ["run", "--config", str(big_config)]),
    (
        "limits",
        "log line of 2 MiB",
        ["learn", w("long.jsonl", '{"scene": {}, "action": "' + "f" * (2 << 20) + '"}\n')],
    ),
    (
        "limits",
        "model of 64 MiB + 2 bytes",
        ["learn", str(D / "ok.jsonl"), "--model-in", str(big_model)],
    ),
    ("limits", "sbl arena --steps 10^7", ["arena", "--steps", "10000000", "--out", str(D / "a2")]),
    (
        "nothing silent",
        "--model-out OUT/log.jsonl",
        ["run", "--out", str(D / "o18"), "--model-out", str(D / "o18" / "log.jsonl")],
    ),
    (
        "nothing silent",
        "--model-out OUT/model.json",
        ["run", "--out", str(D / "o18"), "--model-out", str(D / "o18" / "model.json")],
    ),
    (
        "nothing silent",
        "--model-out OUT/../OUT/summary.json",
        [
            "run",
            "--out",
            str(D / "o18"),
            "--model-out",
            str(D / "o18" / ".." / "o18" / "summary.json"),
        ],
    ),
    (
        "nothing silent",
        'model with a second "rules": []',
        [
            "learn",
            str(D / "ok.jsonl"),
            "--model-in",
            w("dup.json", model_text.rstrip().removesuffix("}") + ', "rules": []}'),
        ],
    ),
    (
        "nothing silent",
        "agent state with a key twice",
        [
            "run",
            "--model-in",
            w("dups.json", json.dumps(state)[:-1] + ', "format": "sbl-agent"}'),
            "--out",
            str(D / "o19"),
        ],
    ),
    (
        "nothing silent",
        "JSON config with a key twice",
        ["run", "--config", w("dupc.json", '{"arena": {"size": 2}, "arena": {"size": 3}}')],
    ),
    (
        "nothing silent",
        "log line with a key twice",
        ["learn", w("dupl.jsonl", '{"scene": {}, "scene": {"a": {"value": 1}}}\n')],
    ),
    (
        "one line",
        "sbl learn LOG with newline + ESC in its name",
        ["learn", str(D / (NASTY + ".jsonl"))],
    ),
    (
        "one line",
        "sbl run --config with newline + ESC",
        ["run", "--config", str(D / (NASTY + ".toml"))],
    ),
    (
        "one line",
        "sbl arena --config with newline + ESC",
        ["arena", "--config", str(D / (NASTY + ".toml")), "--out", str(D / "a3")],
    ),
    (
        "one line",
        "sbl run --out a file with newline + ESC",
        ["run", "--out", str(D / ("out" + NASTY))],
    ),
    ("one line", "sbl learn missing LOG with newline + ESC", ["learn", str(D / "missing" / NASTY)]),
    (
        "one line",
        "U+2028 in a log line names line 1",
        [
            "learn",
            w(
                "u2028.jsonl",
                '{"scene": {"a\u2028b": {"value": 1}}, "action": "f"}\n{"scene": {}}\n',
            ),
        ],
    ),
]


# -- issue 32 ---------------------------------------------------------------------------------
# No input is an output (refused before the bag is opened, so a stand-in bag serves), bounds,
# a FIFO where a bag or one of its files belongs.
w("fake.bag", "a stand-in: the refusal comes before the bag is read\n")
(D / "bagdir").mkdir()
w("bagdir/metadata.yaml", "rosbag2_bagfile_information:\n  relative_file_paths: [walk_0.mcap]\n")
w("bagdir/walk_0.mcap", "a stand-in\n")
(D / "hard.jsonl").hardlink_to(D / "ok.jsonl")
(D / "linked.jsonl").symlink_to(D / "ok.jsonl")
(D / "hard.mcap").hardlink_to(D / "bagdir" / "walk_0.mcap")
Learner().save(D / "m32.json")
w("c32.toml", "# the built-in arena\n")
os.mkfifo(D / "fifo.bag")
(D / "fifobag").mkdir()
os.mkfifo(D / "fifobag" / "metadata.yaml")
(D / "fifomcap").mkdir()
w("fifomcap/metadata.yaml", "rosbag2_bagfile_information:\n  relative_file_paths: [a.mcap]\n")
os.mkfifo(D / "fifomcap" / "a.mcap")
ok_log = str(D / "ok.jsonl")
HIDDEN = ["run", "--goal", "hidden", "--trials", "1", "--max-actions", "300"]
cases += [
    ("input is output", "learn LOG --model-out LOG", ["learn", ok_log, "--model-out", ok_log]),
    (
        "input is output",
        "learn LOG --model-out LOG via ..",
        ["learn", ok_log, "--model-out", str(D / "adir.json" / ".." / "ok.jsonl")],
    ),
    (
        "input is output",
        "learn LOG --model-out a symlink to LOG",
        ["learn", ok_log, "--model-out", str(D / "linked.jsonl")],
    ),
    (
        "input is output",
        "learn LOG --model-out a hard link to LOG",
        ["learn", ok_log, "--model-out", str(D / "hard.jsonl")],
    ),
    (
        "input is output",
        "learn --model-in M --model-out M",
        ["learn", ok_log, "--model-in", str(D / "m32.json"), "--model-out", str(D / "m32.json")],
    ),
    (
        "input is output",
        "learn BAG --model-out BAG",
        ["learn", str(D / "fake.bag"), "--model-out", str(D / "fake.bag")],
    ),
    (
        "input is output",
        "learn BAG --log-out BAG",
        ["learn", str(D / "fake.bag"), "--log-out", str(D / "fake.bag")],
    ),
    (
        "input is output",
        "learn FOLDER --log-out FOLDER/metadata.yaml",
        ["learn", str(D / "bagdir"), "--log-out", str(D / "bagdir" / "metadata.yaml")],
    ),
    (
        "input is output",
        "learn FOLDER --model-out a hard link to its storage file",
        ["learn", str(D / "bagdir"), "--model-out", str(D / "hard.mcap")],
    ),
    (
        "input is output",
        "learn BAG --log-out X --model-out X",
        ["learn", str(D / "fake.bag"), "--log-out", str(D / "x32"), "--model-out", str(D / "x32")],
    ),
    (
        "input is output",
        "run --config C --model-out C",
        [
            "run",
            "--config",
            str(D / "c32.toml"),
            "--model-out",
            str(D / "c32.toml"),
            "--out",
            str(D / "o32"),
        ],
    ),
    (
        "input is output",
        "run --model-in S --model-out S",
        [
            "run",
            "--model-in",
            str(D / "state.json"),
            "--model-out",
            str(D / "state.json"),
            "--out",
            str(D / "o32"),
        ],
    ),
    (
        "input is output",
        "run --model-in OUT/model.json --out OUT",
        ["run", "--model-in", str(D / "base" / "model.json"), "--out", str(D / "base")],
    ),
    (
        "bounds",
        "--dwell 301 > --max-actions 300",
        [*HIDDEN, "--dwell", "301", "--out", str(D / "o33")],
    ),
    ("bounds", "--dwell 10^12", [*HIDDEN, "--dwell", "1000000000000", "--out", str(D / "o33")]),
    (
        "bounds",
        "--linear-threshold nan",
        ["learn", str(D / "fake.bag"), "--linear-threshold", "nan"],
    ),
    (
        "bounds",
        "--angular-threshold inf",
        ["learn", str(D / "fake.bag"), "--angular-threshold", "inf"],
    ),
    ("bounds", "--range-sector nan", ["learn", str(D / "fake.bag"), "--range-sector", "nan"]),
    ("bounds", "--range-sector -inf", ["learn", str(D / "fake.bag"), "--range-sector", "-inf"]),
    ("bounds", "--settle nan", ["learn", str(D / "fake.bag"), "--settle", "nan"]),
    ("bounds", "--settle 1e400", ["learn", str(D / "fake.bag"), "--settle", "1e400"]),
    ("special files", "bag a FIFO", ["learn", str(D / "fifo.bag")]),
    ("special files", "bag folder's metadata.yaml a FIFO", ["learn", str(D / "fifobag")]),
    ("special files", "bag folder's storage file a FIFO", ["learn", str(D / "fifomcap")]),
]

# Issue 32: environments that misbehave (tests/runner/misbehaving_envs.py, importable from D),
# wrappers that are none, and names a typo away from a package sbl knows.
shutil.copy(Path(__file__).parents[1] / "tests" / "runner" / "misbehaving_envs.py", D)
ENV = ["run", "--palette", "Red=#ff0000,Black=#000000", "--trials", "1", "--max-actions", "20"]
for env_id, what in [
    ("StepRaises-v0", "step() raises at step 5"),
    ("ResetRaises-v0", "reset() raises"),
    ("OldStep-v0", "the old 4-tuple step()"),
    ("OldReset-v0", "the old reset() of the observation alone"),
    ("FloatImage-v0", "a float image in a uint8 space"),
    ("Resized-v0", "an image that changes size at step 3"),
    ("NanReward-v0", "a NaN reward"),
    ("StringReward-v0", "a string reward"),
    ("InitRaises-v0", "its constructor raises"),
]:
    cases.append(
        (
            "misbehaving env",
            what,
            [*ENV, "--env", f"misbehaving_envs:{env_id}", "--out", str(D / "o34")],
        )
    )
for wrapper, what in [
    ("not_a_wrapper", "a function"),
    ("Walk", "an Env class, not a Wrapper"),
    ("NeedsArguments", "a Wrapper that needs arguments"),
    ("WrapperRaises", "a Wrapper that raises"),
]:
    cases.append(
        (
            "bad wrapper",
            what,
            [
                *ENV,
                "--env",
                "misbehaving_envs:Walk-v0",
                "--wrapper",
                f"misbehaving_envs:{wrapper}",
                "--out",
                str(D / "o35"),
            ],
        )
    )
cases += [
    (
        "typo",
        "--env Minigird-Empty-6x6-v0",
        [*ENV, "--env", "Minigird-Empty-6x6-v0", "--out", str(D / "o36")],
    ),
    (
        "typo",
        "--env ale_pyy:ALE/Pong-v5",
        [*ENV, "--env", "ale_pyy:ALE/Pong-v5", "--out", str(D / "o36")],
    ),
]


# Issue 32, second round: no input is an output for sbl arena, sbl experiment and sbl run's other
# inputs; a maximum for every count option; special files where any command reads.
A32 = D / "a32"
(A32 / "sub").mkdir(parents=True)
for name in ("frames.jsonl", "camera.png", "topdown.png"):
    shutil.copy(D / "c32.toml", A32 / name)
(D / "c32-link.toml").symlink_to(A32 / "topdown.png")
(D / "c32-hard.toml").hardlink_to(A32 / "camera.png")
E32 = D / "e32"
(E32 / "fig6a").mkdir(parents=True)
w("e32/fig6a/fig6a.csv", "[explorer]\nrate = 0.1\n")
w("e32/fig6a/a.toml", "[explorer]\nrate = 0.1\n")
w("e32/REPORT.md", "[explorer]\nrate = 0.1\n")
w("s32.toml", "[explorer]\nrate = 0.1\n")
(E32 / "fig6a" / "summary.md").hardlink_to(D / "s32.toml")
(D / "e32-link.toml").symlink_to(E32 / "fig6a" / "a.toml")
(D / "trace-link.toml").symlink_to(D / "base" / "trace.csv")
(D / "l32").mkdir()
shutil.copy(D / "state.json", D / "l32" / ".sbl-lock")
os.mkfifo(D / "fifo32.toml")
os.mkfifo(D / "fifo32.json")
EXP = ["experiment", "fig6a", "--seeds", "1", "--no-progress"]
cases += [
    (
        "input is output",
        "arena --config OUT/frames.jsonl",
        ["arena", "--config", str(A32 / "frames.jsonl"), "--out", str(A32)],
    ),
    (
        "input is output",
        "arena --config OUT/sub/../frames.jsonl",
        ["arena", "--config", str(A32 / "sub" / ".." / "frames.jsonl"), "--out", str(A32)],
    ),
    (
        "input is output",
        "arena --config a symlink to OUT/topdown.png",
        ["arena", "--config", str(D / "c32-link.toml"), "--out", str(A32)],
    ),
    (
        "input is output",
        "arena --config a hard link to OUT/camera.png",
        ["arena", "--config", str(D / "c32-hard.toml"), "--out", str(A32)],
    ),
    (
        "input is output",
        "experiment --agent-config OUT/fig6a/fig6a.csv",
        [*EXP, "--agent-config", str(E32 / "fig6a" / "fig6a.csv"), "--out", str(E32)],
    ),
    (
        "input is output",
        "experiment --agent-config in OUT/fig6a/ via ..",
        [*EXP, "--agent-config", str(E32 / "fig6a" / ".." / "fig6a" / "a.toml"), "--out", str(E32)],
    ),
    (
        "input is output",
        "experiment --agent-config a symlink into OUT/fig6a/",
        [*EXP, "--agent-config", str(D / "e32-link.toml"), "--out", str(E32)],
    ),
    (
        "input is output",
        "experiment --agent-config a hard link to OUT/fig6a/summary.md",
        [*EXP, "--agent-config", str(D / "s32.toml"), "--out", str(E32)],
    ),
    (
        "input is output",
        "experiment all --agent-config OUT/REPORT.md",
        [
            "experiment",
            "all",
            "--seeds",
            "1",
            "--agent-config",
            str(E32 / "REPORT.md"),
            "--out",
            str(E32),
        ],
    ),
    (
        "input is output",
        "run --agent-config OUT/summary.json",
        ["run", "--agent-config", str(D / "base" / "summary.json"), "--out", str(D / "base")],
    ),
    (
        "input is output",
        "run --config a symlink to OUT/trace.csv",
        ["run", "--config", str(D / "trace-link.toml"), "--out", str(D / "base")],
    ),
    (
        "input is output",
        "run --model-in OUT/.sbl-lock (written in place)",
        ["run", "--model-in", str(D / "l32" / ".sbl-lock"), "--out", str(D / "l32")],
    ),
    (
        "input is output",
        "learn BAG --model-in M --log-out M",
        [
            "learn",
            str(D / "fake.bag"),
            "--model-in",
            str(D / "m32.json"),
            "--log-out",
            str(D / "m32.json"),
        ],
    ),
    (
        "bounds",
        "learn --min-pixels 10^9",
        ["learn", str(D / "fake.bag"), "--min-pixels", "1000000000"],
    ),
    ("bounds", "learn --min-pixels 0", ["learn", str(D / "fake.bag"), "--min-pixels", "0"]),
    (
        "bounds",
        "rules --min-tested 10^13",
        ["rules", str(D / "m32.json"), "--min-tested", "10000000000000"],
    ),
    ("bounds", "rules --min-tested -1", ["rules", str(D / "m32.json"), "--min-tested", "-1"]),
    ("bounds", "arena --steps 10^7", ["arena", "--steps", "10000000", "--out", str(D / "o38")]),
    ("bounds", "arena --seed 2^63", ["arena", "--seed", str(2**63), "--out", str(D / "o38")]),
    (
        "bounds",
        "experiment --seeds 0",
        ["experiment", "fig6a", "--seeds", "0", "--out", str(D / "o38")],
    ),
    ("bounds", "experiment --jobs 10^6", [*EXP, "--jobs", "1000000", "--out", str(D / "o38")]),
    ("bounds", "experiment --dpi 10^6", [*EXP, "--dpi", "1000000", "--out", str(D / "o38")]),
    ("bounds", "experiment --dpi 0", [*EXP, "--dpi", "0", "--out", str(D / "o38")]),
    ("bounds", "run --trials 10^6", ["run", "--trials", "1000000", "--out", str(D / "o38")]),
    (
        "bounds",
        "run --max-actions 10^8",
        ["run", "--max-actions", "100000000", "--out", str(D / "o38")],
    ),
    ("bounds", "run --dwell -1", [*HIDDEN, "--dwell", "-1", "--out", str(D / "o38")]),
    (
        "bounds",
        "run --set explorer.rate=nan",
        ["run", "--set", "explorer.rate=nan", "--out", str(D / "o38")],
    ),
    (
        "bounds",
        "run --set explorer.run=10^9",
        ["run", "--set", "explorer.run=1000000000", "--out", str(D / "o38")],
    ),
    (
        "special files",
        "arena --config a FIFO",
        ["arena", "--config", str(D / "fifo32.toml"), "--out", str(D / "o38")],
    ),
    (
        "special files",
        "arena --config /dev/zero",
        ["arena", "--config", "/dev/zero", "--out", str(D / "o38")],
    ),
    (
        "special files",
        "experiment --agent-config a FIFO",
        [*EXP, "--agent-config", str(D / "fifo32.toml"), "--out", str(D / "o38")],
    ),
    (
        "special files",
        "run --agent-config a FIFO",
        ["run", "--agent-config", str(D / "fifo32.toml"), "--out", str(D / "o38")],
    ),
    ("special files", "rules MODEL a FIFO", ["rules", str(D / "fifo32.json")]),
    ("special files", "rules MODEL /dev/zero", ["rules", "/dev/zero"]),
]


def _full_disk() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))


full_disk = ("outputs", "a full disk (ulimit -f 20 kB)", ["run", "--out", str(D / "o16")])
rows = []
for family, what, args in [*cases, full_disk]:
    pre = None
    if what.startswith("a full disk"):
        pre = _full_disk
    done = subprocess.run(
        [sys.executable, "-m", "sbl", *args],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=pre,
        cwd=D,
        stdin=subprocess.DEVNULL,
    )
    err = done.stderr.strip().split("\n")
    ok = (
        done.returncode == 2
        and len(err) == 1
        and "Traceback" not in done.stderr
        and err[0].isprintable()
    )
    rows.append((family, what, done.returncode, len(err), ok, err[-1][:110] if err else ""))
    shown_line = shown(err[-1][:100]) if err else ""
    print(
        f"| {family} | {what} | {done.returncode} | {'yes' if ok else 'NO'} | {shown_line} |",
        flush=True,
    )

# library calls, in process

env = ArenaEnv()
env.reset(seed=0)
lib = [
    ("Learner().observe(dict, ...)", lambda: Learner().observe({"a": 1}, "f", {"a": 2})),
    ("Learner().observe(None, ...)", lambda: Learner().observe(None, "f", None)),
    ("ArenaEnv.step(1.5)", lambda: env.step(1.5)),
    ('ArenaEnv.step("1")', lambda: env.step("1")),
    ("ArenaEnv.step(True)", lambda: env.step(True)),
    ('reset(options={"start": "abc"})', lambda: env.reset(options={"start": "abc"})),
    ("scene_at((nan, 1, 0))", lambda: env.scene_at((math.nan, 1.0, 0.0))),
    ("scene_at((50, 1, 0)) outside", lambda: env.scene_at((50.0, 1.0, 0.0))),
    ("reset(seed=1.5)", lambda: ArenaEnv().reset(seed=1.5)),
    ('reset(seed="3")', lambda: ArenaEnv().reset(seed="3")),
    ("reset(seed=-1)", lambda: ArenaEnv().reset(seed=-1)),
    ("reset(seed=2**70)", lambda: ArenaEnv().reset(seed=2**70)),
    ("step before reset", lambda: ArenaEnv().step(0)),
    ("step after close", lambda: (lambda e: (e.reset(seed=0), e.close(), e.step(0)))(ArenaEnv())),
    ('build_agent(["f", "f"])', lambda: build_agent(["f", "f"], seed=0)),
    ('build_agent(["f", ""])', lambda: build_agent(["f", ""], seed=0)),
    ('build_agent(["f", 3])', lambda: build_agent(["f", 3], seed=0)),
    ('build_agent("forward")', lambda: build_agent("forward", seed=0)),
    ("build_agent(seed=-1)", lambda: build_agent(["f", "l"], seed=-1)),
    ("build_agent(seed=1.5)", lambda: build_agent(["f", "l"], seed=1.5)),
    ('SblAgent(seed="3")', lambda: SblAgent(["f", "l"], seed="3")),
]
tally: Counter[tuple[str, bool]] = Counter((family, ok) for family, _, _, _, ok, _ in rows)
for what, call in lib:
    try:
        call()
        print(f"| library | {what} | accepted | NO |")
        tally["library", False] += 1
    except (SblError, TypeError) as exc:
        one = "\n" not in str(exc)
        tally["library", one] += 1
        print(
            f"| library | {what} | {type(exc).__name__} | {'yes' if one else 'NO'} | {str(exc)[:100]} |"
        )

# -- issue 22: promises that are not an exit 2 ------------------------------------------------


def sbl(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "sbl", *args], capture_output=True, text=True, timeout=300, **kwargs
    )


def busy_folder(second):
    out = D / f"busy-{second[0]}"
    first = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sbl",
            "run",
            "--trials",
            "200",
            "--max-actions",
            "100000",
            "--out",
            str(out),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not any(out.glob(".log.jsonl.*.partial")):
            time.sleep(0.1)
        done = sbl(*second, "--out", str(out))
        err = done.stderr.strip().split("\n")
        ok = done.returncode == 2 and len(err) == 1 and f"process {first.pid}" in err[0]
        return ok and first.poll() is None, err[-1]
    finally:
        first.kill()
        first.wait()


def planted_symlinks():
    out = D / "planted"
    out.mkdir()
    victim = D / "victim-bashrc"
    victim.write_text("precious\n")
    for name in (".log.jsonl.partial", ".trace.csv.partial", ".summary.json.partial"):
        (out / name).symlink_to(victim)
    done = sbl("run", "--trials", "1", "--max-actions", "5", "--out", str(out))
    ok = done.returncode == 0 and victim.read_text() == "precious\n"
    return ok, f"exit {done.returncode}; the link's target {'untouched' if ok else 'WRITTEN'}"


def planted_lock():
    out = D / "planted-lock"
    out.mkdir()
    victim = D / "victim-lock"
    victim.write_text("precious\n")
    (out / ".sbl-lock").symlink_to(victim)
    done = sbl("run", "--trials", "1", "--max-actions", "5", "--out", str(out))
    err = done.stderr.strip().split("\n")
    ok = done.returncode == 2 and len(err) == 1 and victim.read_text() == "precious\n"
    return ok, err[-1]


def stale_lock():
    out = D / "stale"
    out.mkdir()
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    (out / ".sbl-lock").write_text(dead.stdout)
    done = sbl("run", "--trials", "1", "--max-actions", "5", "--out", str(out))
    return done.returncode == 0 and (out / "summary.json").exists(), f"exit {done.returncode}"


def full_tmpfs():
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return None, "skipped: mounting a tmpfs needs root"
    disk = D / "disk"
    disk.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(disk)],
        capture_output=True,
        text=True,
    )
    if mounted.returncode != 0:
        return None, f"skipped: {mounted.stderr.strip()}"
    try:
        out = disk / "out"
        args = [
            "run",
            "--trials",
            "1",
            "--max-actions",
            "40",
            "--out",
            str(out),
            "--model-out",
            str(disk / "agent.json"),
        ]
        if sbl(*args).returncode != 0:
            return False, "the first run failed"
        before = {p.name: p.read_bytes() for p in out.iterdir()}
        agent = (disk / "agent.json").read_bytes()
        pages = sum(-(-len(b) // 4096) for n, b in before.items() if not n.endswith("png"))
        free = os.statvfs(disk).f_bavail * os.statvfs(disk).f_frsize
        with (disk / "filler").open("wb") as handle:
            os.posix_fallocate(handle.fileno(), 0, max(0, free - (pages + 2) * 4096))
        done = sbl(*args, "--seed", "1")
        err = done.stderr.strip().split("\n")
        same = all((out / n).read_bytes() == b for n, b in before.items())
        same = same and (disk / "agent.json").read_bytes() == agent
        return done.returncode == 2 and len(err) == 1 and same, err[-1]
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def mode_kept():
    path = D / "private.json"
    path.write_text("{}")
    path.chmod(0o600)
    atomic_write_text(path, "{}\n")
    mode = stat.S_IMODE(path.stat().st_mode)
    return mode == 0o600, f"0600 rewritten: {mode:04o}"


def bom_accepted():
    log = D / "bom.jsonl"
    log.write_bytes(b"\xef\xbb\xbf" + (D / "ok.jsonl").read_bytes())
    done = sbl("learn", str(log))
    return done.returncode == 0, f"exit {done.returncode}"


def foreign_actions_warned():
    learner = Learner.load(D / "base" / "model.json")
    first, second = read_log(D / "ok.jsonl")[:2]
    learner.observe(first.scene, "jump", second.scene)  # an action the arena's robot lacks
    model = D / "foreign.json"
    learner.save(model)
    done = sbl(
        "run",
        "--trials",
        "1",
        "--max-actions",
        "3",
        "--model-in",
        str(model),
        "--out",
        str(D / "o20"),
    )
    warnings = [line for line in done.stderr.splitlines() if line.startswith("sbl: warning:")]
    return done.returncode == 0 and len(warnings) == 1, warnings[0][
        :100
    ] if warnings else done.stderr[-100:]


def closed_stdout():
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first line (sbl learn | head -0)
    done = subprocess.run(
        [sys.executable, "-m", "sbl", "learn", str(D / "ok.jsonl")],
        stdout=write_end,
        stderr=subprocess.PIPE,
        text=True,
        timeout=300,
    )
    os.close(write_end)
    # A closed pipe ends quietly, as it ends a Unix tool: status 141 (128 + SIGPIPE), no line.
    return done.returncode == 141 and not done.stderr, f"exit {done.returncode} {done.stderr!r}"


def full_stdout():
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "sbl", "learn", str(D / "ok.jsonl")],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
        )
    err = done.stderr.strip().split("\n")
    return done.returncode == 2 and len(err) == 1 and "standard output" in err[0], err[-1]


def numpy_seed():
    ArenaEnv().reset(seed=np.int64(3))
    return True, "reset(seed=np.int64(3)) accepted"


def cp1252_stdout():
    env = {**os.environ, "PYTHONIOENCODING": "cp1252"}
    text = subprocess.run(
        [sys.executable, "-m", "sbl", "learn", str(D / "ok.jsonl")],
        capture_output=True,
        env=env,
        timeout=300,
    )
    as_json = subprocess.run(
        [sys.executable, "-m", "sbl", "learn", str(D / "ok.jsonl"), "--json"],
        capture_output=True,
        env=env,
        timeout=300,
    )
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "sbl",
            "run",
            "--trials",
            "1",
            "--max-actions",
            "5",
            "--out",
            str(D / "o\u2184\U0001f600"),
        ],
        capture_output=True,
        env=env,
        timeout=300,
    )
    ok = all(
        done.returncode == 0 and b"Traceback" not in done.stderr for done in (text, as_json, run)
    )
    ok = ok and b"->" in text.stdout and bool(json.loads(as_json.stdout.decode("cp1252"))["rules"])
    return (
        ok,
        f"exits {text.returncode}, {as_json.returncode}, {run.returncode}; the rules in the ASCII notation",
    )


def learn_staged():
    # A failed sbl learn (here: an output folder that cannot be written, after the checks pass)
    # leaves an earlier --model-out as it was; a good one writes it.
    model = D / "kept.json"
    model.write_text("the previous model\n")
    done = sbl(
        "learn",
        w("bad32.jsonl", '{"scene": {}, "action": "f"}\n{"scene": 1}\n'),
        "--model-out",
        str(model),
    )
    return (
        done.returncode == 2 and model.read_text() == "the previous model\n",
        done.stderr.strip()[:100],
    )


def env_failure_keeps_log():
    out = D / "o37"
    done = sbl(*ENV, "--env", "misbehaving_envs:StepRaises-v0", "--out", str(out), cwd=D)
    partial = list(out.glob(".log.jsonl.*.partial"))
    lines = len(partial[0].read_text().splitlines()) if partial else 0
    ok = done.returncode == 2 and (out / "INCOMPLETE").exists() and lines == 4
    return ok, f"INCOMPLETE, {lines} steps in the partial log; {done.stderr.strip()[:60]}"


def inputs_kept():
    # Every refusal above left its inputs as they were (they are outputs' names: checked first).
    kept = [A32 / n for n in ("frames.jsonl", "camera.png", "topdown.png")]
    same = all(p.read_text() == "# the built-in arena\n" for p in kept)
    same = same and (E32 / "fig6a" / "fig6a.csv").read_text() == "[explorer]\nrate = 0.1\n"
    same = same and (D / "s32.toml").read_text() == "[explorer]\nrate = 0.1\n"
    same = (
        same and not (A32 / "INCOMPLETE").exists() and not (E32 / "fig6a" / "INCOMPLETE").exists()
    )
    return same, "sbl arena's and sbl experiment's refused inputs byte for byte, no work begun"


promises = [
    (
        "one writer",
        "second sbl run into a busy --out",
        lambda: busy_folder(["run", "--trials", "1", "--max-actions", "3"]),
    ),
    (
        "one writer",
        "sbl experiment into a busy --out",
        lambda: busy_folder(["experiment", "fig5a", "--seeds", "1", "--no-progress"]),
    ),
    ("one writer", "lock of a dead process taken over", stale_lock),
    ("symlinks", "planted .log.jsonl.partial etc. not followed", planted_symlinks),
    ("symlinks", "planted .sbl-lock link refused", planted_lock),
    ("all or nothing", "full tmpfs: previous run byte for byte", full_tmpfs),
    ("modes", "rewrite keeps 0600", mode_kept),
    ("one line", "UTF-8 BOM log accepted", bom_accepted),
    ("quiet", "sbl learn | (reader gone): exit 141, nothing said", closed_stdout),
    ("one line", "sbl learn > /dev/full", full_stdout),
    ("nothing silent", "model of actions the agent lacks: one warning", foreign_actions_warned),
    ("library", "reset(seed=np.int64(3))", numpy_seed),
    ("encodings", "sbl learn and sbl run on a cp1252 standard output", cp1252_stdout),
    ("all or nothing", "a failed sbl learn keeps the previous --model-out", learn_staged),
    (
        "misbehaving env",
        "an env failing at step 5 keeps its 4 steps, INCOMPLETE",
        env_failure_keeps_log,
    ),
    ("input is output", "refused inputs of sbl arena and sbl experiment kept", inputs_kept),
]
print()
print("| family | promise | as promised | detail |")
print("| --- | --- | --- | --- |")
for family, what, check in promises:
    try:
        ok, detail = check()
    except Exception as exc:  # a broken promise, shown as such
        ok, detail = False, f"{type(exc).__name__}: {exc}"
    print(
        f"| {family} | {what} | {'skipped' if ok is None else 'yes' if ok else 'NO'} | {str(detail)[:100]} |",
        flush=True,
    )
    if ok is not None:
        tally[family, bool(ok)] += 1

print()
print("| family | tried | handled |")
print("| --- | --- | --- |")
for family in dict.fromkeys(f for f, _ in tally):
    tried = tally[family, True] + tally[family, False]
    print(f"| {family} | {tried} | {tally[family, True]} |")
print(f"| all | {sum(tally.values())} | {sum(n for (_, ok), n in tally.items() if ok)} |")
