"""The package's imports go one way: each layer imports only the layers below it.

    errors -> inputs -> outputs -> guard -> _random -> geometry -> model -> algorithms -> policies -> engine
    -> claims -> experiments -> search -> viz -> api -> literature -> cli

(and the package's ``__init__``, ``__main__`` on top). No module imports a
gatherlab module inside a function: every dependency is visible at the top of
the file. Optional heavy libraries (matplotlib) may still be imported where they
are used. The test parses the sources, so it fails on a new upward import or a
cycle before anything runs.
"""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "gatherlab"
LAYERS = ["errors", "inputs", "outputs", "guard", "_random", "geometry", "model", "algorithms", "policies", "engine", "claims",
          "experiments", "search", "viz", "api", "literature", "lab", "cli", "__main__", "__init__"]
RANK = {name: i for i, name in enumerate(LAYERS)}


def modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).with_suffix("")
        yield ".".join(("gatherlab", *rel.parts)).removesuffix(".__init__"), path


def layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def resolve(module: str, path: Path, node: ast.ImportFrom) -> list[str]:
    if node.level == 0:
        base = node.module or ""
    else:
        pkg = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
        pkg = pkg[: len(pkg) - (node.level - 1)]
        base = ".".join(pkg + ([node.module] if node.module else []))
    if not base.startswith("gatherlab"):
        return []
    if node.module is None:  # from . import a, b
        return [f"{base}.{a.name}" for a in node.names]
    return [base]


def gatherlab_imports(module: str, path: Path):
    """(imported module, line, at top level?) for every import of a gatherlab module."""
    tree = ast.parse(path.read_text())
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            targets = resolve(module, path, node)
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names if a.name.startswith("gatherlab")]
        else:
            continue
        for t in targets:
            yield t, node.lineno, id(node) in top


ALL = list(modules())


@pytest.mark.parametrize("module, path", ALL, ids=[m for m, _ in ALL])
def test_imports_go_down_and_stay_at_the_top(module, path):
    mine = layer(module)
    for target, line, at_top in gatherlab_imports(module, path):
        assert at_top, f"{path.name}:{line} imports {target} inside a function"
        theirs = layer(target)
        if target == "gatherlab" or theirs == mine:
            continue
        assert RANK[theirs] < RANK[mine], (
            f"{module} (layer {mine}) imports {target} (layer {theirs}) at line {line}: an upward import")


def test_no_import_cycle():
    graph = {m: set() for m, _ in ALL}
    for m, path in ALL:
        for target, _, _ in gatherlab_imports(m, path):
            while target not in graph and "." in target:
                target = target.rsplit(".", 1)[0]  # from module import name
            if target in graph and target != m:
                graph[m].add(target)
    # a package's __init__ importing its own modules is not a cycle with them
    for m in graph:
        graph[m] = {t for t in graph[m] if not m.startswith(t + ".")}
    state: dict = {}

    def visit(m, stack):
        state[m] = "open"
        for t in sorted(graph[m]):
            if state.get(t) == "open":
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(t):] + [t]))
            if t not in state:
                visit(t, stack + [t])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])


def test_the_checker_sees_an_upward_import(tmp_path):
    """The test itself can fail: an engine module importing the CLI is caught."""
    bad = tmp_path / "bad.py"
    bad.write_text("from ..cli import main\n\ndef f():\n    from ..api import simulate\n")
    found = list(gatherlab_imports("gatherlab.engine.bad", bad))
    assert ("gatherlab.cli", 1, True) in found and ("gatherlab.api", 4, False) in found
    assert RANK[layer("gatherlab.cli")] > RANK[layer("gatherlab.engine.bad")]
