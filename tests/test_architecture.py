"""The seam: lesson backends never import viser, and the layers of lessons/ stay in order."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import jacobian_tutor.lessons
from jacobian_tutor.lessons.catalog import _MODULES

ALL_MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(jacobian_tutor.lessons.__path__, "jacobian_tutor.lessons.")
)
# The public math and answer-checking contract: never imports the seam or the lessons.
CONTRACT = (
    "jacobian_tutor.lessons.errors",
    "jacobian_tutor.lessons.types",
    "jacobian_tutor.lessons.robots",
    "jacobian_tutor.lessons.planar2",
    "jacobian_tutor.lessons.analysis",
    "jacobian_tutor.lessons.control",
    "jacobian_tutor.lessons.expr",
    "jacobian_tutor.lessons.exercises",
)


def assert_imports_leave_out(modules: list[str], packages: tuple[str, ...], then: str = "") -> None:
    """In a fresh interpreter, import ``modules`` and run the code ``then``: no module of
    ``packages`` (a package or any of its submodules) may have been loaded."""
    code = (
        "import sys, importlib\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        f"{then}\n"
        f"bad = [m for m in sys.modules if any(m == p or m.startswith(p + '.') for p in {packages!r})]\n"
        "assert not bad, bad\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_lessons_never_import_viser():
    """Importing every module under lessons/ and creating every lesson leaves viser out."""
    create_all = "import jacobian_tutor.lessons.catalog as c\nfor i in c.lesson_ids(): c.create(i)"
    assert_imports_leave_out(ALL_MODULES, ("viser",), then=create_all)


def test_layout_has_the_three_layers():
    """lessons/ holds the contract, the seam (framework) and the lessons (topics)."""
    assert (
        "jacobian_tutor.lessons.framework" in ALL_MODULES
        and "jacobian_tutor.lessons.topics" in ALL_MODULES
    )
    for module in _MODULES.values():
        assert module.startswith("jacobian_tutor.lessons.topics."), module
    for module in CONTRACT:
        assert module in ALL_MODULES, module


def test_contract_never_imports_the_seam_or_a_lesson():
    """The math contract imports neither jacobian_tutor.lessons.framework nor jacobian_tutor.lessons.topics."""
    assert_imports_leave_out(
        list(CONTRACT), ("jacobian_tutor.lessons.framework", "jacobian_tutor.lessons.topics")
    )


def test_framework_face_exports_the_submodules_objects():
    """Names importable from jacobian_tutor.lessons.framework are the very objects of its
    submodules, at most 30 of them."""
    import jacobian_tutor.lessons.exercises
    import jacobian_tutor.lessons.exercises.angles
    import jacobian_tutor.lessons.framework as fw
    import jacobian_tutor.lessons.framework.base
    import jacobian_tutor.lessons.framework.history

    assert fw.History is jacobian_tutor.lessons.framework.history.History
    assert fw.Lesson is jacobian_tutor.lessons.framework.base.Lesson
    assert len(fw.__all__) <= 30
    for name in fw.__all__:
        assert hasattr(fw, name), name
    for name in ("check_angle_answer", "AnswerFeedback"):
        assert getattr(jacobian_tutor.lessons.exercises, name) is getattr(
            jacobian_tutor.lessons.exercises.angles, name
        )
