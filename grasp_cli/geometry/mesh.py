"""Mesh files as convex parts: the convex hull, or CoACD's approximate convex decomposition.

Meshes come as users have them (scans and CAD exports of a million faces), so every piece is
bounded before it becomes a polytope part: a hull with more than ``max_vertices`` vertices is
replaced by the hull of that many of its vertices, rounded so that it contains the exact hull (a
collision-free grasp stays collision-free); the rounding, which bounds the Hausdorff distance
between the two, is reported. A mesh with more than ``max_faces`` faces is simplified (quadric
decimation) before
CoACD sees it, since CoACD's time grows faster than its input (2 s at 5k faces, 24 s at 20k).

CoACD runs in a child process: Ctrl-C and SIGTERM stop it within a second, and a progress line is
logged every few seconds (``grasp.progress``), for a terminal or a log file alike.

Decompositions are cached next to the mesh, in ``.grasp-cache/`` beside it (or, where that folder
cannot be written, in ``$GRASP_CACHE``, default ``~/.cache/grasp``): one file per decomposition,
named by the SHA-256 of the mesh file's bytes, the scale and the settings; a second run with the
same mesh and settings reads it instead of decomposing. Files are written whole or not at all.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import os
import signal
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from grasp_cli.arrays import FloatArray, IntArray, row_chunks
from grasp_cli.errors import InputError
from grasp_cli.files import write_atomic
from grasp_cli.geometry.parts import Hull, Polytope, hull_signed_distance, qhull
from grasp_cli.geometry.support_distance import fibonacci_directions
from grasp_cli.geometry.true_surface import FIDELITY, SurfaceError, TrueSurface, surface_error
from grasp_cli.geometry.union import UnionObject

log = logging.getLogger(__name__)
progress = logging.getLogger("grasp.progress")

#: a scaled mesh smaller than this across (in the scenario's length unit) is refused as degenerate,
#: and one larger than MAX_EXTENT (its squared distances would lose all precision, or overflow)
MIN_EXTENT = 1e-6
MAX_EXTENT = 1e9
#: seconds between progress lines while CoACD runs
PROGRESS_EVERY = 10.0


@dataclass(frozen=True)
class MeshReport:
    """What became of a mesh file: its size, the pieces, and what the bounds changed."""

    file: str
    faces: int
    pieces: int
    hull_vertices: int  # the most vertices of any piece's exact hull
    vertices: int  # the most vertices of any piece as used
    error: float  # the largest rounding of a reduced piece (it bounds the Hausdorff distance)
    simplified_faces: int | None = None  # the faces CoACD saw, when the mesh was simplified
    decomposition_seconds: float | None = None  # None: a hull, or read from the cache
    fidelity: float | None = None  # how close to the true surface the model is meant to be
    surface_error: SurfaceError | None = None  # how close it is
    closed: bool = True  # whether the mesh's triangles close a solid

    def entry(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "file": self.file,
            "faces": self.faces,
            "pieces": self.pieces,
            "hull_vertices": self.hull_vertices,
            "vertices": self.vertices,
            "reduction_error": self.error,
            "simplified_faces": self.simplified_faces,
        }
        if self.fidelity is not None:
            out["fidelity"] = self.fidelity
        if self.surface_error is not None:
            out["surface_error"] = {
                "outside": self.surface_error.outside,
                "inside": self.surface_error.inside,
            }
            out["closed"] = self.closed
        return out


def cache_dirs(mesh: Path) -> list[Path]:
    """Where decompositions of ``mesh`` are looked for, and written (the first writable)."""
    user = Path(os.environ.get("GRASP_CACHE", Path.home() / ".cache" / "grasp")) / "coacd"
    return [mesh.parent / ".grasp-cache", user]


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_vertices_faces(path: Path, scale: float) -> tuple[FloatArray, Any]:
    """The mesh's vertices (scaled) and faces, through trimesh (scenes are merged); every way a
    file can fail to be a solid's surface is an InputError that says which."""
    import trimesh

    if path.is_dir():
        raise InputError(f"{path} is a folder, not a mesh file: name the file (STL, OBJ, PLY, GLB)")
    try:
        with open(path, "rb"):
            pass
    except OSError as exc:
        raise InputError(f"cannot read the mesh {path}: {exc.strerror}") from None
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise InputError(f"cannot read the mesh {path}: {exc}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(
            f"{path} holds no triangles (an empty file, or a scene with no geometry): give a mesh "
            "file (STL, OBJ, PLY, GLB)"
        )
    raw = np.asarray(loaded.vertices, dtype=np.float64)
    bad = np.flatnonzero(~np.all(np.isfinite(raw), axis=1))
    if len(bad):
        x, y, z = raw[bad[0]]
        raise InputError(
            f"{path}: vertex {bad[0] + 1} of {len(raw)} is not finite ({x}, {y}, {z})"
            + (f", and {len(bad) - 1} more" if len(bad) > 1 else "")
            + "; fix or remove it in the file"
        )
    try:
        mesh = trimesh.Trimesh(raw, loaded.faces, process=True)
    except Exception as exc:  # bad face indices and the like
        raise InputError(f"{path}: not a valid triangle mesh: {exc}") from None
    vertices = np.asarray(mesh.vertices, dtype=np.float64) * scale
    extent = float(np.max(np.ptp(vertices, axis=0))) if len(vertices) else 0.0
    if not np.all(np.isfinite(vertices)) or not MIN_EXTENT <= extent <= MAX_EXTENT:
        raise InputError(
            f"{path} scaled by {scale:g} is {extent:.3g} across: too small (or too large) to be "
            "a solid; check the part's scale"
        )
    return vertices, np.asarray(mesh.faces)


