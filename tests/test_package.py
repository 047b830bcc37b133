"""The auvsim package's shape: no import cycle between its modules, nothing
that edits ``sys.path`` or loads a module from a file path, and the layers
importing only downwards (definitions and core never import the runners,
analysis or outputs)."""

from __future__ import annotations

import ast
from pathlib import Path

from auvsim.paths import repo_root

PACKAGE = repo_root() / "scripts" / "auvsim"

#: Modules that must not import the higher layers (runners, analysis, outputs, command lines).
LOWER_LAYERS: tuple[str, ...] = (
    "angles",
    "paths",
    "profiles",
    "slave",
    "connection_map",
    "cosim",
    "paper",
    "strategies",
    "scenarios",
    "metrics",
)
HIGHER_LAYERS: tuple[str, ...] = (
    "runners",
    "analysis",
    "report",
    "figures",
    "export",
    "manoeuvre_report",
    "montecarlo",
    "cli",
)


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    """The auvsim modules `path` imports at module level (relative or absolute)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found: set[str] = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("auvsim"):
                found.add(target)
                found.update(f"{target}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("auvsim"))
    return found


def graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: {m for m in imports(path) if m in modules and m != name} for name, path in modules.items()}


def test_no_import_cycle() -> None:
    edges = graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for target in sorted(edges[node]):
            # A package's __init__ importing its own submodules is not a cycle back to it.
            if node.startswith(target + "."):
                continue
            if state.get(target) == 1:
                cycle = stack[stack.index(target) :] + [target]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if target not in state:
                visit(target)
        stack.pop()
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node)


def test_lower_layers_do_not_import_higher_ones() -> None:
    edges = graph()
    for low in LOWER_LAYERS:
        for target in edges[f"auvsim.{low}"]:
            if target == "auvsim":  # `from . import x`: the package itself, its modules are listed too
                continue
            layer = target.split(".")[1]
            assert layer not in HIGHER_LAYERS, f"auvsim.{low} imports {target}"


def test_nothing_edits_sys_path_or_loads_modules_from_files() -> None:
    offenders = []
    for folder in ("scripts", "tests", "interop"):
        for path in (repo_root() / folder).rglob("*.py"):
            if path == Path(__file__):
                continue
            text = path.read_text()
            for needle in ("sys.path.insert", "sys.path.append", "spec_from_file_location"):
                if needle in text:
                    offenders.append(f"{path.relative_to(repo_root())}: {needle}")
    assert not offenders, offenders
