"""The display meshes of the Panda and the UR5: at most ~20k triangles each, the silhouette
kept, made once and cached outside the package (in the directory the environment names)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from jacobian_tutor.app import meshes, simplify
from jacobian_tutor.lessons.robots import load

ROOT = Path(__file__).resolve().parents[1]
SPATIAL = ("panda", "ur5")
PIXEL = 0.004  # m: the silhouette's raster
SAMPLES = 300_000  # surface points per mesh set: several per pixel


def _world_points(robot_name: str, parts, rng: np.random.Generator) -> np.ndarray:
    """Points sampled evenly over the surface of ``parts`` at the robot's neutral pose."""
    robot = load(robot_name)
    poses = [np.eye(4), *robot.joint_poses(robot.neutral())]
    world = []
    for part in parts:
        mesh = trimesh.Trimesh(part.vertices, part.faces, process=False)
        mesh.apply_transform(poses[part.joint])
        world.append(mesh)
    union = trimesh.util.concatenate(world)
    seed = int(rng.integers(1 << 31))
    points, _ = trimesh.sample.sample_surface(union, SAMPLES, seed=seed)
    return np.asarray(points)


def _silhouette(points: np.ndarray, axes: tuple[int, int], lo: np.ndarray) -> set:
    """The raster cells the points cover, seen along the third axis."""
    cells = np.floor((points[:, axes] - lo[list(axes)]) / PIXEL).astype(np.int64)
    return set(map(tuple, np.unique(cells, axis=0)))


@pytest.fixture(scope="module")
def originals():
    """Each spatial robot's visual meshes as their files hold them."""
    return {name: meshes._parts(load(name)) for name in SPATIAL}


@pytest.mark.parametrize("name", SPATIAL)
def test_display_meshes_are_within_the_budget(name, originals):
    """The meshes drawn have about DISPLAY_TRIANGLES triangles (at most 2.5 % more: the UR5's
    shells stop collapsing and no part goes below a tenth of itself), the same parts,
    joints and colours as the files, and valid face indices."""
    drawn = meshes.robot_parts(name)
    assert simplify.n_triangles(originals[name]) > 4 * simplify.DISPLAY_TRIANGLES
    assert simplify.n_triangles(drawn) <= 1.025 * simplify.DISPLAY_TRIANGLES
    assert [(p.name, p.joint, p.color, p.opacity) for p in drawn] == [
        (p.name, p.joint, p.color, p.opacity) for p in originals[name]
    ]
    for part in drawn:
        assert len(part.faces) > 0 and int(part.faces.max()) < len(part.vertices)
        assert not part.vertices.flags.writeable and not part.faces.flags.writeable


@pytest.mark.parametrize("name", SPATIAL)
def test_simplified_silhouette_matches_the_original(name, originals):
    """Seen from the front, the side and above, the simplified arm covers the same 4 mm
    cells as the original: intersection over union at least 0.96 in each view (measured
    0.993-0.998 on the Panda, 0.977-0.988 on the UR5)."""
    rng = np.random.default_rng(0)
    before = _world_points(name, originals[name], rng)
    after = _world_points(name, meshes.robot_parts(name), rng)
    lo = np.minimum(before.min(axis=0), after.min(axis=0))
    for axes in ((0, 2), (1, 2), (0, 1)):
        a, b = _silhouette(before, axes, lo), _silhouette(after, axes, lo)
        iou = len(a & b) / len(a | b)
        assert iou >= 0.96, f"{name} seen along axis {3 - sum(axes)}: IoU {iou:.3f}"


def test_budget_is_shared_by_every_part():
    """simplify_parts keeps every part, none below a tenth of itself (or KEEP_BELOW), and
    reaches another budget on the Panda."""
    parts = meshes._parts(load("panda"))
    small = simplify.simplify_parts(parts, budget=15_000)
    assert simplify.n_triangles(small) <= 15_000
    assert len(small) == len(parts)
    for a, b in zip(parts, small, strict=True):
        assert len(b.faces) >= min(len(a.faces), simplify.KEEP_BELOW, 0.1 * len(a.faces)) * 0.9


def test_a_planar_arm_is_neither_simplified_nor_cached(tmp_path, monkeypatch):
    """A planar arm of primitives (2,880 triangles) is drawn as built; nothing is cached."""
    monkeypatch.setenv(simplify.CACHE_ENV, str(tmp_path))
    robot = load("planar2")
    assert simplify.source_key(robot) is None
    parts = meshes.display_parts(robot)
    assert simplify.n_triangles(parts) == simplify.n_triangles(meshes._parts(robot))
    assert list(tmp_path.iterdir()) == []


def test_cache_is_written_where_the_environment_says_and_read_back(tmp_path, monkeypatch):
    """The first start writes one file in $JACOBIAN_TUTOR_CACHE (nothing in the checkout or
    the package); the next reads it without opening a mesh file."""
    monkeypatch.setenv(simplify.CACHE_ENV, str(tmp_path / "cache"))
    before = {p for p in ROOT.rglob("*.npz")}
    robot = load("panda")
    first = meshes.display_parts(robot, budget=15_000)
    (written,) = (tmp_path / "cache").iterdir()
    assert written.name.startswith("meshes-panda-") and written.suffix == ".npz"
    assert {p for p in ROOT.rglob("*.npz")} == before

    def no_files(_robot):
        raise AssertionError("the mesh files were read although the cache holds them")

    monkeypatch.setattr(meshes, "_parts", no_files)
    second = meshes.display_parts(robot, budget=15_000)
    assert [p.name for p in second] == [p.name for p in first]
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a.vertices, b.vertices)
        np.testing.assert_array_equal(a.faces, b.faces)


def test_default_cache_dir_follows_xdg(monkeypatch, tmp_path):
    """Without $JACOBIAN_TUTOR_CACHE the cache is $XDG_CACHE_HOME/jacobian-tutor."""
    monkeypatch.delenv(simplify.CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert simplify.cache_dir() == tmp_path / "jacobian-tutor"


def test_a_damaged_cache_file_is_made_again(tmp_path, monkeypatch):
    """A truncated cache file is ignored and replaced by a good one."""
    monkeypatch.setenv(simplify.CACHE_ENV, str(tmp_path))
    robot = load("panda")
    path = simplify.cache_file(robot.name, simplify.source_key(robot, 15_000))
    path.write_bytes(b"PK\x03\x04 not a zip")
    parts = meshes.display_parts(robot, budget=15_000)
    assert simplify.n_triangles(parts) <= 15_000
    assert simplify.load_cached(path, meshes.MeshPart) is not None


def test_an_unwritable_cache_only_costs_time(tmp_path, monkeypatch):
    """A cache directory that cannot be made (its parent is a file): the meshes are still
    made, and nothing is written."""
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv(simplify.CACHE_ENV, str(blocker / "cache"))
    parts = meshes.display_parts(load("panda"), budget=15_000)
    assert simplify.n_triangles(parts) <= 15_000
    assert [p.name for p in tmp_path.iterdir()] == ["a-file"]
