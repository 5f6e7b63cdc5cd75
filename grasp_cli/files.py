"""Files the tool writes: atomically (a reader never sees half a file), and deterministically
(the same input gives the same bytes): the JSON form and the numbers in it."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any


def number(x: float) -> float:
    """A plain float for JSON (full precision, so a saved grasp re-scores exactly); −0 becomes 0."""
    value = float(x)
    return 0.0 if value == 0 else value


_UMASK = os.umask(0)
os.umask(_UMASK)


def write_atomic(path: Path, content: str | bytes) -> None:
    """Write ``content`` to a temporary file beside ``path`` and rename it into place, so a
    reader (or an interruption) never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes it private; reports are ordinary files
    data = content.encode("utf-8") if isinstance(content, str) else content
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def json_text(document: Any, flat_below: int | None = None) -> str:
    """The JSON form of every file the tool writes: indented, UTF-8, a final newline.

    With ``flat_below`` = d, values nested d levels deep are written on one line each (one grasp
    per line in a plan): far quicker to write and to diff than a fully indented file, which
    Python's JSON encoder can only write in pure Python.
    """
    if flat_below is None:
        return json.dumps(document, indent=2, ensure_ascii=False) + "\n"
    return _indented(document, 0, flat_below) + "\n"


#: one encoder for every value written on one line (``json.dumps`` with an option makes a new
#: encoder per call)
_FLAT = json.JSONEncoder(ensure_ascii=False)


def _indented(value: Any, depth: int, flat_below: int) -> str:
    pad, inner = "  " * depth, "  " * (depth + 1)
    if depth >= flat_below or not isinstance(value, dict | list) or not value:
        return _FLAT.encode(value)
    if isinstance(value, dict):
        items = [
            f"{inner}{_FLAT.encode(k)}: {_indented(v, depth + 1, flat_below)}"
            for k, v in value.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    rows = [inner + _indented(v, depth + 1, flat_below) for v in value]
    return "[\n" + ",\n".join(rows) + "\n" + pad + "]"


def write_files(directory: Path, files: Mapping[str, tuple[str, str | bytes]]) -> dict[str, Path]:
    """Write already-rendered files (key -> (file name, text or bytes)) atomically; return
    their paths.

    Everything is rendered before the first write, so a failure leaves no file half-updated.
    """
    paths = {key: directory / name for key, (name, _) in files.items()}
    for key, (_, text) in files.items():
        write_atomic(paths[key], text)
    return paths
