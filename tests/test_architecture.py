"""The seam: lesson backends never import viser."""

from __future__ import annotations

import subprocess
import sys

from lessons.catalog import _MODULES


def test_lessons_never_import_viser():
    """Importing lessons and every lesson module leaves viser out of sys.modules."""
    mods = ["lessons", "lessons.robots", "lessons.analysis", "lessons.control",
            "lessons.exercises", "lessons.catalog", *_MODULES.values()]  # fmt: skip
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
