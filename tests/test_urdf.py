"""The instructor's own arm: ``--urdf PATH --ee-frame NAME`` read with pinocchio (meshes by
``package://`` and relative paths, revolute / prismatic / continuous joints, the URDF's
limits), clear errors, offered by the lessons that take a spatial arm, drawn in the app."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from jacobian_check import assert_jacobian_close, numerical_jacobian, world_aligned_diff
from lesson_checks import (
    arms_carry_the_robot,
    bad_input_changes_nothing,
    every_control_and_tick,
    nan_walk,
)

from jacobian_tutor.lessons import robots
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.urdf import UrdfError, read_urdf

ROOT = Path(__file__).resolve().parents[1]

ARM = """<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"><visual><geometry><cylinder radius="0.08" length="0.1"/></geometry></visual>
  </link>
  <link name="link1"><visual><origin xyz="0 0 0.15"/>
    <geometry><mesh filename="package://my_pkg/meshes/link.stl"/></geometry></visual>
    <collision><geometry><mesh filename="package://my_pkg/meshes/nowhere.stl"/></geometry></collision>
  </link>
  <link name="link2"><visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry>
  </visual></link>
  <link name="link3"><visual><geometry><mesh filename="meshes/missing.stl"/></geometry></visual></link>
  <link name="tool"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.25" effort="10" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link3"/><child link="tool"/>
    <origin xyz="0.05 0 0"/></joint>
</robot>
"""
SPATIAL_LESSONS = ["manipulability", "manipulability-measures", "task-space-control"]
SPATIAL_LESSONS += ["analytic-vs-geometric"]


def write_arm(folder: Path, name: str = "lab_arm") -> tuple[Path, Path]:
    """A 3-joint arm (continuous, revolute, prismatic) whose link1 mesh is found by
    package:// in a package folder apart from the URDF; returns (urdf, package folder)."""
    packages = folder / "packages"
    (packages / "my_pkg" / "meshes").mkdir(parents=True)
    trimesh.creation.box(extents=(0.05, 0.05, 0.3)).export(packages / "my_pkg/meshes/link.stl")
    (folder / "robot").mkdir()
    urdf = folder / "robot" / "arm.urdf"
    urdf.write_text(ARM.format(name=name))
    return urdf, packages


@pytest.fixture
def lab_arm(tmp_path):
    urdf, packages = write_arm(tmp_path, "lab_arm_" + tmp_path.name[-6:].lower().replace("_", ""))
    name, warnings = robots.register_urdf(str(urdf), "tool", [str(packages)])
    yield name, warnings, urdf
    robots.unregister(name)


def test_urdf_arm_joints_limits_and_meshes(lab_arm):
    """Three joints in order, the URDF's limits (continuous: [-π, π]); the package:// mesh is
    found in the package folder, the missing one is a sphere with a warning; the home
    posture is inside the limits."""
    from jacobian_tutor.app.meshes import robot_parts

    name, warnings, _ = lab_arm
    arm = robots.load(name)
    assert arm.nq == 3 and arm.joint_names == ["j1", "j2", "j3"] and not arm.planar
    np.testing.assert_allclose(arm.lower, [-np.pi, -1.5, 0.0])
    np.testing.assert_allclose(arm.upper, [np.pi, 1.5, 0.25])
    assert np.all((arm.neutral() > arm.lower) & (arm.neutral() < arm.upper))
    assert len(warnings) == 1 and "meshes/missing.stl" in warnings[0]
    parts = {p.joint: p for p in robot_parts(name)}
    assert len(parts[1].vertices) == 8  # the box read from the STL
    sphere = parts[3].vertices
    np.testing.assert_allclose(np.linalg.norm(sphere, axis=1), 0.03, rtol=1e-3)


def test_urdf_arm_jacobian_matches_finite_differences(lab_arm):
    """J of the URDF arm (prismatic column included) agrees with finite differences of the
    end-effector pose at random postures."""
    arm = robots.load(lab_arm[0])
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = arm.random_configuration(rng)
        J_num = numerical_jacobian(arm.fk, q, world_aligned_diff)
        assert_jacobian_close(arm.jacobian(q), J_num, atol=1e-6)
    J = arm.jacobian(arm.neutral())
    assert np.allclose(J[3:, 2], 0.0) and np.isclose(np.linalg.norm(J[:3, 2]), 1.0)  # slides


def test_offered_in_the_lessons_that_take_a_spatial_arm(lab_arm):
    """The lessons offering the UR5 or the Panda offer the own arm too (not the ones whose
    numbers are per robot, nor the planar lessons)."""
    name = lab_arm[0]
    offering = Registry().offering(name)
    assert sorted(offering) == sorted(SPATIAL_LESSONS)
    robots.unregister(name)
    assert name not in Registry().robots()


