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
        ".".join(p.parent.relative_to(ROOT).parts)
        for top in ("app", "lessons")
        for p in (ROOT / top).rglob("__init__.py")
    }
    assert on_disk <= shipped, sorted(on_disk - shipped)
    assert {"app.classroom", "lessons.topics.nullspace"} <= shipped
    assert not any(name.startswith(("tests", "bench", "scripts")) for name in shipped)
