"""Lessons in a Jupyter notebook: ``jacobian_tutor.show("singularity-lock", robot="planar2")``.

:func:`show` starts (once per kernel; later calls reuse it) a tutor server in the kernel on
127.0.0.1 and a free port, in background threads, and shows the live lesson in the cell (an
IFrame). It returns the lesson object itself, the headless :class:`~jacobian_tutor.lessons.
framework.Lesson` the cell draws: an instructor drives it from code (``set_joints``,
``set_joint``, ``set_control``, ``press``, ``set_target``, ``reset``) and reads
``lesson.view()``, and every browser showing it redraws at once. Where the browser cannot
reach the kernel's port (``static=True``, or the server cannot start), the cell gets a
static rendering instead: the arm at the lesson's pose in viser's self-contained scene
viewer (``scene.show()``) and the lesson's readouts as a table.

The server's lessons are the catalog's; a lesson shown with :func:`show` is pinned: a
browser that opens it (the cell's IFrame, or the printed URL) gets that very object.
"""

from __future__ import annotations

import contextlib
import functools
import html
import io
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.framework import Lesson

# The methods that change a lesson; after each, the browsers showing it redraw.
DRIVERS = ("set_joints", "set_joint", "set_control", "press", "set_target", "reset")


class PinnedRegistry(Registry):
    """The catalog, where a pinned ``(lesson id, robot)`` gives its one lesson object."""

    def __init__(self) -> None:
        super().__init__()
        self.pinned: dict[tuple[str, str], Lesson] = {}

    def create(self, lesson_id: str, robot: str | None = None) -> Lesson:
        key = (lesson_id, self.check_robot(lesson_id, robot))
        found = self.pinned.get(key)
        return found if found is not None else super().create(lesson_id, robot)


