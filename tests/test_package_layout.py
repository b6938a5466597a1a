"""The Python package reads as the data flow: every module sits in one stage,
imports only from its own stage or the stages before it, and no two modules
import each other, directly or round a longer circle (lazy imports inside
functions count: they run too; those for type annotations only do not)."""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import liggfoam

# The stages, lowest first: the one place their order is written.
STAGES = ("base", "models", "coupling", "inputs", "runs", "analysis", "bench", "batch", "cli")
PACKAGE_DIR = Path(liggfoam.__file__).parent


def all_modules() -> list[str]:
    return sorted(info.name for info in pkgutil.walk_packages([str(PACKAGE_DIR)], "liggfoam."))


def stage_of(module: str) -> str | None:
    """'liggfoam.runs.launch' -> 'runs'; the top-level cli is its own stage."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in STAGES else None


def imported_modules(module: str, source: str, is_package: bool) -> set[str]:
    """The toolkit's modules `source` imports anywhere in it, absolute names."""
    package = module if is_package else module.rsplit(".", 1)[0]
    tree = ast.parse(source)
    for_annotations = {id(inner) for node in ast.walk(tree)
                       if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING"
                       for inner in ast.walk(node)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in for_annotations:
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.startswith("liggfoam.")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("liggfoam"):
                continue
            for alias in node.names:  # 'from pkg import module' names a module
                candidate = f"{target}.{alias.name}"
                found.add(candidate if candidate in _MODULES else target)
    found.discard("liggfoam")  # the package itself (its version)
    return found


_MODULES = set(all_modules())


def import_graph() -> dict[str, set[str]]:
    graph = {}
    for module in sorted(_MODULES):
        spec = importlib.util.find_spec(module)
        source = Path(spec.origin).read_text()
        graph[module] = imported_modules(module, source, spec.submodule_search_locations is not None)
    return graph


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    wrong = []
    for module, targets in graph.items():
        for target in targets:
            here, there = stage_of(module), stage_of(target)
            if here is None or there is None:
                continue  # the package's own __init__, reported by test_every_module_has_a_stage
            if STAGES.index(there) > STAGES.index(here):
                wrong.append(f"{module} ({here}) imports {target} ({there})")
    return sorted(wrong)


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Each circle once, as found by a depth-first walk."""
    circles, state = [], {}

    def walk(node, trail):
        state[node] = "open"
        for target in sorted(graph.get(node, ())):
            if state.get(target) == "open":
                circles.append(trail[trail.index(target):] + [target])
            elif target not in state:
                walk(target, trail + [target])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            walk(module, [module])
    return circles


def test_every_module_imports():
    for module in sorted(_MODULES):
        importlib.import_module(module)


def test_every_module_has_a_stage():
    flat = [m for m in sorted(_MODULES) if stage_of(m) is None]
    assert flat == [], f"modules outside the stages {STAGES}: {flat}"


def test_no_module_imports_from_a_later_stage():
    assert upward_imports(import_graph()) == []


def test_no_import_circle():
    assert import_circles(import_graph()) == []


def test_the_checks_catch_what_they_guard_against():
    # An upward import and a circle, made up: both are reported.
    graph = {"liggfoam.runs.launch": {"liggfoam.analysis.report", "liggfoam.runs.resume"},
             "liggfoam.runs.resume": {"liggfoam.runs.launch"}, "liggfoam.analysis.report": set()}
    assert upward_imports(graph) == ["liggfoam.runs.launch (runs) imports liggfoam.analysis.report (analysis)"]
    assert import_circles(graph) == [["liggfoam.runs.launch", "liggfoam.runs.resume", "liggfoam.runs.launch"]]
    # Relative and lazy imports are resolved to the modules they name.
    source = ("from typing import TYPE_CHECKING\nfrom ..analysis import report\nif TYPE_CHECKING:\n"
              "    from .case import RunCase\ndef f():\n    from .resume import resume\n")
    assert imported_modules("liggfoam.runs.launch", source, False) == {"liggfoam.analysis.report",
                                                                        "liggfoam.runs.resume"}


@pytest.mark.parametrize("name, home", [("kernels", "liggfoam.models.kernels"),
                                        ("protocol", "liggfoam.coupling.protocol"),
                                        ("peers", "liggfoam.coupling.peers")])
def test_the_documented_entry_points_import_as_before(name, home):
    # 'from liggfoam import kernels' is how the cross-checks begin
    module = getattr(importlib.import_module("liggfoam"), name)
    assert module.__name__ == home


#: The longest a function may be, in lines; a longer one says why in the
#: comment above it ("on purpose").
LONGEST_FUNCTION = 100


def test_no_python_function_is_longer_than_the_limit():
    long = []
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > LONGEST_FUNCTION:
                    long.append(f"{path.relative_to(PACKAGE_DIR)}: {node.name}, {lines} lines")
    assert not long, long


def _cpp_functions(text: str):
    """(first line, name, length) of each function defined at file scope: a
    line at column 0 with a '(' whose body opens within a few lines."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        head = line[:1].isalpha() and "(" in line and not line.rstrip().endswith(";") and not line.startswith(
            ("namespace", "using", "class", "struct", "template", "static constexpr", "typedef", "enum"))
        opening = next((j for j in range(i, min(i + 15, len(lines)))
                        if lines[j].startswith("{") or lines[j].rstrip().endswith("{")), None) if head else None
        if opening is None:
            i += 1
            continue
        depth, k = 0, opening
        while k < len(lines):
            depth += lines[k].count("{") - lines[k].count("}")
            if depth <= 0 and "{" in "".join(lines[opening:k + 1]):
                break
            k += 1
        yield i, line.split("(")[0].split()[-1], k - i + 1
        i = k + 1


def test_no_solver_or_plugin_function_is_longer_than_the_limit():
    root = PACKAGE_DIR.parents[1]
    sources = [*(root / "liggghts_plugin" / "src").glob("*.cpp"),
               *(p for p in (root / "openfoam_solver").rglob("*.C") if "lnInclude" not in p.parts)]
    long = []
    for path in sorted(sources):
        lines = path.read_text().split("\n")
        for first, name, length in _cpp_functions("\n".join(lines)):
            above = "\n".join(lines[max(0, first - 4):first])
            if length > LONGEST_FUNCTION and "on purpose" not in above:
                long.append(f"{path.relative_to(root)}: {name}, {length} lines")
    assert not long, long
    assert len(sources) > 20
