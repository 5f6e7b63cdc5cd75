"""Read input files' text, and YAML while remembering where each value came from (line and
column), for error messages."""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Any

import yaml

from grasp_cli.errors import FileError, ScenarioError

Path = tuple[str | int, ...]
Marks = dict[Path, tuple[int, int]]


def read_text(path: str | FilePath, error: type[FileError] = ScenarioError) -> str:
    """An input file's text (UTF-8); a file that cannot be read, or is not UTF-8 text, is
    ``error`` naming the file.

    Raises:
        FileError: (as ``error``) if the file cannot be read or decoded.
    """
    source = str(path)
    try:
        return FilePath(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise error(source, [f"{source}: cannot read the file: {exc.strerror}"]) from None
    except UnicodeDecodeError as exc:
        problem = (
            f"{source}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset "
            f"{exc.start}): save it as UTF-8 (plain text)"
        )
        raise error(source, [problem]) from None


def load_yaml_with_marks(
    text: str, source: str, error: type[FileError] = ScenarioError
) -> tuple[Any, Marks]:
    """Parse ``text``; return the data and a map from each value's path to its 1-based (line, col).

    Duplicate keys are an error (PyYAML would silently keep the last one).
    """
    node = _compose(text, source, error)
    if node is None:
        raise error(source, [f"{source}: the file is empty"])
    _check_shape(node, source, error)
    marks: Marks = {}
    problems: list[str] = []
    constructor = yaml.SafeLoader("")
    try:
        data = _build(node, (), marks, problems, source, constructor)
    except yaml.MarkedYAMLError as exc:  # a tag the safe constructor does not know
        mark = exc.problem_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = f"{where}: {exc.problem}: these files take plain values; remove the tag"
        raise error(source, [problem]) from None
    if problems:
        raise error(source, problems)
    return data, marks


#: values nest no deeper than this in an input file (a scenario nests about ten levels deep)
MAX_DEPTH = 100
#: aliases may repeat values, but not add more than this many to the file's own
MAX_EXPANSION = 1_000_000


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return list(node.value) if isinstance(node, yaml.SequenceNode) else []


def _check_shape(root: yaml.Node, source: str, error: type[FileError]) -> None:
    """Refuse what building the values would not survive, before it starts: an alias inside
    the value it names (it would never end), nesting deeper than :data:`MAX_DEPTH`, or aliases
    that repeat more than :data:`MAX_EXPANSION` values (a "billion laughs" file).

    Raises:
        FileError: (as ``error``) naming the line of the value at fault.
    """

    def refuse(node: yaml.Node, why: str) -> None:
        line, col = node.start_mark.line + 1, node.start_mark.column + 1
        raise error(source, [f"{source}:{line}:{col}: {why}"])

    size: dict[int, int] = {}  # values each node stands for, aliases expanded
    open_: set[int] = set()  # the current node and the nodes it lies in
    stack: list[tuple[yaml.Node, int, bool]] = [(root, 1, False)]
    while stack:
        node, depth, closing = stack.pop()
        if closing:
            open_.discard(id(node))
            size[id(node)] = 1 + sum(size[id(c)] for c in _children(node))
            continue
        if id(node) in size:
            continue
        if depth > MAX_DEPTH:
            refuse(node, f"values are nested more than {MAX_DEPTH} levels deep")
        open_.add(id(node))
        stack.append((node, depth, True))
        for child in _children(node):
            if id(child) in open_:
                refuse(child, "an alias refers to a value it lies inside (it would never end)")
            stack.append((child, depth + 1, False))
    if size[id(root)] - len(size) > MAX_EXPANSION:
        refuse(root, f"its aliases repeat {size[id(root)] - len(size):,} values, more than "
               f"{MAX_EXPANSION:,}: write the values out, or use fewer aliases")  # fmt: skip


#: libyaml's parser where PyYAML was built with it: the same nodes and marks, some 15 times
#: faster than PyYAML's own (10 ms of the bulb's start-up)
FAST_LOADER: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _compose(text: str, source: str, error: type[FileError]) -> yaml.Node | None:
    """The document's node tree. Text that libyaml refuses is parsed again by PyYAML's own
    parser, whose messages name the character at fault, for the error (or the tree, should
    the two parsers differ on it)."""
    try:
        return yaml.compose(text, Loader=FAST_LOADER)
    except yaml.YAMLError as exc:
        refused = exc
    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        refused = exc
    except RecursionError:  # nested past Python's stack, which libyaml refused already
        pass
    mark = getattr(refused, "problem_mark", None)
    where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
    problem = getattr(refused, "problem", None) or str(refused)
    raise error(source, [f"{where}: YAML syntax error: {problem}"]) from None


def _build(
    node: yaml.Node,
    path: Path,
    marks: Marks,
    problems: list[str],
    source: str,
    constructor: yaml.SafeLoader,
) -> Any:
    marks[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = constructor.construct_object(key_node)
            if not isinstance(key, str | int):
                line = key_node.start_mark.line + 1
                problems.append(f"{source}:{line}: keys must be plain names, got {key!r}")
                continue
            if key in out:
                line = key_node.start_mark.line + 1
                problems.append(f"{source}:{line}: duplicate key {key!r}")
                continue
            out[key] = _build(value_node, (*path, key), marks, problems, source, constructor)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [
            _build(child, (*path, i), marks, problems, source, constructor)
            for i, child in enumerate(node.value)
        ]
    return constructor.construct_object(node)
