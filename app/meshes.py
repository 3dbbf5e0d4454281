"""Robot visual meshes: loaded once per process, shared by every student.

A robot's visual model (pinocchio ``GeometryModel``) becomes a list of :class:`MeshPart`:
plain float32/uint32 arrays in the frame of the joint that carries them (the geometry
placement and ``meshScale`` are baked in), one part per colour. Files are read with trimesh
(``.dae`` needs pycollada); planar arms' coal primitives become trimesh cylinders, spheres
and boxes in their ``meshColor``.

:func:`robot_parts` caches per robot name, so the second student to pick the Panda costs
nothing here; :func:`geometry_parts` caches a planar arm per link lengths. A robot with mesh
files is drawn simplified to ~20k triangles (:mod:`app.simplify`), cached on disk outside the
package after the first start. The arrays are
read-only and never copied per client: viser copies a new handle's arrays, and
:func:`app.viser_internals.wire.keep_shared` points a per-client mesh back at these.
"""

from __future__ import annotations

import functools
import logging
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import trimesh
from numpy.typing import NDArray

from jacobian_tutor.app import simplify
from jacobian_tutor.lessons.robots import Robot, from_geometry, load
from jacobian_tutor.lessons.types import Color

log = logging.getLogger(__name__)


# Files whose materials carry colours (used instead of the URDF's default meshColor).
_COLORED_SUFFIXES = (".dae", ".glb", ".gltf", ".obj")


@dataclass(frozen=True)
class MeshPart:
    """One mesh of one colour, expressed in its parent joint's frame.

    Attributes:
        name: Unique within the robot (``<geometry name>_<k>``).
        joint: Index of the parent joint (0 = the fixed base / universe).
        vertices: (V, 3) float32, metres, in the joint frame.
        faces: (F, 3) uint32.
        color: RGB in [0, 1].
        opacity: 1.0 for opaque.
    """

    name: str
    joint: int
    vertices: NDArray[np.float32]
    faces: NDArray[np.uint32]
    color: Color
    opacity: float = 1.0


_lock = threading.Lock()


def robot_parts(name: str) -> tuple[MeshPart, ...]:
    """Every visual mesh of robot ``name``, loaded and cached once per process (thread-safe)."""
    with _lock:
        return _robot_parts(name)


def geometry_parts(name: str, link_lengths: tuple[float, ...] = ()) -> tuple[MeshPart, ...]:
    """The meshes of robot ``name`` with ``link_lengths`` (a planar arm whose student changed
    a length; ``()``: the robot's own), cached per geometry (thread-safe).

    Raises:
        ValueError: The geometry is not a robot (:func:`lessons.robots.from_geometry`).
    """
    lengths = tuple(float(x) for x in link_lengths)
    with _lock:
        if not lengths or lengths == load(name).link_lengths:
            return _robot_parts(name)
        return _planar_parts(name, lengths)


@functools.cache
def _robot_parts(name: str) -> tuple[MeshPart, ...]:
    parts = display_parts(load(name), simplify.display_budget())
    n_vertices = sum(len(p.vertices) for p in parts)
    log.info(
        "loaded %d meshes (%d vertices, %d triangles) for %s",
        len(parts),
        n_vertices,
        simplify.n_triangles(parts),
        name,
    )
    return parts


def display_parts(robot: Robot, budget: int = simplify.DISPLAY_TRIANGLES) -> tuple[MeshPart, ...]:
    """The meshes ``robot`` is drawn with: its visual meshes simplified to ``budget``
    triangles in all (:func:`app.simplify.simplify_parts`), read from the cache
    (:func:`app.simplify.cache_dir`) when an earlier start made them, else made and cached."""
    key = simplify.source_key(robot, budget)
    if budget <= 0:  # drawn as the files hold them: nothing to cache
        key = None
    path = simplify.cache_file(robot.name, key) if key is not None else None
    if path is not None:
        cached = simplify.load_cached(path, MeshPart)
        if cached is not None:
            return cached
    parts = simplify.simplify_parts(_parts(robot), budget)
    if path is not None:
        simplify.save_cached(path, parts)
    return parts


@functools.lru_cache(maxsize=64)  # ~20 kB each: a class trying lengths on the sliders
def _planar_parts(name: str, lengths: tuple[float, ...]) -> tuple[MeshPart, ...]:
    return _parts(from_geometry(name, lengths))


def _parts(robot: Robot) -> tuple[MeshPart, ...]:
    """Every visual mesh of ``robot`` as its files hold it (not simplified)."""
    parts: list[MeshPart] = []
    for geom in robot.visual_model.geometryObjects:
        parts.extend(_geometry_parts(geom))
    for part in parts:  # cached and shared by every client: never written
        part.vertices.flags.writeable = False
        part.faces.flags.writeable = False
    return tuple(parts)


