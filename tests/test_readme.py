"""The README's headless API example runs as written."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_examples_run():
    """Every ```python block of the README runs without error, and prints what it claims."""
    blocks = python_blocks()
    assert len(blocks) >= 2
    for code in blocks:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
    first = subprocess.run([sys.executable, "-c", blocks[0]], capture_output=True, text=True)
    lines = first.stdout.splitlines()
    assert lines[0] == "1 0.0 inf"
    assert lines[-1] == "7 panda_hand_tcp 6"
    assert any(line.startswith("False ") for line in lines)  # the wrong answer is caught
    assert "True True" in lines
