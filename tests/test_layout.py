"""The package's layout, measured from its own imports: no import circle, and every import points
down the floors of the pipeline (a room may use the rooms below it, never one above).

Every ``import`` counts, also those inside functions: an import put off to a call to dodge a
circle is still a circle.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "grasp_cli"

#: the rooms (a folder, or a module of its own), bottom floor first
FLOORS: tuple[frozenset[str], ...] = tuple(
    frozenset(floor.split())
    for floor in (
        "grasp_cli errors tolerances parallel files sizes progress",  # no grasp_cli import
        "arrays",  # array types, chunked row blocks
        "roots",  # many scalar roots at once
        "model",  # the files a user writes: scenario, grasps, expressions
        "geometry",  # convex parts, signed distances, meshes
        "hand",  # finger chains, URDF hands, link collisions
        "search",  # palm placements, contacts settled, the feasible grasps
        "quality",  # contacts, friction, the LP and cone programs, the optimum, metrics
        "planning",  # the problem from a scenario, robustness, the whole plan
        "report comparison export",  # plan.json, grasps.csv, score.json; two plans compared;
        # the formats peers read
        "sim picture batch viewer",  # the physics check, pictures, the page, many objects
        "terminal",  # progress bars and tables
        "commands",  # one module per command, the whole work of it
        "options help_text api",  # the command line's options and their help, the help as
        # prose; the commands' work as Python functions
        "cli",  # option parsing
        "__main__",
    )
)


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def _imports(modules: dict[str, Path]) -> dict[str, set[str]]:
    """module -> the package's modules it imports (a package's ``__init__`` counts as the
    package)."""
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.add(sub if sub in modules else base)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


GRAPH = _imports(_modules())


def test_no_import_circle() -> None:
    assert _circles(GRAPH) == []


def test_every_room_has_a_floor() -> None:
    rooms = {_room(m) for m in GRAPH}
    placed = set().union(*FLOORS)
    assert rooms - placed == set(), "add the new room to FLOORS"
    assert placed - rooms == set(), "FLOORS names a room that is gone"


def test_imports_point_down() -> None:
    floor = {room: k for k, rooms in enumerate(FLOORS) for room in rooms}
    upward = sorted(
        f"{m} -> {t}"
        for m, targets in GRAPH.items()
        for t in targets
        if _room(m) != _room(t) and floor[_room(t)] >= floor[_room(m)]
    )
    assert upward == []


def test_the_graph_is_read() -> None:
    """The measurement itself: known edges are seen (a function-local import among them)."""
    assert "grasp_cli.model.scenario" in GRAPH["grasp_cli.planning.problem"]
    assert "grasp_cli.commands.plan" in GRAPH["grasp_cli.cli"]
    assert len(GRAPH) > 60


def test_cli_only_parses() -> None:
    assert len((PACKAGE / "cli.py").read_text().splitlines()) < 300
