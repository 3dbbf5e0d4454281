"""An instructor's own arm from a URDF file, checked and read with pinocchio.

:func:`read_urdf` reads the file with the standard library's XML parser first, to give a
clear error before pinocchio sees it (unreadable file, closed kinematic chain, unsupported
joint, an end-effector frame that does not exist), then rewrites what the tutor needs:

- every mesh path becomes absolute: ``package://pkg/rest`` is looked for as ``DIR/pkg/rest``
  (or ``DIR/rest`` when ``DIR`` is the package itself) in the given package folders, then the
  URDF's folder and its parents; a relative path is taken from the URDF's folder; a mesh
  that is not found is drawn as a small sphere, with a warning;
- a ``continuous`` joint becomes a revolute one with limits [-π, π] (one angle per joint,
  as every lesson's sliders expect; pinocchio's own continuous joint has two coordinates).

The model and its visual geometry are then built by pinocchio from that text
(``buildModelFromXML``, ``buildGeomFromUrdfString`` with the package folders); movable joints
that are not on the chain from the base to the end effector (a gripper's fingers) are locked
at zero. Joint limits are the URDF's.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from jacobian_tutor.lessons.errors import TutorError

MOVABLE = ("revolute", "prismatic", "continuous")
MISSING_MESH_RADIUS = 0.03  # metres: the sphere drawn for a mesh that is not found
NAME = re.compile(r"^[a-z0-9][a-z0-9_-]{0,39}$")


class UrdfError(TutorError, ValueError):
    """A URDF file the tutor cannot use; the message says why, for the instructor."""


@dataclass(frozen=True)
class UrdfArm:
    """What :func:`read_urdf` read: the arm's model, its visual geometry and the warnings."""

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel
    ee_frame: str
    home: tuple[float, ...]
    warnings: tuple[str, ...]
    path: Path


def _parse(path: Path) -> ET.Element:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"cannot read the URDF file {path}: {exc}") from exc
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfError(f"{path} is not valid XML: {exc}") from exc
    if root.tag != "robot":
        raise UrdfError(
            f"{path} is not a URDF file (its root element is <{root.tag}>, not <robot>)"
        )
    return root


def _check_tree(root: ET.Element, path: Path) -> None:
    """One parent per link and one root link: a serial tree, no closed chain."""
    links = [link.get("name", "") for link in root.findall("link")]
    parent_of: dict[str, str] = {}
    for joint in root.findall("joint"):
        name, kind = joint.get("name", "?"), joint.get("type", "")
        child, parent = joint.find("child"), joint.find("parent")
        if child is None or parent is None:
            raise UrdfError(f"{path}: joint {name!r} has no parent or child link")
        link = child.get("link", "")
        if link in parent_of:
            raise UrdfError(
                f"{path}: a closed kinematic chain: link {link!r} is the child of two joints "
                f"({parent_of[link]!r} and {name!r}); the tutor needs a serial arm (a tree)"
            )
        parent_of[link] = name
        if kind not in (*MOVABLE, "fixed"):
            raise UrdfError(
                f"{path}: joint {name!r} is {kind!r}; the tutor takes revolute, prismatic, "
                "continuous and fixed joints"
            )
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        raise UrdfError(
            f"{path}: expected one root link, found {len(roots)} ({', '.join(roots) or 'none'}): "
            "a closed chain, or links not joined to the arm"
        )


def _resolve(filename: str, folder: Path, package_dirs: Sequence[Path]) -> Path | None:
    """The mesh file a URDF's ``filename`` names, or None when it is not found."""
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        bases = [*package_dirs, folder, *list(folder.parents)[:3]]
        for base in bases:
            for candidate in (base / package / rest, base / rest if base.name == package else None):
                if candidate is not None and candidate.is_file():
                    return candidate.resolve()
        return None
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    candidate = Path(filename) if Path(filename).is_absolute() else folder / filename
    return candidate.resolve() if candidate.is_file() else None


def _rewrite(root: ET.Element, path: Path, package_dirs: Sequence[Path]) -> list[str]:
    """Absolute mesh paths (missing ones become spheres) and continuous → revolute [-π, π];
    returns the warnings."""
    warnings = []
    for visual in root.iter("visual"):
        geometry = visual.find("geometry")
        mesh = geometry.find("mesh") if geometry is not None else None
        if geometry is None or mesh is None:
            continue
        filename = mesh.get("filename", "")
        found = _resolve(filename, path.parent, package_dirs)
        if found is not None:
            mesh.set("filename", str(found))
            continue
        warnings.append(
            f"mesh {filename!r} not found (searched the URDF's folder and the package dirs): "
            "drawn as a sphere"
        )
        geometry.remove(mesh)
        ET.SubElement(geometry, "sphere", radius=str(MISSING_MESH_RADIUS))
    for link in root.findall("link"):  # the tutor draws visuals only
        for collision in link.findall("collision"):
            link.remove(collision)
    for joint in root.findall("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", repr(-math.pi))
            limit.set("upper", repr(math.pi))
    return warnings