def reduced_hull(
    points: FloatArray, max_vertices: int, hull: Hull | None = None
) -> tuple[FloatArray, int, float, Hull | None]:
    """The convex hull of ``points`` bounded to ``max_vertices`` vertices, and how far to round it
    so it contains the exact hull.

    A hull with more vertices is replaced by the hull of its support points in near-uniform
    directions (up to ``max_vertices`` of its own vertices), rounded by e, the largest distance of
    an exact hull vertex from it: the rounded hull contains the exact one (a collision-free grasp
    stays collision-free) and the Hausdorff distance between them is at most e.
    ``hull``: the points' hull when known (then Qhull need not run for a hull within bounds).
    returns the vertices (v, 3), the exact hull's vertex count, e (0: the hull as it is), and the
    hull of the returned vertices (None where it is not known)"""
    if hull is None:
        hull = _mesh_hull(points)
    exact = points[hull.vertices]
    if len(exact) <= max_vertices:
        return points, len(exact), 0.0, hull  # as given: the part computes the same hull
    chosen = _support_vertices(exact, max_vertices)
    inner = qhull(chosen)
    rounding = 0.0
    for rows in row_chunks(len(exact), len(inner.equations)):
        sd, _ = hull_signed_distance(exact[rows], inner.equations, chosen[inner.simplices])
        rounding = max(rounding, float(sd.max()))
    return chosen, len(exact), rounding, inner


def _mesh_hull(points: FloatArray) -> Hull:
    """Qhull's hull of a mesh's points; an InputError for points that span no volume."""
    if len(points) > 100_000:
        progress.info("computing the convex hull of %d vertices", len(points))
    try:
        return qhull(points)
    except InputError:
        raise InputError(
            "the mesh's vertices lie in a plane (or on a line): it has no volume"
        ) from None


def _support_vertices(vertices: FloatArray, count: int) -> FloatArray:
    """Up to ``count`` distinct vertices that are the farthest along near-uniform directions.
    returns (≤ count, 3)"""
    directions = count
    best = np.zeros(0, dtype=np.intp)
    while directions <= 8 * count:
        z = fibonacci_directions(directions)
        top = np.empty(directions, dtype=np.intp)
        for rows in row_chunks(directions, len(vertices)):
            top[rows] = np.argmax(z[rows] @ vertices.T, axis=1)
        found = np.unique(top)
        if len(found) > count:
            break
        best = found
        if len(found) == count:
            break
        directions += max(1, count - len(found))
    return vertices[best]


#: the vertex budgets a hull reduction tries, fewest first, when the count is not given
BUDGETS = (64, 128, 256, 512, 1024, 2048, 4096)


