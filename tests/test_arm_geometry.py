"""The drawn arm follows the lesson's geometry: a link-length change reaches the browser.

A lesson that changes a link length (``jacobian-2dof``, ``singularity-lock``) replaces
``lesson.robot``; the view's :class:`~lessons.framework.view.ArmView` carries the new
geometry and the app re-poses and re-meshes that student's arm. Checked from what a raw
websocket client (the browser's side of the wire) receives: the joint frames composed with
the far end of the last link's mesh must land on the lesson's forward-kinematics tip.
"""

from __future__ import annotations

import asyncio
import math

import numpy as np
import pytest
import viser
from wsclient import TutorClient

from jacobian_tutor.app.meshes import geometry_parts, robot_parts
from jacobian_tutor.app.scene import SceneRenderer
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.framework.view import ArmView, View
from jacobian_tutor.lessons.robots import from_geometry, planar_arm

pytestmark = pytest.mark.timeout(90)

ARM = "/robots/planar2"
J1, J2 = f"{ARM}/j1", f"{ARM}/j1/j2"


def _pose(position, wxyz) -> np.ndarray:
    w, x, y, z = (float(v) for v in wxyz)
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    T[:3, 3] = position
    return T


def _link_end(client: TutorClient, joint_path: str, link: str) -> float:
    """How far along its joint's x axis the link mesh the client shows reaches (metres)."""
    node = client.node(f"{joint_path}/{link}_0")
    assert node is not None, f"no mesh {link} under {joint_path}"
    vertices = np.asarray(node.props["vertices"], dtype=float).reshape(-1, 3)
    return float(vertices[:, 0].max())


def drawn_tip(client: TutorClient) -> np.ndarray:
    """The tip of the planar arm as this client draws it (world, metres)."""
    T_j1 = _pose(*client.pose(J1))  # the root /robots/planar2 is the world frame
    T_j2 = T_j1 @ _pose(*client.pose(J2))
    return (T_j2 @ np.array([_link_end(client, J2, "link2"), 0.0, 0.0, 1.0]))[:3]


def drawn_link1(client: TutorClient) -> tuple[float, float]:
    """(length of link 1's mesh, distance from joint 1 to joint 2) as drawn."""
    return _link_end(client, J1, "link1"), float(np.linalg.norm(client.pose(J2)[0]))


def lesson_tip(tutor: TutorServer) -> np.ndarray:
    (session,) = tutor.students()
    lesson = session.lesson
    assert lesson is not None
    return lesson.robot.fk(lesson.q)[:3, 3]


@pytest.fixture(params=["jacobian-2dof", "singularity-lock"])
def tutor(request):
    server = TutorServer("127.0.0.1", 0, request.param, "planar2", Registry())
    server.start()
    yield server
    server.stop()


def test_changing_l1_redraws_the_arm_at_the_lessons_tip(tutor):
    """l1 1.0 → 1.5 → 0.6 → 1.0: after each change the drawn tip is the lesson's FK tip
    (within 1e-6 m) and link 1's mesh spans joint 1 to joint 2."""

    async def scenario():
        client = await TutorClient.connect(tutor.port)
        label = "Link 1 length l1 [m]"
        await client.wait_for(
            lambda c: c.find_gui(label) is not None and c.node(f"{J2}/link2_0") is not None,
            timeout=30,
        )
        await asyncio.sleep(0.3)
        start = lesson_tip(tutor)
        assert np.allclose(drawn_tip(client), start, atol=1e-6)
        for l1 in (1.5, 0.6, 1.0):
            await client.set_slider(label, l1)
            want = planar_arm((l1, 0.8)).fk(tutor.students()[0].lesson.q)[:3, 3]
            try:
                await client.wait_for(
                    lambda c, w=want: np.allclose(drawn_tip(c), w, atol=1e-6), timeout=5
                )
            except asyncio.TimeoutError:
                pass  # the assertions below say what was drawn
            await asyncio.sleep(0.3)
            lesson = tutor.students()[0].lesson
            assert lesson is not None and lesson.robot.link_lengths[0] == pytest.approx(l1)
            tip = lesson_tip(tutor)
            assert np.linalg.norm(drawn_tip(client) - tip) < 1e-6, (l1, drawn_tip(client), tip)
            mesh_l1, joint_l1 = drawn_link1(client)
            assert mesh_l1 == pytest.approx(l1, abs=1e-6) and joint_l1 == pytest.approx(l1)
        await client.close()

    asyncio.run(scenario())


# -- the seam and the renderer, without a browser ------------------------------------------


@pytest.mark.parametrize("lesson_id", ["jacobian-2dof", "singularity-lock"])
def test_the_view_carries_the_new_geometry(lesson_id):
    """After ``set_control("l1", 1.5)`` the student's ArmView names planar2 with (1.5, 0.8),
    and that geometry rebuilt is the lesson's robot (same tip)."""
    lesson = catalog.create(lesson_id)
    assert lesson.view().arms[0].geometry == ("planar2", (1.0, 0.8))
    lesson.set_control("l1", 1.5)
    (arm,) = [a for a in lesson.view().arms if a.name == "robot"]
    assert arm.geometry == ("planar2", (1.5, 0.8))
    rebuilt = from_geometry(*arm.geometry)
    assert np.allclose(rebuilt.fk(arm.q), lesson.robot.fk(lesson.q), atol=1e-12)