class NotebookTutor:
    """A tutor server in the kernel (127.0.0.1, a free port) and the lessons it pins.

    Args:
        port: TCP port (0: a free one).
    """

    def __init__(self, port: int = 0) -> None:
        from jacobian_tutor.app.server import TutorServer

        self.registry = PinnedRegistry()
        self.server = TutorServer(
            "127.0.0.1", port, lesson_id=None, registry=self.registry, workers=1
        )
        self.server.start()

    @property
    def url(self) -> str:
        """The page's URL."""
        return self.server.url

    def pin(self, lesson_id: str, robot: str | None) -> Lesson:
        """A new lesson ``lesson_id`` on ``robot``, the one new browsers now open."""
        robot_name = self.registry.check_robot(lesson_id, robot)
        lesson = Registry.create(self.registry, lesson_id, robot_name)
        self.registry.pinned[(lesson_id, robot_name)] = lesson
        self.server.lesson_id, self.server.robot = lesson_id, robot_name
        for name in DRIVERS:
            method = getattr(lesson, name)
            setattr(lesson, name, self._following(lesson, method))
        return lesson

    def _following(self, lesson: Lesson, method: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(method)
        def drive(*args: Any, **kwargs: Any) -> Any:
            result = method(*args, **kwargs)
            self.redraw(lesson)
            return result

        return drive

    def redraw(self, lesson: Lesson) -> None:
        """Have every browser that shows ``lesson`` draw it again (its next frame)."""
        with self.server._lock:
            sessions = [s for s in self.server.sessions.values() if s.lesson is lesson]
        for session in sessions:
            session.refresh()

    def stop(self) -> None:
        """Stop the server (the kernel's lessons stay usable headless)."""
        self.server.stop()


_lock = threading.Lock()
_tutor: NotebookTutor | None = None


def tutor() -> NotebookTutor:
    """The kernel's tutor server, started on first use."""
    global _tutor
    with _lock:
        if _tutor is None:
            _tutor = NotebookTutor()
        return _tutor


def stop() -> None:
    """Stop the kernel's tutor server, if one runs (the next :func:`show` starts another)."""
    global _tutor
    with _lock:
        if _tutor is not None:
            _tutor.stop()
            _tutor = None


def show(
    lesson_id: str = "jacobian-2dof",
    robot: str | None = None,
    *,
    height: int = 640,
    static: bool = False,
    display: bool = True,
) -> Lesson:
    """Show a live lesson in the notebook cell and return it.

    Args:
        lesson_id: A lesson of the catalog (``jacobian-tutor --list``).
        robot: One of the robots the lesson offers (None: its first).
        height: The cell's height in pixels.
        static: Show a static rendering (no server), for a browser that cannot reach the
            kernel's port.
        display: Show anything in the cell (False: only start the server, e.g. in tests).

    Returns:
        The lesson the cell shows (drive it from code; browsers showing it follow).

    Raises:
        InputError: ``lesson_id`` or ``robot`` is unknown.
    """
    if static:
        from jacobian_tutor.lessons.catalog import create

        lesson = create(lesson_id, robot)
        if display:
            _display_static(lesson, height)
        return lesson
    try:
        live = tutor()
    except OSError as exc:  # no port for a server in this kernel: the static view
        from jacobian_tutor.lessons.catalog import create

        lesson = create(lesson_id, robot)
        if display:
            _display_html(f"<p>jacobian-tutor: no live server ({html.escape(str(exc))}).</p>")
            _display_static(lesson, height)
        return lesson
    lesson = live.pin(lesson_id, robot)
    if display:
        _display_live(live.url, height)
    return lesson


def _display_live(url: str, height: int) -> None:
    from IPython.display import IFrame, display

    display(IFrame(src=url, width="100%", height=height))


def _display_html(text: str) -> None:
    from IPython.display import HTML, display

    display(HTML(text))


def static_html(lesson: Lesson) -> str:
    """The lesson's readouts as an HTML table (title, checks), for a static cell."""
    view = lesson.view()
    rows = "".join(
        f"<tr><td>{html.escape(r.label)}</td><td>{html.escape(r.text)}</td></tr>"
        for r in view.readouts
    )
    progress = html.escape(view.progress_text())
    return (
        f'<div class="jacobian-tutor-static"><b>{html.escape(lesson.title)}</b> '
        f"({html.escape(lesson.robot.name)}, static view: drive the lesson from code and "
        f"show it again)<table>{rows}</table><p>{progress}</p></div>"
    )


def _display_static(lesson: Lesson, height: int) -> None:
    _display_html(static_scene_html(lesson, height) + static_html(lesson))


def static_scene_html(lesson: Lesson, height: int = 480) -> str:
    """viser's self-contained scene viewer (an IFrame whose ``srcdoc`` holds the page) of
    the arm at the lesson's pose: needs no server once made (viser's ``scene.show()``, as
    HTML, so a script never opens a browser)."""
    import viser

    from jacobian_tutor.app.meshes import geometry_parts
    from jacobian_tutor.app.sanitize import rgb8, wxyz

    robot = lesson.robot
    arm = next((a for a in lesson.view().arms if a.name == "robot"), None)
    poses = robot.joint_poses(arm.q if arm is not None else robot.neutral())
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        server.scene.add_grid("/grid", width=6.0, height=6.0, cell_size=0.1, plane="xy")
        for part in geometry_parts(robot.name, robot.link_lengths):
            T = poses[part.joint - 1] if part.joint > 0 else np.eye(4)
            server.scene.add_mesh_simple(
                f"/arm/{part.name}",
                part.vertices,
                part.faces,
                color=rgb8(part.color),
                wxyz=wxyz(T[:3, :3]),
                position=T[:3, 3],
            )
        page = server.get_scene_serializer().as_html()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    return (
        f'<iframe class="jacobian-tutor-static" srcdoc="{html.escape(page, quote=True)}" '
        f'width="100%" height="{int(height)}" style="border:none"></iframe>'
    )