def fitted_hull(
    points: FloatArray, max_vertices: int | None, fidelity: float, hull: Hull | None = None
) -> tuple[FloatArray, int, float, Hull | None]:
    """:func:`reduced_hull` at ``max_vertices``, or (None) at the fewest of ``BUDGETS`` whose
    rounding is within ``fidelity`` (the last when none is)."""
    if max_vertices is not None:
        return reduced_hull(points, max_vertices, hull)
    if hull is None:  # once, for every budget
        hull = _mesh_hull(points)
    for budget in BUDGETS:
        found = reduced_hull(points, budget, hull)
        if found[2] <= fidelity:
            return found
    return found


def convex_pieces(
    path: Path,
    scale: float,
    decompose: bool,
    settings: dict[str, Any],
    max_vertices: int | None = None,
    fidelity: float = 0.0,
    mesh: tuple[FloatArray, Any] | None = None,
) -> tuple[list[tuple[FloatArray, float, Hull | None]], MeshReport]:
    """The convex pieces (the hull, or the decomposition's pieces, cached), each bounded to
    ``max_vertices`` vertices (None: the fewest whose rounding is within ``fidelity``):
    (vertices, rounding, their hull) per piece, and what was done. ``mesh``: the file's
    vertices (scaled) and faces, when already read."""
    simplified, seconds = None, None
    found = _cached(path, scale, settings) if decompose else None
    hulls: list[Hull | None]
    if found is not None:  # a cache that knows the mesh's size: the mesh need not be read
        raw, hulls, faces, simplified = found
    else:
        vertices, triangles = mesh if mesh is not None else load_vertices_faces(path, scale)
        faces = len(triangles)
        if not decompose:
            raw, hulls = [vertices], [None]
        else:
            raw, hulls, simplified, seconds = _decomposition(
                path, scale, vertices, triangles, settings
            )
    if decompose:  # the pieces grown to hold the mesh's own triangles
        if mesh is None:
            mesh = load_vertices_faces(path, scale)
        raw, hulls = contain_mesh(raw, hulls, mesh[0], np.asarray(mesh[1]))
    pieces, hull_counts, errors = [], [], []
    for piece, known in zip(raw, hulls, strict=True):
        try:
            reduced, count, error, hull = fitted_hull(piece, max_vertices, fidelity, known)
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None
        pieces.append((reduced, error, hull))
        hull_counts.append(count)
        errors.append(error)
    if max(errors) > 0:
        log.info(
            "%s: hulls of up to %d vertices reduced to %d, rounded by up to %.3g",
            path,
            max(hull_counts),
            max(len(p) for p, _, _ in pieces),
            max(errors),
        )
    report = MeshReport(
        str(path),
        faces,
        len(pieces),
        max(hull_counts),
        max(min(len(p), n) for (p, _, _), n in zip(pieces, hull_counts, strict=True)),
        max(errors),
        simplified,
        seconds,
    )
    return pieces, report


def contain_mesh(
    pieces: list[FloatArray], hulls: list[Hull | None], vertices: FloatArray, faces: IntArray
) -> tuple[list[FloatArray], list[Hull | None]]:
    """The pieces grown so that their union holds every triangle of the mesh: each triangle
    goes to the piece its centroid is deepest in (or nearest, by the farthest facet plane), and
    a triangle not inside that piece adds its corners to it (a convex piece holding a triangle's
    corners holds the triangle). A flat piece (CoACD may cut one off) is dropped: it holds no
    volume, and its triangles go to the other pieces. A decomposition's pieces are hulls of a
    remeshed, simplified mesh and cut into the true one; grown, a link that clears them clears
    the mesh.

    pieces : vertices (k_i, 3) of each piece; hulls : their Qhull hulls (None where unknown)
    vertices (V, 3), faces (F, 3) -> the grown pieces and their hulls (None where they grew)"""
    kept, known = [], []
    for k, (piece, hull) in enumerate(zip(pieces, hulls, strict=True)):
        try:
            known.append(hull if hull is not None else qhull(piece))
        except InputError:  # a flat piece holds nothing: its triangles go to the others
            log.debug("decomposition piece %d is flat (%d vertices): dropped", k, len(piece))
            continue
        kept.append(k)
    if not kept:
        raise InputError(
            "every piece of the decomposition is flat, so the mesh encloses no volume: give the "
            "mesh of a solid, or use convex: hull"
        )
    pieces, hulls = [pieces[k] for k in kept], [hulls[k] for k in kept]
    triangles = vertices[faces]
    centroids = triangles.mean(axis=1)
    depth = np.stack([_plane_value(centroids, h.equations) for h in known])  # (k, F)
    owner = np.argmin(depth, axis=0)
    size = float(np.ptp(vertices, axis=0).max())
    out, out_hulls = list(pieces), list(hulls)
    for k, hull in enumerate(known):
        mine = np.flatnonzero(owner == k)
        if not len(mine):
            continue
        corners = faces[mine].ravel()
        outside = _plane_value(vertices[corners], hull.equations) > 1e-12 * size
        if outside.any():
            added = vertices[np.unique(corners[outside])]
            out[k] = np.vstack([pieces[k], added])
            out_hulls[k] = None
    return out, out_hulls


