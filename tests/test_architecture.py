"""The layout the README describes, checked by reading the source.

The parts import one way, no two modules import each other (even lazily, inside a function), and
no module reaches into another's private attributes.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
MODULES = {
    ".".join(path.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__"): path
    for path in sorted((SRC / "sbl").rglob("*.py"))
}

# What each part may not import: data flows world -> percepts -> learner/model -> planner -> action.
FORBIDDEN = {
    "sbl.percepts": ("sbl.arena", "sbl.learner", "sbl.planner", "sbl.agent", "sbl.runner"),
    "sbl.learner": ("sbl.arena", "sbl.planner", "sbl.agent", "sbl.runner", "sbl.session"),
    "sbl.arena": ("sbl.learner", "sbl.planner", "sbl.agent", "sbl.runner", "sbl.session"),
    "sbl.planner": ("sbl.learner", "sbl.arena", "sbl.agent", "sbl.runner", "sbl.session"),
    "sbl.contracts": ("sbl.learner", "sbl.arena", "sbl.planner", "sbl.agent", "sbl.runner"),
    "sbl.agent": ("sbl.arena", "sbl.runner", "sbl.session", "sbl.experiments"),
    "sbl.runner": ("sbl.arena", "sbl.agent", "sbl.learner", "sbl.planner", "sbl.session"),
}


def _imports(module: str, path: Path) -> set[str]:
    """The sbl modules ``module`` imports (anywhere in it), resolved to modules that exist."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        for name in names:
            if name in MODULES and name != module:
                found.add(name)
    return found


GRAPH = {module: _imports(module, path) for module, path in MODULES.items()}


def _part(module: str) -> str:
    return next((p for p in FORBIDDEN if module == p or module.startswith(p + ".")), module)


def test_the_parts_import_one_way() -> None:
    wrong = [
        f"{module} imports {target}"
        for module, targets in GRAPH.items()
        for target in sorted(targets)
        if any(target == f or target.startswith(f + ".") for f in FORBIDDEN.get(_part(module), ()))
    ]
    assert wrong == []


def test_no_import_cycle_between_modules() -> None:
    # A package's __init__ re-exports its modules, and they may import their siblings through
    # it; cycles through __init__ re-exports are not counted, cycles between modules are.
    packages = {m for m, p in MODULES.items() if p.name == "__init__.py"}
    edges = {
        m: {t for t in ts if t not in packages} for m, ts in GRAPH.items() if m not in packages
    }
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(module: str, trail: list[str]) -> None:
        state[module] = 1
        for target in sorted(edges.get(module, ())):
            if state.get(target) == 1:
                cycles.append(
                    [*trail[trail.index(target) :], target] if target in trail else [target]
                )
            elif target not in state:
                visit(target, [*trail, target])
        state[module] = 2

    for module in sorted(edges):
        if module not in state:
            visit(module, [module])
    assert cycles == []


def _defined_private_names(tree: ast.AST) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return {n for n in names if n.startswith("_")}


def test_no_module_reads_another_modules_private_attributes() -> None:
    # A private name read off an object is fine where this module defines it (its own class's
    # attribute on another instance); anywhere else it reaches into another module's insides.
    wrong = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        own = _defined_private_names(tree)
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and node.attr not in own
                and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
                and not (isinstance(node.value, ast.Name) and node.value.id == "os")  # os._exit
            ):
                wrong.append(f"{module}:{node.lineno} .{node.attr}")
    assert wrong == []
