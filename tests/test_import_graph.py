"""The package's layers, held by its import graph (every import, those inside functions too):
no module imports another that imports it back, nothing imports the command line, and the core
imports nothing of ours outside itself. Read from the sources with ast, so a loop that only
loads because an import was placed inside a function is found too."""
import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "gantrytau"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py")) if "__pycache__" not in p.parts}


def _target(modules, module: str, is_package: bool, node: ast.ImportFrom) -> list[str]:
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        source = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
    else:
        source = node.module or ""
    # `from package import module` depends on the module; `from module import name` on the module
    named = [f"{source}.{alias.name}" for alias in node.names if f"{source}.{alias.name}" in modules]
    return named or [source]


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    graph = {}
    for module, path in modules.items():
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                targets = _target(modules, module, path.name == "__init__.py", node)
            elif isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                continue
            edges |= {t for t in targets if t in modules and t != module}
        graph[module] = edges
    return graph


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_graph_sees_the_imports_inside_functions():
    graph = import_graph()
    # Kinematics' batch methods import gantrytau.kinematics.batch inside themselves (numpy arrays
    # are for batches only); the CLI's commands import the FMU build and the derivation likewise
    assert "gantrytau.kinematics.batch" in graph["gantrytau.kinematics.api"]
    assert "gantrytau.codegen.render" in graph["gantrytau.cli.pipeline"]
    assert len(graph) > 40


def test_no_module_imports_one_that_imports_it_back():
    assert _cycles(import_graph()) == []


def test_the_loop_finder_finds_a_loop():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_nothing_imports_the_command_line():
    importers = {module: sorted(t for t in edges if t.startswith("gantrytau.cli"))
                 for module, edges in import_graph().items() if not module.startswith("gantrytau.cli")}
    assert {m: t for m, t in importers.items() if t} == {}


def test_the_core_imports_nothing_of_ours_outside_it():
    outside = {module: sorted(t for t in edges if not t.startswith("gantrytau.core"))
               for module, edges in import_graph().items() if module.startswith("gantrytau.core")}
    assert {m: t for m, t in outside.items() if t} == {}


def test_the_old_import_paths_are_the_new_modules():
    import importlib

    from gantrytau._compat import MOVED

    for old, new in sorted(MOVED.items()):
        assert importlib.import_module(old) is importlib.import_module(new), old
        assert importlib.import_module(new).__spec__.name == new
    from gantrytau.api import Kinematics
    from gantrytau.kinematics.api import Kinematics as moved

    assert Kinematics is moved


def test_the_public_api_is_importable_from_the_package_root():
    import importlib

    import gantrytau
    from gantrytau import Kinematics

    assert Kinematics is importlib.import_module("gantrytau.kinematics.api").Kinematics
    for name in gantrytau.__all__:
        assert getattr(gantrytau, name) is getattr(importlib.import_module(gantrytau.PUBLIC[name]), name), name
    assert set(gantrytau.__all__) <= set(dir(gantrytau))
