"""The seam: lesson backends never import viser."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import lessons
from lessons.catalog import _MODULES


def test_lessons_never_import_viser():
    """Importing lessons and every lesson module leaves viser out of sys.modules."""
    helpers = [f"lessons.{m.name}" for m in pkgutil.iter_modules(lessons.__path__)]
    mods = ["lessons", *sorted(helpers), *_MODULES.values()]
    code = (
        "import sys, importlib\n"
        f"for m in {mods!r}: importlib.import_module(m)\n"
        "import lessons.catalog as c\n"
        "for i in c.lesson_ids(): c.create(i)\n"
        "bad = [m for m in sys.modules if m == 'viser' or m.startswith('viser.')]\n"
        "assert not bad, bad\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_moved_names_stay_importable_from_their_old_modules():
    """Helpers split out of lessons.base and lessons.exercises are the same objects there."""
    import lessons.angle_answer
    import lessons.base
    import lessons.exercises
    import lessons.history
    import lessons.inputs

    for name in ("as_float", "as_transform", "control_value", "TEXT_MAX_LENGTH"):
        assert getattr(lessons.base, name) is getattr(lessons.inputs, name)
    assert lessons.base.History is lessons.history.History
    for name in ("check_angle_answer", "AnswerFeedback"):
        assert getattr(lessons.exercises, name) is getattr(lessons.angle_answer, name)