@pytest.mark.parametrize("lesson_id", SPATIAL_LESSONS)
def test_lessons_run_with_the_own_arm(lab_arm, lesson_id):
    """Every control and tick, a NaN walk, bad input changes nothing, the drawn arm is it."""
    name = lab_arm[0]
    for check in (every_control_and_tick, nan_walk, bad_input_changes_nothing):
        check(lesson_id, name)
    arms_carry_the_robot(lesson_id, name)


def _erd_share() -> Path:
    import example_robot_data

    return Path(example_robot_data.getModelPath("ur_description/urdf/ur5_robot.urdf")).resolve()


@pytest.mark.parametrize(
    ("robot", "urdf", "ee"),
    [
        ("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0"),
        ("panda", "panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ],
)
def test_example_robot_data_urdfs_by_path(robot, urdf, ee):
    """example-robot-data's UR5 and Panda URDFs read by path (package:// meshes against the
    share folder) give the built-in arms' Jacobians, fingers locked, every mesh found."""
    robots_dir = _erd_share()
    path = robots_dir / urdf
    arm = read_urdf(path, ee, [robots_dir.parent.parent], name=f"erd_{robot}")
    assert arm.warnings == ()
    builtin = robots.load(robot)
    assert arm.model.nq == builtin.nq
    name, _ = robots.register_urdf(str(path), ee, [str(robots_dir.parent.parent)], f"erd_{robot}")
    try:
        mine = robots.load(name)
        q = builtin.neutral() + 0.1
        np.testing.assert_allclose(mine.jacobian(q), builtin.jacobian(q), atol=1e-9)
        np.testing.assert_allclose(mine.lower, builtin.lower)
    finally:
        robots.unregister(name)


def test_clear_errors(tmp_path):
    """A missing end-effector frame (its frames listed), a closed chain, a file that is not
    there or not XML, an unsupported joint and a joint without limits each raise UrdfError
    with the reason."""
    urdf, packages = write_arm(tmp_path)
    with pytest.raises(UrdfError, match=r"no frame 'hand'.*tool"):
        read_urdf(urdf, "hand", [packages])
    text = urdf.read_text()
    closed = text.replace(
        "</robot>",
        '<joint name="loop" type="revolute"><parent link="link3"/><child link="link1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>',
    )
    bad = tmp_path / "bad.urdf"
    bad.write_text(closed)
    with pytest.raises(UrdfError, match="closed kinematic chain.*'link1'"):
        read_urdf(bad, "tool")
    with pytest.raises(UrdfError, match="cannot read the URDF file"):
        read_urdf(tmp_path / "nope.urdf", "tool")
    bad.write_text("<robot><link name='a'></robot>")
    with pytest.raises(UrdfError, match="not valid XML"):
        read_urdf(bad, "tool")
    bad.write_text(text.replace('type="prismatic"', 'type="floating"'))
    with pytest.raises(UrdfError, match="'j3' is 'floating'"):
        read_urdf(bad, "tool")
    bad.write_text(text.replace('<limit lower="0.0" upper="0.25"', '<limit lower="0" upper="0"'))
    with pytest.raises(UrdfError, match="without limits.*j3"):
        read_urdf(bad, "tool")


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "jacobian_tutor", *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=180)


def test_cli_lists_the_own_arm_and_refuses_bad_flags(tmp_path):
    """``--list --urdf`` lists the arm under the spatial lessons and prints the mesh
    warning; a missing --ee-frame or a bad frame exits 2 with one line."""
    urdf, packages = write_arm(tmp_path)
    done = _cli("--list", "--urdf", str(urdf), "--ee-frame", "tool", "--package-dir", str(packages))
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.strip().startswith("lab_arm"))
    assert "manipulability" in line and "nullspace" not in line
    assert "meshes/missing.stl" in done.stderr
    done = _cli("--list", "--urdf", str(urdf))
    assert done.returncode == 2 and "--urdf needs --ee-frame" in done.stderr
    done = _cli("--list", "--urdf", str(urdf), "--ee-frame", "hand")
    assert done.returncode == 2 and "no frame 'hand'" in done.stderr


def test_the_app_draws_the_own_arm(lab_arm):
    """A tutor started on the own arm sends a student its three joint sliders (the
    prismatic one in metres) and its meshes."""
    from wsclient import TutorClient

    from jacobian_tutor.app.server import TutorServer

    name = lab_arm[0]
    tutor = TutorServer("127.0.0.1", 0, "manipulability", name, workers=1)
    tutor.start()
    try:

        async def run() -> None:
            client = await TutorClient.connect(tutor.port)
            await client.wait_for(lambda c: c.find_gui("q3 [m]") is not None, 60)
            await client.wait_for(
                lambda c: c.node(f"/robots/{name}/j1/j2/j3/link3_0_0") is not None, 60
            )
            assert client.find_gui("q1 [°]") is not None and client.find_gui("q2 [°]") is not None
            await client.close()

        asyncio.run(run())
    finally:
        tutor.stop()
