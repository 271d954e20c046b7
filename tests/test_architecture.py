"""The layout docs/layout.md describes, checked by reading the source (never by importing it).

Three checks, each over every module under ``src/sbl``:

* **one way**: every module is in exactly one group of :data:`GROUPS`, and imports only from its
  own group and the groups :data:`MAY_IMPORT` allows it (an import anywhere in the module counts:
  at the top, inside a function, under ``if TYPE_CHECKING``);
* **no cycle**: no modules import each other round a loop (directly or through others), counting
  imports of a package's ``__init__`` like any other (``from sbl.arena import ArenaConfig`` is an
  edge to ``sbl.arena``); only imports under ``if TYPE_CHECKING`` are left out, since they never
  run;
* **privacy**: a private attribute (``x._name``) is read or set only off the object's own class:
  ``self``, ``cls``, or, inside a class's methods, an object the method knows to be of that class
  (a parameter annotated with it, a name it ``isinstance``-checks against it, a name it binds to
  ``cls(...)`` or a call of the class). :data:`PRIVATE_ALLOWED` lists the few exceptions, each
  with its reason.

An import is resolved to the module it names: ``import a.b`` and ``from a import b`` (``b`` a
module) to ``a.b``, ``from a import name`` (``name`` not a module) to ``a``'s ``__init__``. A
parent package that Python imports on the way is not an edge (every module would then import its
package's ``__init__``). Imports made by name at run time (``importlib.import_module``) are not
seen.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
MODULES = {
    ".".join(path.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__"): path
    for path in sorted((SRC / "sbl").rglob("*.py"))
}
PACKAGES = frozenset(m for m, p in MODULES.items() if p.name == "__init__.py")

# A group is a package (every module in it, present and future) or a list of top-level modules.
# Data flows world -> percepts -> learner/model -> planner -> action; below everything are the
# modules that know nothing of SBL (errors, files, seeds, counts). Some names are modules of other
# branches as this was written (sbl.folderlock, sbl.bags): a name with no module matches nothing.
GROUPS: dict[str, tuple[str, ...]] = {
    "base": ("sbl.errors", "sbl.io", "sbl.seeds", "sbl.counting", "sbl.folderlock"),
    "percepts": ("sbl.percepts",),
    "contracts": ("sbl.contracts",),
    "records": ("sbl.runlog", "sbl.runfiles"),
    "learner": ("sbl.learner",),
    "planner": ("sbl.planner",),
    "agent": ("sbl.agent",),
    "wrappers": ("sbl.wrappers",),
    "arena": ("sbl.arena",),
    "adapters": ("sbl.adapters",),
    "runner": ("sbl.runner",),
    "baselines": ("sbl.baselines",),
    "session": ("sbl.session",),
    "experiments": ("sbl.experiments",),
    "bags": ("sbl.bags",),
    "cli": ("sbl.cli", "sbl.__main__"),
    "package": ("sbl",),
}

_LOW = frozenset({"base", "percepts"})

# What each group may import besides itself. The session is the composition root: it builds the
# world, the agent and the runner of a run, so it may import every part, but not the experiments
# or the command line (they import it). The command line may import anything.
MAY_IMPORT: dict[str, frozenset[str]] = {
    "base": frozenset(),
    "percepts": frozenset({"base"}),
    "contracts": _LOW,
    "records": _LOW,
    "learner": _LOW | {"records"},
    "planner": _LOW | {"contracts"},
    "agent": _LOW | {"contracts", "learner", "planner"},
    "wrappers": _LOW,
    "arena": _LOW | {"contracts", "wrappers"},
    "adapters": _LOW | {"contracts", "wrappers", "arena"},
    "runner": _LOW | {"contracts", "records"},
    "baselines": _LOW | {"contracts", "agent", "arena"},
    "session": _LOW
    | {"contracts", "records", "learner", "planner", "agent", "wrappers", "arena", "adapters"}
    | {"runner", "baselines", "package"},
    "experiments": _LOW
    | {"contracts", "records", "learner", "planner", "agent", "wrappers", "arena", "adapters"}
    | {"runner", "baselines", "session"},
    "bags": _LOW | {"records", "learner", "arena", "adapters"},
    "cli": frozenset(GROUPS) - {"cli"},
    "package": _LOW | {"contracts"},
}

# Private attributes read off another object on purpose: "module: receiver.attribute" -> why.
PRIVATE_ALLOWED: dict[str, str] = {
    "sbl.experiments.backends: os._exit": "the documented way to end a forked worker at once",
    "sbl.arena.env: self._world._np_random": (
        "Gymnasium keeps an env's generator in _np_random; ArenaEnv hands its world's through, "
        "for Gymnasium's env checker reads it"
    ),
}


def _group_of(module: str) -> list[str]:
    return [
        group
        for group, names in GROUPS.items()
        if any(module == name or module.startswith(name + ".") for name in names)
        and not (names == ("sbl",) and module != "sbl")
    ]


def _type_checking_only(tree: ast.AST) -> set[ast.AST]:
    # The import statements inside `if TYPE_CHECKING:` blocks (they never run).
    found: set[ast.AST] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for statement in node.body:
                found.update(ast.walk(statement))
    return found


def _package_of(module: str) -> str:
    return module if module in PACKAGES else module.rpartition(".")[0]


def _targets(module: str, node: ast.Import | ast.ImportFrom) -> Iterator[str]:
    # The modules one import statement names (see the module docstring).
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
        return
    base = node.module or ""
    if node.level:
        package = _package_of(module).split(".")
        package = package[: len(package) - (node.level - 1)]
        base = ".".join([*package, *([base] if base else [])])
    for alias in node.names:
        submodule = f"{base}.{alias.name}"
        yield submodule if submodule in MODULES else base


def imports_of(module: str, source: str) -> tuple[set[str], set[str]]:
    """The sbl modules ``module`` imports: (all of them, those imported only for type checking)."""
    tree = ast.parse(source)
    typing_only = _type_checking_only(tree)
    found: set[str] = set()
    at_run_time: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            for target in _targets(module, node):
                if target in MODULES and target != module:
                    found.add(target)
                    if node not in typing_only:
                        at_run_time.add(target)
    return found, found - at_run_time


IMPORTS = {m: imports_of(m, p.read_text(encoding="utf-8")) for m, p in MODULES.items()}
GRAPH = {m: found for m, (found, _) in IMPORTS.items()}
RUN_TIME_GRAPH = {m: found - typing for m, (found, typing) in IMPORTS.items()}


def test_every_module_is_in_exactly_one_group() -> None:
    wrong = {m: groups for m in MODULES if len(groups := _group_of(m)) != 1}
    assert wrong == {}
    assert set(MAY_IMPORT) == set(GROUPS)


def test_the_parts_import_one_way() -> None:
    wrong = [
        f"{module} ({mine}) imports {target} ({theirs})"
        for module, targets in GRAPH.items()
        for target in sorted(targets)
        if (mine := _group_of(module)[0]) != (theirs := _group_of(target)[0])
        and theirs not in MAY_IMPORT[mine]
    ]
    assert wrong == []


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        on_stack.add(module)
        for target in sorted(graph.get(module, ())):
            if target not in index:
                visit(target)
                low[module] = min(low[module], low[target])
            elif target in on_stack:
                low[module] = min(low[module], index[target])
        if low[module] == index[module]:
            component: list[str] = []
            while not component or component[-1] != module:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(graph):
        if module not in index:
            visit(module)
    return found


def test_no_import_cycle_between_modules_counting_package_inits() -> None:
    assert cycles(RUN_TIME_GRAPH) == []


def test_no_import_cycle_even_counting_type_checking_imports() -> None:
    # A circle that only the type checker walks is still a circle a reader has to untangle.
    assert cycles(GRAPH) == []


def test_the_cycle_check_counts_edges_through_package_inits() -> None:
    through_inits = sum(1 for ts in RUN_TIME_GRAPH.values() for t in ts if t in PACKAGES)
    assert through_inits > 0 and "sbl.arena" in RUN_TIME_GRAPH["sbl.session"]
    # A loop through an __init__ is found: a module its package's __init__ imports, importing
    # the package back.
    assert cycles({"p": {"p.a"}, "p.a": {"p.b"}, "p.b": {"p"}}) == [["p", "p.a", "p.b"]]


def test_imports_are_resolved_to_the_modules_they_name() -> None:
    found, typing_only = imports_of(
        "sbl.agent.x",
        "from sbl.arena import ArenaConfig\n"
        "from sbl import seeds\n"
        "import sbl.learner.rules\n"
        "from . import config\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from sbl.planner import search\n"
        "def later() -> None:\n"
        "    from sbl.runner import run_trial\n",
    )
    assert found == {
        "sbl.arena",
        "sbl.seeds",
        "sbl.learner.rules",
        "sbl.agent.config",
        "sbl.planner.search",
        "sbl.runner",
    }
    assert typing_only == {"sbl.planner.search"}


_Method = ast.FunctionDef | ast.AsyncFunctionDef


def _class_methods(tree: ast.AST) -> Iterator[tuple[ast.ClassDef, _Method]]:
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                    yield node, item


def _own_objects(cls: ast.ClassDef, method: _Method) -> set[str]:
    # The names a method of `cls` knows to hold an object of `cls` (see the module docstring).
    own = {"self", "cls"}
    names = {cls.name, "Self"}

    def names_the_class(expression: ast.AST | None) -> bool:
        if expression is None:
            return False
        if isinstance(expression, ast.Constant) and isinstance(expression.value, str):
            return expression.value in names
        return isinstance(expression, ast.Name) and expression.id in names

    arguments = method.args
    for arg in [*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs]:
        if names_the_class(arg.annotation):
            own.add(arg.arg)
    for node in ast.walk(method):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "isinstance"
            and len(node.args) == 2
            and isinstance(node.args[0], ast.Name)
        ):
            kinds = node.args[1]
            options = kinds.elts if isinstance(kinds, ast.Tuple) else [kinds]
            if any(names_the_class(option) for option in options):
                own.add(node.args[0].id)
        elif (
            isinstance(node, ast.Assign)
            and isinstance(node.value, ast.Call)
            and isinstance(node.value.func, ast.Name)
            and node.value.func.id in {"cls", cls.name}
        ):
            own.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return own


def private_reaches(module: str, source: str) -> list[str]:
    """``module: receiver.attribute`` of every private attribute reached off a foreign object."""
    tree = ast.parse(source)
    own_at: dict[int, set[str]] = {}
    for cls, method in _class_methods(tree):
        own = _own_objects(cls, method)
        for node in ast.walk(method):
            own_at[id(node)] = own
    wrong = []
    for node in ast.walk(tree):
        if not (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            continue
        receiver = node.value
        if isinstance(receiver, ast.Name) and receiver.id in own_at.get(id(node), {"self", "cls"}):
            continue
        wrong.append(f"{module}: {ast.unparse(receiver)}.{node.attr}")
    return wrong


def test_no_module_reaches_into_another_objects_private_attributes() -> None:
    found = [
        reach
        for module, path in MODULES.items()
        for reach in private_reaches(module, path.read_text(encoding="utf-8"))
    ]
    assert sorted(set(found) - set(PRIVATE_ALLOWED)) == []
    assert sorted(set(PRIVATE_ALLOWED) - set(found)) == []  # no stale exception


def test_the_privacy_check_does_not_exempt_names_the_reader_defines() -> None:
    source = (
        "class Rule:\n"
        "    def __init__(self) -> None:\n"
        "        self._count = 0\n"
        "    def merge(self, other: 'Rule', theirs: object) -> None:\n"
        "        self._count += other._count\n"
        "        if isinstance(theirs, Rule):\n"
        "            self._count += theirs._count\n"
        "    @classmethod\n"
        "    def load(cls) -> 'Rule':\n"
        "        rule = cls()\n"
        "        rule._count = 1\n"
        "        return rule\n"
        "    def peek(self, learner: object) -> int:\n"
        "        return learner._count\n"  # the same name, another class's object
        "def helper(rule: Rule) -> int:\n"
        "    return rule._count\n"  # outside the class
    )
    assert sorted(private_reaches("m", source)) == ["m: learner._count", "m: rule._count"]