@pytest.mark.parametrize(
    "geometry",
    [("panda", (1.0,)), ("planar2", (1.0,)), ("planar2", (math.nan, 0.8)), ("nope", ())],
)
def test_from_geometry_rejects_what_is_not_a_robot(geometry):
    with pytest.raises(ValueError):
        from_geometry(*geometry)


def test_mesh_cache_is_keyed_by_geometry():
    own = geometry_parts("planar2", (1.0, 0.8))
    assert own is robot_parts("planar2") and geometry_parts("planar2") is own
    longer = geometry_parts("planar2", (1.5, 0.8))
    assert longer is geometry_parts("planar2", (1.5, 0.8)) and longer is not own
    ends = {p.name: float(p.vertices[:, 0].max()) for p in longer if p.name.startswith("link")}
    assert ends == pytest.approx({"link1_0": 1.5, "link2_0": 0.8})


@pytest.fixture
def scene():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield server.scene
    server.stop()


def _mesh_ends(drawer) -> dict[str, float]:
    return {h.name.rsplit("/", 1)[1]: float(np.max(h.vertices[:, 0])) for h in drawer.meshes}


def test_student_arm_gets_own_meshes_and_back(scene):
    """A new length adds per-client meshes over the shared ones; the robot's own lengths
    remove them again; the joint poses follow the geometry's kinematics."""
    renderer = SceneRenderer(scene, "planar2", None, lambda T: None)
    q = np.array([0.4, 1.2])
    renderer.draw(View(arms=(ArmView("robot", q, robot="planar2", link_lengths=(1.5, 0.8)),)))
    assert renderer.geometry == ("planar2", (1.5, 0.8))
    assert _mesh_ends(renderer.arm)["link1_0"] == pytest.approx(1.5)
    assert renderer.arm.sent[1][1] == pytest.approx((1.5, 0.0, 0.0))  # joint 2 at l1
    renderer.draw(View(arms=(ArmView("robot", q, robot="planar2", link_lengths=(1.0, 0.8)),)))
    assert renderer.arm.meshes == [] and renderer.arm.sent[1][1] == pytest.approx((1, 0, 0))


def test_an_arm_kept_for_the_next_lesson_is_back_at_the_robots_own_lengths(scene):
    """The arm kept across a lesson switch (the robot stays) drops its per-client meshes of
    another length, and the next lesson draws it with the robot's own kinematics."""
    renderer = SceneRenderer(scene, "planar2", None, lambda T: None)
    q = np.array([0.4, 1.2])
    renderer.draw(View(arms=(ArmView("robot", q, robot="planar2", link_lengths=(1.5, 0.8)),)))
    arm = renderer.arm
    assert arm.meshes != []
    renderer.remove(keep_arm=True)
    assert arm.meshes == [] and not arm.root._impl.removed
    after = SceneRenderer(scene, "planar2", None, lambda T: None, arm=arm)
    assert after.arm is arm and after.geometry == ("planar2", (1.0, 0.8))
    after.draw(View(arms=(ArmView("robot", q),)))
    assert arm.sent[1][1] == pytest.approx((1.0, 0.0, 0.0))  # joint 2 at the own l1


def test_bad_or_foreign_geometry_changes_nothing(scene, caplog):
    """A lesson bug (NaN length, another robot's name) is logged; the arm stays as drawn."""
    renderer = SceneRenderer(scene, "planar2", None, lambda T: None)
    q = np.array([0.4, 1.2])
    renderer.draw(View(arms=(ArmView("robot", q),)))
    before = list(renderer.arm.sent)
    for arm in (
        ArmView("robot", q, robot="planar2", link_lengths=(math.nan, 0.8)),
        ArmView("robot", q, robot="planar2", link_lengths=(1.0, 0.8, 0.6)),
        ArmView("robot", np.zeros(7), robot="panda"),
    ):
        renderer.draw(View(arms=(arm,)))
        assert renderer.geometry == ("planar2", (1.0, 0.8)) and renderer.arm.meshes == []
    assert renderer.arm.sent == before
    assert "geometry" in caplog.text or "ignored" in caplog.text


def test_ghosts_follow_their_geometry(scene):
    renderer = SceneRenderer(scene, "planar2", None, lambda T: None)
    q = np.array([0.4, 1.2])
    student = ArmView("robot", q, robot="planar2", link_lengths=(1.0, 0.8))
    for l1 in (1.5, 0.6):
        ghost = ArmView("g", q, (0.2, 0.8, 0.2), 0.5, "planar2", (l1, 0.8))
        renderer.draw(View(arms=(student, ghost)))
        assert _mesh_ends(renderer.ghosts["g"][1])["link1_0"] == pytest.approx(l1)
    renderer.draw(View(arms=(student,)))
    assert renderer.ghosts == {}
