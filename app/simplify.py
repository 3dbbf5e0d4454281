"""Display meshes light enough to drag: a robot's visual meshes simplified once, cached on disk.

The Panda's visual meshes are ~135k triangles and the UR5's ~96k; in Chromium's software
WebGL that is about a second per frame (bench/RESULTS.md). :func:`simplify_parts` brings a
robot to at most :data:`DISPLAY_TRIANGLES` triangles in all with quadric edge collapse
(``fast-simplification``, which keeps the outline: tests/test_simplify.py compares the
silhouettes from three sides), each part's share in proportion to its size, none below a
tenth of itself. (Parts of the UR5 stop collapsing at about a third of their triangles: it
ends at ~20.2k.)

The result is cached as one ``.npz`` per robot in :func:`cache_dir` (never in the package or
the checkout), keyed by the mesh files (path, size, mtime), the geometry placements, the
budget and the simplifier's version, so a later start skips both reading the COLLADA files
and simplifying. A cache that cannot be written (read-only home) only costs the time again;
a damaged or stale file is replaced.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import os
import tempfile
import zipfile
from importlib.metadata import version
from pathlib import Path
from typing import TYPE_CHECKING

import fast_simplification
import numpy as np

if TYPE_CHECKING:  # app.meshes imports this module
    from jacobian_tutor.app.meshes import MeshPart
    from jacobian_tutor.lessons.robots import Robot

log = logging.getLogger(__name__)

DISPLAY_TRIANGLES = 20_000  # per robot, all parts together
KEEP_BELOW = 64  # a part this small is kept as it is (a screw head, a pad)
MIN_SHARE = 0.1  # no part is cut below this share of its triangles (its outline goes first)
CACHE_ENV = "JACOBIAN_TUTOR_CACHE"  # a directory for the cache instead of the XDG one
BUDGET_ENV = "JACOBIAN_TUTOR_DISPLAY_TRIANGLES"  # another budget; 0: the files' meshes
_FORMAT = 2  # bump when the cached arrays' meaning or the simplification changes


def cache_dir() -> Path:
    """``$JACOBIAN_TUTOR_CACHE``, else ``$XDG_CACHE_HOME/jacobian-tutor``, else
    ``~/.cache/jacobian-tutor``."""
    explicit = os.environ.get(CACHE_ENV)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "jacobian-tutor"


def display_budget() -> int:
    """The triangles a robot is drawn with: ``$JACOBIAN_TUTOR_DISPLAY_TRIANGLES`` when it is
    a whole number >= 0 (0: not simplified, say on a machine with a GPU), else
    :data:`DISPLAY_TRIANGLES`."""
    text = os.environ.get(BUDGET_ENV, "").strip()
    if not text:
        return DISPLAY_TRIANGLES
    if not text.isdigit():
        log.warning(
            "%s=%r is not a whole number >= 0: using %d", BUDGET_ENV, text, DISPLAY_TRIANGLES
        )
        return DISPLAY_TRIANGLES
    return int(text)


def n_triangles(parts: tuple[MeshPart, ...]) -> int:
    """Triangles of all ``parts`` together."""
    return sum(len(p.faces) for p in parts)


def simplify_parts(
    parts: tuple[MeshPart, ...], budget: int = DISPLAY_TRIANGLES
) -> tuple[MeshPart, ...]:
    """``parts`` with about ``budget`` triangles in all (unchanged when already within it,
    or when ``budget`` is 0; more when the parts cannot collapse further).

    Each part larger than :data:`KEEP_BELOW` gets a share of the budget in proportion to its
    triangles. A part the simplifier cannot bring down to its share (a surface of many
    pieces: collapses stop at the pieces' edges) keeps what it reached, and the other parts'
    shares shrink to make room (at most eight rounds, each from the original meshes).
    """
    total = n_triangles(parts)
    if budget <= 0 or total <= budget:
        return parts
    out = list(parts)
    stuck: set[int] = {i for i, p in enumerate(parts) if len(p.faces) <= KEEP_BELOW}
    goal = budget
    for _ in range(8):
        fixed = sum(len(out[i].faces) for i in stuck)
        free = [i for i in range(len(parts)) if i not in stuck]
        scale = max(goal - fixed, 0) / max(sum(len(parts[i].faces) for i in free), 1)
        for i in free:
            out[i] = _simplified(parts[i], scale)
        got = n_triangles(tuple(out))
        if got <= budget:
            break
        newly = {i for i in free if len(out[i].faces) > 1.2 * _target(parts[i], scale)}
        if not newly:  # every part near its share: ask a little less of all
            goal -= got - budget + budget // 100
        stuck |= newly
    for part in out:
        part.vertices.flags.writeable = False
        part.faces.flags.writeable = False
    return tuple(out)


def _target(part: MeshPart, scale: float) -> int:
    """The triangles ``part`` is asked to keep at ``scale``."""
    n = len(part.faces)
    return max(int(n * max(scale, MIN_SHARE)), KEEP_BELOW)


def _simplified(part: MeshPart, scale: float) -> MeshPart:
    """``part`` reduced to about ``scale`` of its triangles (kept when small)."""
    n, target = len(part.faces), _target(part, scale)
    if n <= KEEP_BELOW or target >= n:
        return part
    vertices, faces = fast_simplification.simplify(
        part.vertices.astype(np.float64), part.faces.astype(np.int32), target_count=target
    )
    used = np.unique(faces)  # drop vertices no face uses any more
    remap = np.zeros(len(vertices), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return dataclasses.replace(
        part,
        vertices=np.ascontiguousarray(vertices[used], dtype=np.float32),
        faces=np.ascontiguousarray(remap[faces], dtype=np.uint32),
    )


def source_key(robot: Robot, budget: int = DISPLAY_TRIANGLES) -> str | None:
    """A digest of what the display meshes of ``robot`` are made from (None: no mesh files,
    nothing worth caching: a planar arm of primitives)."""
    h = hashlib.sha256(f"{_FORMAT} {budget} {version('fast-simplification')}".encode())
    files = 0
    for geom in robot.visual_model.geometryObjects:
        path = str(geom.meshPath)
        h.update(f"{geom.name} {geom.parentJoint} {path}".encode())
        h.update(np.asarray(geom.placement.homogeneous, dtype=float).tobytes())
        h.update(np.asarray(geom.meshScale, dtype=float).tobytes())
        h.update(np.asarray(geom.meshColor, dtype=float).tobytes())
        if path and Path(path).is_file():  # a URDF's <box>/<cylinder> says "BOX", …
            stat = Path(path).stat()
            h.update(f"{stat.st_size} {stat.st_mtime_ns}".encode())
            files += 1
    return h.hexdigest()[:20] if files else None


def cache_file(name: str, key: str) -> Path:
    """Where robot ``name``'s display meshes for ``key`` are cached."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
    return cache_dir() / f"meshes-{safe}-{key}.npz"


def load_cached(path: Path, make: type[MeshPart]) -> tuple[MeshPart, ...] | None:
    """The parts cached in ``path`` (built with ``make``, :class:`app.meshes.MeshPart`), or
    None when it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as data:
            n = int(data["n"])
            parts = []
            for i in range(n):
                color = tuple(float(c) for c in data[f"color{i}"])
                parts.append(
                    make(
                        name=str(data[f"name{i}"]),
                        joint=int(data[f"joint{i}"]),
                        vertices=np.ascontiguousarray(data[f"v{i}"], dtype=np.float32),
                        faces=np.ascontiguousarray(data[f"f{i}"], dtype=np.uint32),
                        color=(color[0], color[1], color[2]),
                        opacity=float(data[f"opacity{i}"]),
                    )
                )
    except FileNotFoundError:
        return None
    except (OSError, KeyError, ValueError, IndexError, zipfile.BadZipFile) as exc:
        log.warning("ignoring the unreadable mesh cache %s: %s", path, exc)
        return None
    for part in parts:
        if part.vertices.ndim != 2 or part.vertices.shape[1:] != (3,) or part.faces.ndim != 2:
            log.warning("ignoring the mesh cache %s: bad array shapes", path)
            return None
        if part.faces.size and int(part.faces.max()) >= len(part.vertices):
            log.warning("ignoring the mesh cache %s: a face index out of range", path)
            return None
        part.vertices.flags.writeable = False
        part.faces.flags.writeable = False
    return tuple(parts)


def save_cached(path: Path, parts: tuple[MeshPart, ...]) -> bool:
    """Write ``parts`` to ``path`` atomically; False (logged) when the directory is not
    writable."""
    arrays: dict[str, np.ndarray] = {"n": np.array(len(parts))}
    for i, p in enumerate(parts):
        arrays[f"name{i}"] = np.array(p.name)
        arrays[f"joint{i}"] = np.array(p.joint)
        arrays[f"v{i}"] = p.vertices
        arrays[f"f{i}"] = p.faces
        arrays[f"color{i}"] = np.array(p.color, dtype=float)
        arrays[f"opacity{i}"] = np.array(p.opacity)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **arrays)  # type: ignore[arg-type]
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError as exc:
        log.warning("could not cache the display meshes in %s: %s", path.parent, exc)
        return False
    return True
