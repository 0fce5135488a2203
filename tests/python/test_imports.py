"""The import graph of python/morphdrone: no circles, and the layers of the architecture hold
(never aero/ -> design/, model/ -> design/, scenarios/ -> design/).

Every import counts, at module level and inside functions (a function-level import is still a
dependency; it only hides a circle from the interpreter). Imports under `if TYPE_CHECKING:` are
left out: they are annotations, not dependencies. An edge goes to the module imported (a name
imported from a package goes to its submodule when there is one), not to the parent packages
that Python imports on the way."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "morphdrone"

# Circles known today, each with why it is left: a new circle fails.
KNOWN_CYCLES: dict[frozenset[str], str] = {
    frozenset({"morphdrone.cli", "morphdrone.aero.cli", "morphdrone.codesign.cli"}): (
        "the command layer: the subcommands take the shared flags and helpers from cli.py, "
        "which registers them"
    ),
}
# (from package, to package) pairs that must not occur, from the architecture's layers
FORBIDDEN = {("aero", "design"), ("model", "design"), ("scenarios", "design")}
# Known breaks of the layers, each with why: a new one fails.
KNOWN_LAYER_BREAKS: dict[tuple[str, str], str] = {
    ("morphdrone.aero.compare_fixed_wing", "morphdrone.design.fixed_wing"): (
        "the comparison with the published airframe tables reads bix3's geometry and mass"
    ),
}


def _modules(root: Path) -> dict[str, Path]:
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    return skip


def _targets(module: str, is_package: bool, node: ast.AST, modules: dict[str, Path]) -> set[str]:
    names: list[str] = []
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    elif isinstance(node, ast.ImportFrom):
        base = node.module or ""
        if node.level:
            package = module.split(".") if is_package else module.split(".")[:-1]
            package = package[: len(package) - (node.level - 1)]
            base = ".".join(package + ([base] if base else []))
        names = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
    out = set()
    for name in names:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name.startswith("morphdrone") and name != module:
            out.add(name)
    return out


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """Module -> the package's modules it imports (module and function level)."""
    modules = _modules(root)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        skip = _type_checking_nodes(tree)
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in skip:
                graph[module] |= _targets(module, path.name == "__init__.py", node, modules)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 else ""


def layer_breaks(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Edges from a lower layer's package into design/; a package's cli.py is the command
    layer, which may use everything."""
    out = []
    for a, targets in graph.items():
        if a.endswith(".cli"):
            continue
        for b in targets:
            if (_package(a), _package(b)) in FORBIDDEN:
                out.append((a, b))
    return sorted(out)


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph()


def test_the_walker_sees_function_level_imports_and_skips_type_checking(tmp_path):
    pkg = tmp_path / "morphdrone"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from .sub import b\n")
    (pkg / "sub" / "b.py").write_text("from ..a import f\n")
    (pkg / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from morphdrone import a\n"
    )
    g = import_graph(pkg)
    assert g["morphdrone.a"] == {"morphdrone.sub.b"}
    assert g["morphdrone.c"] == set()
    assert cycles(g) == [frozenset({"morphdrone.a", "morphdrone.sub.b"})]


def test_no_import_circles(graph):
    new = [sorted(c) for c in cycles(graph) if c not in KNOWN_CYCLES]
    assert not new, f"import circles: {new}"
    # the circles named in issue 23 stay broken
    for pair in (
        ("morphdrone.aero.fixed_wing", "morphdrone.design.fixed_wing"),
        ("morphdrone.design.design", "morphdrone.design.urdf"),
        ("morphdrone.model.fixed_wing", "morphdrone.model.parameters"),
        ("morphdrone.model.parameters", "morphdrone.model.symbolic"),
    ):
        assert not any(set(pair) <= c for c in cycles(graph)), pair


def test_layers_hold(graph):
    new = [e for e in layer_breaks(graph) if e not in KNOWN_LAYER_BREAKS]
    assert not new, f"imports across the layers (never aero/, model/, scenarios/ -> design/): {new}"


def test_known_exceptions_are_still_real(graph):
    # an exception that no longer occurs must leave the lists, so they cannot hide a new one
    found = cycles(graph)
    assert all(c in found for c in KNOWN_CYCLES), "a known circle is gone: drop it from the list"
    breaks = layer_breaks(graph)
    assert all(e in breaks for e in KNOWN_LAYER_BREAKS), "a known break is gone: drop it"