def _plane_value(points: FloatArray, planes: FloatArray) -> FloatArray:
    """The largest facet-plane value of each point (≤ 0 inside the hull). (n,)"""
    out = np.empty(len(points))
    for rows in row_chunks(len(points), len(planes)):
        out[rows] = np.max(points[rows] @ planes[:, :3].T + planes[:, 3], axis=1)
    return out


def _cache_name(
    path: Path, digest: str, scale: float, settings: dict[str, Any], simplify: bool
) -> str:
    """The cache file's name. The key leaves CoACD's version out on purpose: a shipped
    decomposition stays the geometry of its scenario whatever CoACD a machine has.
    ``max_faces`` enters only when it acts, so decompositions of meshes below it keep their
    keys."""
    core = {k: v for k, v in settings.items() if k != "max_faces"}
    identity = {"mesh": digest, "scale": scale, **core}
    if simplify:
        identity["max_faces"] = int(settings["max_faces"])
    key = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:24]
    return f"{path.stem}.coacd-{key}.npz"


def _read(path: Path) -> tuple[list[FloatArray], list[Hull | None], int | None, int | None] | None:
    """A cache file: the pieces, their hulls (None where the file does not hold them), and
    (when it records them) the mesh's faces and the faces CoACD saw after simplifying (-1: not
    simplified). None, with a warning, for a file that is damaged (it is then made again)."""
    try:
        with np.load(path) as data:
            names = sorted((f for f in data.files if f.isdigit()), key=int)
            pieces = [np.asarray(data[k], dtype=np.float64) for k in names]
            hulls: list[Hull | None] = [
                Hull(data[f"v{k}"], data[f"s{k}"], data[f"e{k}"]) if f"s{k}" in data.files else None
                for k in names
            ]
            faces = int(data["faces"]) if "faces" in data.files else None
            seen = int(data["simplified"]) if "simplified" in data.files else None
        if not pieces or not all(_usable(p, h) for p, h in zip(pieces, hulls, strict=True)):
            raise ValueError("pieces or hulls out of shape")
    except Exception as exc:  # a truncated, foreign or edited file: decompose again
        log.warning("ignoring the damaged decomposition cache %s (%s)", path, exc)
        return None
    return pieces, hulls, faces, seen


def _usable(piece: FloatArray, hull: Hull | None) -> bool:
    """Whether a cached piece (and its hull) can be what the cache says it is."""
    if piece.ndim != 2 or piece.shape[1] != 3 or len(piece) < 4 or not np.isfinite(piece).all():
        return False
    if hull is None:
        return True
    v, t, e = (np.asarray(x) for x in (hull.vertices, hull.simplices, hull.equations))
    return bool(
        v.ndim == 1 and t.ndim == 2 and t.shape[1] == 3 and e.shape == (len(t), 4)
        and v.dtype.kind == "i" and t.dtype.kind == "i" and len(t) >= 4
        and v.min() >= 0 and v.max() < len(piece) and t.min() >= 0 and t.max() < len(piece)
        and np.isfinite(e).all()
    )  # fmt: skip


def _with_hulls(
    path: Path, pieces: list[FloatArray], hulls: list[Hull | None], faces: int, seen: int
) -> list[Hull | None]:
    """The pieces' hulls; a file that lacks them (or the face count) is rewritten with them,
    same pieces, so later runs need neither Qhull nor the mesh (a read-only cache still
    serves)."""
    if all(h is not None for h in hulls):
        return hulls
    try:
        known: list[Hull | None] = [
            h if h is not None else qhull(p) for p, h in zip(pieces, hulls, strict=True)
        ]
    except InputError:
        return hulls  # reduced_hull says what is wrong with the piece
    with contextlib.suppress(OSError):
        _save(path, pieces, faces, seen, known)
    return known