def _geometry_parts(geom: pin.GeometryObject) -> list[MeshPart]:
    """The coloured meshes of one geometry object, in its parent joint's frame."""
    T_joint_geom = np.array(geom.placement.homogeneous)
    scale = np.asarray(geom.meshScale, dtype=float)
    rgba = np.asarray(geom.meshColor, dtype=float)
    default = (float(rgba[0]), float(rgba[1]), float(rgba[2]))
    opacity = float(rgba[3])
    path = str(geom.meshPath)
    if path and Path(path).is_file():  # a URDF's <box>/<cylinder>/<sphere> says "BOX", …
        meshes = _file_meshes(Path(path), default)
    else:
        meshes = [(_primitive_mesh(geom.geometry), default)]
    by_color: dict[Color, list[trimesh.Trimesh]] = {}
    for mesh, color in meshes:
        mesh.apply_scale(scale)
        mesh.apply_transform(T_joint_geom)
        by_color.setdefault(color, []).append(mesh)
    out = []
    for k, (color, group) in enumerate(by_color.items()):
        merged: trimesh.Trimesh = trimesh.util.concatenate(group) if len(group) > 1 else group[0]  # type: ignore[assignment]
        merged.merge_vertices()
        out.append(
            MeshPart(
                name=f"{geom.name}_{k}",
                joint=int(geom.parentJoint),
                vertices=np.ascontiguousarray(merged.vertices, dtype=np.float32),
                faces=np.ascontiguousarray(merged.faces, dtype=np.uint32),
                color=color,
                opacity=opacity,
            )
        )
    return out


def _file_meshes(path: Path, default: Color) -> list[tuple[trimesh.Trimesh, Color]]:
    """Meshes of a mesh file with their colours (material colour, else ``default``)."""
    scene = trimesh.load_scene(str(path))
    colored = path.suffix.lower() in _COLORED_SUFFIXES
    out = []
    for node in scene.graph.nodes_geometry:
        T_file_node, geometry_name = scene.graph[node]
        mesh = scene.geometry[geometry_name]
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        mesh = mesh.copy()
        mesh.apply_transform(T_file_node)
        color = _material_color(mesh) if colored else None
        out.append((mesh, color or default))
    return out


def _material_color(mesh: trimesh.Trimesh) -> Color | None:
    """The main colour of a mesh's material, or None when it has none."""
    visual = mesh.visual
    material = getattr(visual, "material", None)
    rgba = getattr(material, "baseColorFactor", None)
    if rgba is None:
        rgba = getattr(material, "main_color", None)
    if rgba is None and getattr(visual, "kind", None) == "face":
        rgba = np.asarray(getattr(visual, "face_colors")).mean(axis=0)  # noqa: B009
    if rgba is None:
        return None
    c = np.asarray(rgba, dtype=float)[:3]
    if c.max() > 1.0:
        c = c / 255.0
    return (round(float(c[0]), 3), round(float(c[1]), 3), round(float(c[2]), 3))


def _primitive_mesh(shape: object) -> trimesh.Trimesh:
    """A trimesh for a coal primitive (cylinder along z, sphere, box, capsule)."""
    import coal

    if isinstance(shape, coal.Cylinder):
        return trimesh.creation.cylinder(
            radius=shape.radius, height=2 * shape.halfLength, sections=40
        )
    if isinstance(shape, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=3, radius=shape.radius)
    if isinstance(shape, coal.Box):
        return trimesh.creation.box(extents=2 * np.asarray(shape.halfSide))
    if isinstance(shape, coal.Capsule):
        return trimesh.creation.capsule(height=2 * shape.halfLength, radius=shape.radius)
    raise ValueError(f"unsupported primitive geometry {type(shape).__name__}")


def joint_paths(robot: Robot, root: str) -> list[str]:
    """Scene-node path of every joint frame (index 0 = ``root``, the fixed base).

    Joint ``i`` hangs under its parent's path, so a local pose per node is enough.
    """
    paths = [root]
    for i in range(1, robot.model.njoints):
        paths.append(f"{paths[robot.model.parents[i]]}/j{i}")
    return paths


def unit_sphere(subdivisions: int = 3) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """Vertices (on the unit sphere) and faces of an icosphere, for ellipsoids."""
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    return (
        np.ascontiguousarray(sphere.vertices, dtype=np.float32),
        np.ascontiguousarray(sphere.faces, dtype=np.uint32),
    )
