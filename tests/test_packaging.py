"""What ``pip install .`` ships: every package of app/ and lessons/, subpackages too."""

from __future__ import annotations

from pathlib import Path

import tomllib
from setuptools import find_packages

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_is_installed():
    """A wheel built from pyproject.toml holds every folder with an ``__init__.py`` under
    app/ and lessons/ (a plain ``packages = ["app", "lessons"]`` left out app.classroom,
    app.progress, lessons.framework and lessons.topics.*)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    find = config["packages"]["find"]
    shipped = set(find_packages(str(ROOT), include=find["include"]))
    on_disk = {
        ".".join(("jacobian_tutor", *p.parent.relative_to(ROOT).parts))
        for top in ("app", "lessons")
        for p in (ROOT / top).rglob("__init__.py")
    }
    assert on_disk <= shipped, sorted(on_disk - shipped)
    assert {"jacobian_tutor.app.classroom", "jacobian_tutor.lessons.topics.nullspace"} <= shipped
    assert all(name.split(".")[0] == "jacobian_tutor" for name in shipped), sorted(shipped)


def test_installed_package_has_no_generic_top_level_names(tmp_path):
    """From outside the checkout, ``jacobian_tutor.lessons`` imports and neither ``app`` nor
    ``lessons`` does: the install claims no generic name a student's own ``app.py`` or
    another project could collide with."""
    import subprocess
    import sys

    code = (
        "import importlib.util as u, jacobian_tutor.lessons.robots as r\n"
        "print(u.find_spec('app') is None, u.find_spec('lessons') is None, r.__name__)\n"
    )
    out = subprocess.run(
        [sys.executable, "-I", "-c", code], capture_output=True, text=True, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "True", "jacobian_tutor.lessons.robots"]


def test_no_module_imports_the_old_top_level_names():
    """Every import in the project names ``jacobian_tutor.…``: an ``import lessons.x`` from
    the checkout would load a second copy of the module beside ``jacobian_tutor.lessons.x``."""
    import ast

    offenders = []
    for folder in ("app", "lessons", "tests", "bench", "scripts", "deploy", "jacobian_tutor"):
        for path in (ROOT / folder).rglob("*.py"):
            if folder != "jacobian_tutor" and "jacobian_tutor" in path.parts:
                continue
            for node in ast.walk(ast.parse(path.read_text())):
                names = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                    if isinstance(node, ast.ImportFrom) and not node.level
                    else []
                )
                offenders += [
                    f"{path.relative_to(ROOT)}: {n}"
                    for n in names
                    if n.split(".")[0] in {"app", "lessons"}
                ]
    assert not offenders, offenders