def _chain_joints(model: pin.Model, frame_id: int) -> set[int]:
    """Joint ids from the end effector's joint back to the base."""
    chain, joint = set(), int(model.frames[frame_id].parentJoint)
    while joint > 0:
        chain.add(joint)
        joint = int(model.parents[joint])
    return chain


def _home(model: pin.Model, frame_id: int) -> tuple[float, ...]:
    """A posture in the middle half of every joint's range with the largest manipulability
    among 64 drawn with seed 0 (the range's middle among them): away from singularities."""
    lo, hi = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    mid, half = (lo + hi) / 2, (hi - lo) / 4
    rng = np.random.default_rng(0)
    candidates = [mid, *(mid + half * rng.uniform(-1, 1, model.nq) for _ in range(63))]
    data = model.createData()

    def mu(q: np.ndarray) -> float:
        J = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
        return float(np.prod(np.linalg.svd(J, compute_uv=False)[: min(J.shape)]))

    return tuple(float(x) for x in max(candidates, key=mu))


def read_urdf(
    path: str | Path,
    ee_frame: str,
    package_dirs: Sequence[str | Path] = (),
    name: str | None = None,
) -> UrdfArm:
    """Read an arm from a URDF file (see the module docstring for what is rewritten).

    Args:
        path: The URDF file.
        ee_frame: The end-effector frame (a link or joint name of the URDF).
        package_dirs: Folders to look for ``package://`` meshes in (besides the URDF's own).
        name: The robot's name in the tutor (default: the URDF's robot name, lower-cased).

    Returns:
        The :class:`UrdfArm`.

    Raises:
        UrdfError: The file cannot be read or used; the message says why.
    """
    path = Path(path)
    dirs = [Path(d) for d in package_dirs]
    for d in dirs:
        if not d.is_dir():
            raise UrdfError(f"package folder {d} does not exist")
    root = _parse(path)
    _check_tree(root, path)
    warnings = _rewrite(root, path, dirs)
    text = ET.tostring(root, encoding="unicode")
    try:
        model = pin.buildModelFromXML(text)
        visual = pin.buildGeomFromUrdfString(
            model, text, pin.GeometryType.VISUAL, package_dirs=[str(d) for d in dirs]
        )
    except (RuntimeError, ValueError) as exc:  # pinocchio's parser: its own message
        raise UrdfError(f"pinocchio cannot read {path}: {exc}") from exc
    if not model.existFrame(ee_frame):
        frames = [f.name for f in model.frames if f.name != "universe"]
        raise UrdfError(
            f"{path}: no frame {ee_frame!r} for the end effector; its frames are: "
            + ", ".join(frames[-12:])
        )
    frame_id = int(model.getFrameId(ee_frame))
    chain = _chain_joints(model, frame_id)
    lock = [j for j in range(1, model.njoints) if j not in chain]
    if lock:
        model, visual = pin.buildReducedModel(model, visual, lock, pin.neutral(model))
        frame_id = int(model.getFrameId(ee_frame))
    if model.nq == 0:
        raise UrdfError(f"{path}: no movable joint between the base and {ee_frame!r}")
    if model.nq != model.nv:
        raise UrdfError(
            f"{path}: a joint with several coordinates (nq {model.nq} != nv {model.nv})"
        )
    lo, hi = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    bad = [
        str(model.names[i + 1])
        for i in range(model.nq)
        if not (np.isfinite(lo[i]) and np.isfinite(hi[i]) and lo[i] < hi[i])
    ]
    if bad:
        raise UrdfError(f"{path}: joints without limits (lower < upper): {', '.join(bad)}")
    robot_name = (name or root.get("name") or path.stem).lower().replace(" ", "_")
    if not NAME.match(robot_name):
        raise UrdfError(f"robot name {robot_name!r}: use 1-40 of a-z, 0-9, _ and - (--urdf-name)")
    home = _home(model, frame_id)
    return UrdfArm(robot_name, model, visual, ee_frame, home, tuple(warnings), path)