def _cached(
    path: Path, scale: float, settings: dict[str, Any]
) -> tuple[list[FloatArray], list[Hull | None], int, int | None] | None:
    """A cached decomposition found without reading the mesh (the cache records its face count
    and settles which key applies), else None."""
    if not path.is_file():
        return None
    max_faces = int(settings.get("max_faces", 0))
    digest = file_digest(path)
    for simplify in (False, True) if max_faces > 0 else (False,):
        name = _cache_name(path, digest, scale, settings, simplify)
        for folder in cache_dirs(path):
            if not (folder / name).is_file():
                continue
            found = _read(folder / name)
            if found is None:
                continue  # damaged: read the mesh, decompose again, and replace the file
            pieces, hulls, faces, seen = found
            if faces is None or simplify != (0 < max_faces < faces):
                continue  # an older file, or one made under another rule: read the mesh
            hulls = _with_hulls(folder / name, pieces, hulls, faces, -1 if seen is None else seen)
            return pieces, hulls, faces, (None if seen is None or seen < 0 else seen)
    return None


def _decomposition(
    path: Path, scale: float, vertices: FloatArray, faces: Any, settings: dict[str, Any]
) -> tuple[list[FloatArray], list[Hull | None], int | None, float | None]:
    """The cached decomposition, or a new one (simplified first when the mesh is large).
    returns the pieces, their hulls, the face count CoACD saw when simplified, and its seconds
    (None cached)"""
    max_faces = int(settings.get("max_faces", 0))
    simplify = 0 < max_faces < len(faces)
    name = _cache_name(path, file_digest(path), scale, settings, simplify)
    for folder in cache_dirs(path):
        cached = _read(folder / name) if (folder / name).is_file() else None
        if cached is not None:
            # an older file learns the mesh's size (and the pieces' hulls) here
            pieces, hulls, _, _ = cached
            seen = max_faces if simplify else -1
            hulls = _with_hulls(folder / name, pieces, hulls, len(faces), seen)
            return pieces, hulls, (max_faces if simplify else None), None
    total = len(faces)
    seen = total
    if simplify:
        vertices, faces = simplified(vertices, faces, max_faces)
        seen = len(faces)
    started = time.perf_counter()
    pieces = _coacd_in_child(vertices, faces, settings, path, seen)
    seconds = time.perf_counter() - started
    found: list[Hull | None] = []
    for piece in pieces:
        try:
            found.append(qhull(piece))
        except InputError:
            found.append(None)  # reduced_hull says what is wrong with the piece
    for folder in cache_dirs(path):
        try:
            _save(folder / name, pieces, total, seen if simplify else -1, found)
            break
        except OSError:
            continue
    return pieces, found, (seen if simplify else None), seconds


def simplified(
    vertices: FloatArray, faces: Any, max_faces: int, purpose: str = "before decomposing"
) -> tuple[FloatArray, Any]:
    """Quadric decimation to ``max_faces`` faces (fast-simplification, through trimesh); the
    progress line says what for (``purpose``)."""
    import trimesh

    progress.info("simplifying %d faces to %d %s", len(faces), max_faces, purpose)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    small = mesh.simplify_quadric_decimation(face_count=max_faces)
    return np.asarray(small.vertices, dtype=np.float64), np.asarray(small.faces)


