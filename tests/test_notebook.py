"""Lessons in a notebook: ``jacobian_tutor.show`` serves the very lesson object it returns,
browsers follow it when code drives it, a static fallback, and docs/notebook.ipynb executed
by a real kernel (nbclient + ipykernel) with its outputs checked."""

from __future__ import annotations

import asyncio
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from wsclient import TutorClient

from jacobian_tutor import notebook

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "docs" / "notebook.ipynb"


@pytest.fixture
def live():
    yield
    notebook.stop()


def _slider(client: TutorClient, label: str) -> float | None:
    element = client.find_gui(label)
    return None if element is None or element.value is None else float(element.value)


def _shows(client: TutorClient, label: str, value: float) -> bool:
    shown = _slider(client, label)
    return shown is not None and abs(shown - value) < 0.01


async def _follows(port: int, drive, expected_q1_deg: float) -> TutorClient:
    """Connect a client, then ``drive()``; wait until its q1 slider shows the new angle."""
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: _slider(c, "q1 [°]") is not None, 60)
    drive()
    await client.wait_for(lambda c: _shows(c, "q1 [°]", expected_q1_deg), 30)
    return client


def test_import_stays_light():
    """``import jacobian_tutor`` imports neither numpy, viser nor pinocchio; ``show`` is
    there all the same."""
    code = (
        "import sys, jacobian_tutor\n"
        "heavy = [m for m in ('numpy', 'viser', 'pinocchio') if m in sys.modules]\n"
        "print(heavy, callable(jacobian_tutor.show))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.split() == ["[]", "True"], out.stderr


def test_the_browser_shows_the_returned_lesson_and_follows_it(live):
    """The session a browser opens holds the very object ``show`` returned, and a joint set
    from code reaches the browser's slider; the server is reused by the next ``show``."""
    lesson = notebook.show("singularity-lock", robot="planar2", display=False)
    tutor = notebook.tutor()

    async def run() -> None:
        drive = lambda: lesson.set_joints(np.radians([40.0, 0.0]))  # noqa: E731
        client = await _follows(tutor.server.port, drive, 40.0)
        (session,) = tutor.server.sessions.values()
        assert session.lesson is lesson
        assert lesson.current_analysis().rank == 1  # stretched
        await client.close()

    asyncio.run(run())
    again = notebook.show("jacobian-2dof", display=False)
    assert notebook.tutor() is tutor and again is not lesson
    assert tutor.server.lesson_id == "jacobian-2dof"


def test_unknown_lesson_is_a_clear_error(live):
    """A lesson id that is not in the catalog is refused with the valid choice named."""
    from jacobian_tutor.lessons.errors import InputError

    with pytest.raises(InputError, match="nope"):
        notebook.show("nope", display=False)


def test_static_fallback_needs_no_server():
    """``static_scene_html`` is viser's self-contained viewer (the page in ``srcdoc``) of the
    arm; ``static_html`` the lesson's readouts; neither leaves a server running."""
    from jacobian_tutor.lessons.catalog import create

    lesson = create("singularity-lock", "planar2")
    lesson.set_joints(np.radians([30.0, 0.0]))
    page = notebook.static_scene_html(lesson, 300)
    assert page.startswith('<iframe class="jacobian-tutor-static" srcdoc="') and len(page) > 10_000
    table = notebook.static_html(lesson)
    assert "rank J" in table and "1 of 2" in table
    assert notebook._tutor is None


def _require_kernel() -> None:
    missing = [
        m for m in ("nbclient", "ipykernel", "nbformat") if importlib.util.find_spec(m) is None
    ]
    if missing:
        reason = f"{', '.join(missing)} not installed (pip install -e '.[test]')"
        if os.environ.get("CI"):
            pytest.fail(f"the notebook test needs a kernel under CI: {reason}")
        pytest.skip(reason)


@pytest.mark.slow
def test_example_notebook_runs_in_a_kernel_and_the_iframe_follows():
    """docs/notebook.ipynb runs cell by cell in a real kernel: the first cell shows an
    IFrame on 127.0.0.1; a client opening that URL sees the lesson, and the next cell's
    ``set_joints`` moves its slider; the printed readouts are the stretched arm's; the static
    cell shows viser's self-contained viewer."""
    _require_kernel()
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(
        nb, timeout=240, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}
    )
    code = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"]
    with client.setup_kernel(env={**os.environ, "PYTHONPATH": str(ROOT)}):
        client.execute_cell(nb.cells[code[0]], code[0])
        html = "".join(o.get("data", {}).get("text/html", "") for o in nb.cells[code[0]].outputs)
        match = re.search(r'<iframe[^>]*src="http://127\.0\.0\.1:(\d+)/"', html)
        assert match, nb.cells[code[0]].outputs
        port = int(match.group(1))

        async def run() -> None:
            drive = lambda: client.execute_cell(nb.cells[code[1]], code[1])  # noqa: E731
            ws = await TutorClient.connect(port)
            await ws.wait_for(lambda c: _slider(c, "q1 [°]") is not None, 60)
            await asyncio.get_running_loop().run_in_executor(None, drive)
            await ws.wait_for(lambda c: _shows(c, "q1 [°]", 30.0), 30)
            assert _shows(ws, "q2 [°]", 0.0)
            await ws.close()

        asyncio.run(run())
        for i in code[2:]:
            client.execute_cell(nb.cells[i], i)
    printed = "".join(o.get("text", "") for o in nb.cells[code[1]].outputs)
    assert "rank 1" in printed and "σ: 1.970, 0.000" in printed, printed
    assert "rank 2 mu 0.8" in "".join(o.get("text", "") for o in nb.cells[code[2]].outputs)
    static = "".join(o.get("data", {}).get("text/html", "") for o in nb.cells[code[3]].outputs)
    assert 'class="jacobian-tutor-static" srcdoc=' in static and "J at θ" in static
    errors = [
        o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"
    ]
    assert not errors, errors
