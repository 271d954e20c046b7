# ruff: noqa: E501  (the cases are long literal inputs, clearer on one line each)
"""Every family of bad input of issue 12, tried on the real command line: exit 2 and one line?

Run: ``python benchmarks/bad_inputs.py``. Prints a Markdown table, one row a case: the family,
the case, the exit status, whether it ended as promised (status 2, one line on standard error,
no traceback) and that line. The library calls at the end are made in this process and must
raise an ``SblError`` or a ``TypeError`` of one line. The regression tests of each family are in
``tests/`` (``test_run_outputs.py``, ``test_learner_inputs.py``, ``test_fuzz.py``, ...).
"""

import json
import math
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from sbl.arena import ArenaEnv
from sbl.errors import SblError
from sbl.learner import Learner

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
    )
    err = done.stderr.strip().splitlines()
    ok = done.returncode == 2 and len(err) == 1 and "Traceback" not in done.stderr
    rows.append((family, what, done.returncode, len(err), ok, err[-1][:110] if err else ""))
    print(
        f"| {family} | {what} | {done.returncode} | {'yes' if ok else 'NO'} | {err[-1][:100] if err else ''} |",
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
]
for what, call in lib:
    try:
        call()
        print(f"| library | {what} | accepted | NO |")
    except (SblError, TypeError) as exc:
        one = "\n" not in str(exc)
        print(
            f"| library | {what} | {type(exc).__name__} | {'yes' if one else 'NO'} | {str(exc)[:100]} |"
        )