def _coacd_in_child(
    vertices: FloatArray, faces: Any, settings: dict[str, Any], path: Path, count: int
) -> list[FloatArray]:
    """CoACD in a child process, watched: a progress line every PROGRESS_EVERY seconds, and the
    child killed if this process is interrupted (CoACD itself cannot be)."""
    import multiprocessing

    progress.info("decomposing %s (%d faces) with CoACD", path.name, count)
    started = time.monotonic()
    if multiprocessing.current_process().daemon:
        # a daemonic process (a Dask worker by default) may not start children: CoACD runs here,
        # and the worker's nanny is what stops it
        try:
            found = _run_coacd(vertices, faces, settings)
        except Exception as exc:
            raise InputError(f"CoACD failed on {path}: {type(exc).__name__}: {exc}") from None
        pieces = _checked(found, path)
        progress.info("decomposed %s in %.1f s (cached)", path.name, time.monotonic() - started)
        return pieces
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(
        target=_coacd_child, args=(send, vertices, faces, settings), daemon=True
    )
    child.start()
    send.close()
    try:
        last = started
        while not receive.poll(0.2):
            if not child.is_alive() and not receive.poll(0.0):
                raise InputError(
                    f"CoACD stopped without a result on {path} (exit code {child.exitcode}); "
                    "try convex: hull, or other decomposition settings"
                )
            now = time.monotonic()
            if now - last >= PROGRESS_EVERY:
                progress.info("decomposing %s: %.0f s so far", path.name, now - started)
                last = now
        status, result = receive.recv()
    finally:
        if child.is_alive():
            child.terminate()
            child.join(1.0)
            if child.is_alive():
                child.kill()
        child.join()
        receive.close()
    if status != "ok":
        raise InputError(f"CoACD failed on {path}: {result}")
    pieces = _checked(result, path)
    progress.info(
        "decomposed %s into %d pieces in %.1f s (cached)",
        path.name,
        len(pieces),
        time.monotonic() - started,
    )
    return pieces


def _checked(pieces: list[FloatArray], path: Path) -> list[FloatArray]:
    if not pieces:
        raise InputError(f"CoACD found no convex pieces in {path}; is the mesh closed?")
    return [np.asarray(v, dtype=np.float64) for v in pieces]


def _coacd_child(send: Any, vertices: FloatArray, faces: Any, settings: dict[str, Any]) -> None:
    """The child's work: run CoACD, send back ("ok", pieces) or ("error", message)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides; it kills us on Ctrl-C
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        send.send(("ok", _run_coacd(vertices, faces, settings)))
    except Exception as exc:  # anything CoACD raises goes back as a message
        send.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        send.close()


def _run_coacd(vertices: FloatArray, faces: Any, settings: dict[str, Any]) -> list[FloatArray]:
    """CoACD's pieces (their vertices) with the scenario's settings."""
    import coacd

    coacd.set_log_level("error")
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
    return [np.asarray(v, dtype=np.float64) for v, _ in parts]


def _save(
    path: Path, pieces: list[FloatArray], faces: int, simplified: int, hulls: list[Hull | None]
) -> None:
    """The pieces and their hulls, with the mesh's face count and what CoACD saw (-1: the mesh
    as it is), so a later run can use the file without reading the mesh or running Qhull."""
    arrays: dict[str, Any] = {str(i): p for i, p in enumerate(pieces)}
    for i, hull in enumerate(hulls):
        if hull is not None:
            arrays |= {f"v{i}": hull.vertices, f"s{i}": hull.simplices, f"e{i}": hull.equations}
    arrays |= {"faces": np.array(faces), "simplified": np.array(simplified)}
    _write_npz(path, arrays)


#: the planning model cache's format; a change of what is stored or how it is made bumps it
MODEL_FORMAT = 1


@dataclass(frozen=True)
class MeshModel:
    """A mesh part as the planner uses it, in the mesh file's frame (scaled): the convex pieces
    (vertices, rounding, hull), the file's own triangles (the true surface), and the report."""

    pieces: list[tuple[FloatArray, float, Hull | None]]
    surface: TrueSurface  # the mesh's own triangles, in the file's frame (scaled)
    report: MeshReport

    @property
    def vertices(self) -> FloatArray:
        """(V, 3)"""
        return self.surface.vertices

    @property
    def faces(self) -> IntArray:
        """(F, 3)"""
        return self.surface.faces


