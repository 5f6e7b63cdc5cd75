"""Mesh files as convex parts: the convex hull, or CoACD's approximate convex decomposition.

Decompositions take seconds, so they are cached next to the mesh, in ``.grasp-cache/`` beside it
(or, where that folder cannot be written, in ``$GRASP_CACHE``, default ``~/.cache/grasp``): one file
per decomposition, named by the SHA-256 of the mesh file's bytes, the scale and the settings; a
second run with the same mesh and settings reads it instead of decomposing.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray
from grasp_cli.errors import InputError

log = logging.getLogger(__name__)


def cache_dirs(mesh: Path) -> list[Path]:
    """Where decompositions of ``mesh`` are looked for, and written (the first writable)."""
    user = Path(os.environ.get("GRASP_CACHE", Path.home() / ".cache" / "grasp")) / "coacd"
    return [mesh.parent / ".grasp-cache", user]


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_vertices_faces(path: Path, scale: float) -> tuple[FloatArray, Any]:
    """The mesh's vertices (scaled) and faces, through trimesh (scenes are merged)."""
    import trimesh

    try:
        loaded = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise InputError(f"cannot read the mesh {path}: {exc}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(f"{path} holds no triangles: give a mesh file (STL, OBJ, PLY, GLB)")
    return np.asarray(loaded.vertices, dtype=np.float64) * scale, np.asarray(loaded.faces)


def convex_pieces(
    path: Path, scale: float, decompose: bool, settings: dict[str, Any]
) -> list[FloatArray]:
    """Vertex sets of the convex pieces: one (the hull's) or the decomposition's (cached)."""
    vertices, faces = load_vertices_faces(path, scale)
    if not decompose:
        return [vertices]
    # The key leaves CoACD's version out on purpose: a shipped decomposition stays the geometry of
    # its scenario whatever CoACD a machine has.
    identity = {"mesh": file_digest(path), "scale": scale, **settings}
    key = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:24]
    name = f"{path.stem}.coacd-{key}.npz"
    for folder in cache_dirs(path):
        if (folder / name).is_file():
            with np.load(folder / name) as data:
                return [data[k] for k in sorted(data.files, key=int)]
    pieces = _coacd(vertices, faces, settings, path)
    for folder in cache_dirs(path):
        try:
            _save(folder / name, pieces)
            break
        except OSError:
            continue
    return pieces


def _coacd(
    vertices: FloatArray, faces: Any, settings: dict[str, Any], path: Path
) -> list[FloatArray]:
    try:
        import coacd
    except ImportError:  # pragma: no cover - a declared dependency
        raise InputError("convex decomposition needs CoACD: pip install coacd") from None
    coacd.set_log_level("error")
    log.info("decomposing %s with CoACD %s", path, settings)
    parts = coacd.run_coacd(
        coacd.Mesh(vertices, faces),
        threshold=settings["threshold"],
        max_convex_hull=settings["max_hulls"],
        preprocess_resolution=settings["resolution"],
        mcts_iterations=settings["iterations"],
        decimate=settings["max_vertices"] > 0,
        max_ch_vertex=max(settings["max_vertices"], 4),
        seed=settings["seed"],
    )
    pieces = [np.asarray(v, dtype=np.float64) for v, _ in parts]
    if not pieces:
        raise InputError(f"CoACD found no convex pieces in {path}; is the mesh closed?")
    return pieces


def _save(path: Path, pieces: list[FloatArray]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    arrays: dict[str, Any] = {str(i): p for i, p in enumerate(pieces)}
    np.savez(buffer, **arrays)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    os.chmod(tmp, 0o644)
    with os.fdopen(fd, "wb") as handle:
        handle.write(buffer.getvalue())
    os.replace(tmp, path)