def mesh_model(
    path: Path,
    scale: float,
    decompose: bool,
    settings: dict[str, Any],
    max_vertices: int | None,
    fidelity: float | None,
    extension: float = 0.0,
) -> MeshModel:
    """The planning model of a mesh part: its hull or decomposition, grown to hold the mesh's
    triangles, each piece bounded to ``max_vertices`` (None: the fewest within the fidelity),
    and how far the model lies from the triangles (:func:`surface_error`). ``fidelity`` None is
    FIDELITY × the diagonal of the mesh's bounding box. Cached beside the mesh with the
    decomposition (same folders), keyed by the file's content and every setting, so a second
    run reads one file: no mesh, no Qhull, no sampling."""
    digest = file_digest(path) if path.is_file() else ""
    identity = {
        "model": MODEL_FORMAT, "mesh": digest, "scale": scale, "decompose": decompose,
        "settings": settings if decompose else None, "max_vertices": max_vertices,
        "fidelity": fidelity, "extension": extension,
    }  # fmt: skip
    key = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:24]
    name = f"{path.stem}.model-{key}.npz"
    for folder in cache_dirs(path):
        if (folder / name).is_file():
            found = _read_model(folder / name)
            if found is not None:
                return found
    vertices, faces = load_vertices_faces(path, scale)
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    target = fidelity if fidelity is not None else FIDELITY * size
    pieces, report = convex_pieces(
        path, scale, decompose, settings, max_vertices, target, (vertices, faces)
    )
    surface = TrueSurface(str(path), vertices, np.asarray(faces, dtype=np.intp))
    model = MeshModel(pieces, surface, report)
    model = replace(model, report=_with_surface_error(model, target, extension))
    for folder in cache_dirs(path):
        try:
            _save_model(folder / name, model)
            break
        except OSError:
            continue
    return model


def _with_surface_error(model: MeshModel, fidelity: float, extension: float) -> MeshReport:
    """The report with the model's distance from the mesh's own triangles."""
    parts = [
        Polytope(name=str(k), vertices=v, hull=h, extension=extension + grow)
        for k, (v, grow, h) in enumerate(model.pieces)
    ]
    surface = model.surface
    error = surface_error(surface, UnionObject(tuple(parts)), parts, extension)
    return replace(model.report, fidelity=fidelity, surface_error=error, closed=surface.closed)


def _save_model(path: Path, model: MeshModel) -> None:
    """The model as one file (written whole or not at all)."""
    arrays: dict[str, Any] = {"vertices": model.vertices, "faces": model.faces}
    for i, (v, grow, hull) in enumerate(model.pieces):
        known = hull if hull is not None else qhull(v)
        arrays |= {
            f"p{i}": v, f"r{i}": np.array(grow),
            f"v{i}": known.vertices, f"s{i}": known.simplices, f"e{i}": known.equations,
        }  # fmt: skip
    r = model.report
    facts = {
        "file": r.file, "faces": r.faces, "pieces": r.pieces, "hull_vertices": r.hull_vertices,
        "vertices": r.vertices, "error": r.error, "simplified_faces": r.simplified_faces,
        "fidelity": r.fidelity, "closed": r.closed,
        "surface_error": None if r.surface_error is None
        else [r.surface_error.outside, r.surface_error.inside],
    }  # fmt: skip
    arrays["report"] = np.array(json.dumps(facts, sort_keys=True))
    _write_npz(path, arrays)


def _read_model(path: Path) -> MeshModel | None:
    """A cached model, or None (with a warning) for a damaged file (it is made again)."""
    try:
        with np.load(path) as data:
            facts = json.loads(str(data["report"]))
            count = int(facts["pieces"])
            pieces: list[tuple[FloatArray, float, Hull | None]] = []
            for i in range(count):
                v = np.asarray(data[f"p{i}"], dtype=np.float64)
                hull = Hull(data[f"v{i}"], data[f"s{i}"], data[f"e{i}"])
                if not _usable(v, hull):
                    raise ValueError(f"piece {i} out of shape")
                pieces.append((v, float(data[f"r{i}"]), hull))
            vertices = np.asarray(data["vertices"], dtype=np.float64)
            faces = np.asarray(data["faces"], dtype=np.intp)
        if vertices.ndim != 2 or faces.ndim != 2 or faces.max() >= len(vertices):
            raise ValueError("mesh out of shape")
        error = facts["surface_error"]
        report = MeshReport(
            facts["file"], int(facts["faces"]), count, int(facts["hull_vertices"]),
            int(facts["vertices"]), float(facts["error"]), facts["simplified_faces"], None,
            facts["fidelity"], None if error is None else SurfaceError(*error),
            bool(facts["closed"]),
        )  # fmt: skip
    except Exception as exc:  # a truncated, foreign or edited file: make the model again
        log.warning("ignoring the damaged model cache %s (%s)", path, exc)
        return None
    return MeshModel(pieces, TrueSurface(str(path), vertices, faces), report)


def _write_npz(path: Path, arrays: dict[str, Any]) -> None:
    """Arrays as an .npz file, written whole or not at all."""
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_atomic(path, buffer.getvalue())
