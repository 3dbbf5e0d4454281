"""Shared test settings: a deterministic hypothesis profile, robot fixtures, a private
data directory (no test, and no server a test starts, writes into the user's real one),
and the browser tests' module-scoped ``server``, ``browser`` and ``page`` (one tutor
subprocess, one Chromium, one page per module; helpers in ``browser_support``)."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.dirname(__file__))  # tests/ helpers (jacobian_check, wsclient)


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """(size, mtime) of every file below ``folder`` (empty if it does not exist)."""
    if not folder.is_dir():
        return {}
    return {
        str(f): (f.stat().st_size, f.stat().st_mtime_ns) for f in folder.rglob("*") if f.is_file()
    }


# The user's real data directory, as app.cli.default_db() would find it without this file.
REAL_DATA_DIR = (
    Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share") / "jacobian-tutor"
)
_REAL_BEFORE = _snapshot(REAL_DATA_DIR)
# Every store, server and subprocess of this test run defaults to a temporary data
# directory instead (subprocesses inherit the environment).
TEST_DATA_HOME = Path(tempfile.mkdtemp(prefix="jacobian-tutor-test-data-"))
os.environ["XDG_DATA_HOME"] = str(TEST_DATA_HOME)
# The simplified display meshes (app/simplify.py) are cached in a temp folder kept between
# runs (making them costs ~10 s per robot), never in the user's cache.
os.environ["JACOBIAN_TUTOR_CACHE"] = str(Path(tempfile.gettempdir()) / "jacobian-tutor-test-cache")


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Fail the run if anything wrote into the user's real data directory."""
    after = _snapshot(REAL_DATA_DIR)
    if after != _REAL_BEFORE:
        changed = sorted(
            k for k in after.keys() | _REAL_BEFORE.keys() if after.get(k) != _REAL_BEFORE.get(k)
        )
        print(f"\ntests wrote into the real data directory {REAL_DATA_DIR}: {changed}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


# Derandomized with no example database: the same draws on every run and machine, nothing
# written into the checkout; hypothesis is pinned to a minor release in pyproject.toml, since
# a new release may change what a derandomized run draws.
settings.register_profile(
    "tutor", max_examples=60, deadline=None, derandomize=True, database=None,
    print_blob=True, suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
settings.load_profile("tutor")


# -- the browser tests: one tutor, one Chromium and one page per module -----------------------


@pytest.fixture(scope="module")
def server():
    """A tutor subprocess on a free 127.0.0.1 port for the module's browser tests; skips
    without Chromium or Playwright (fails under CI). A module whose tests read the server's
    sessions overrides it with ``tutor.port`` (the in-process ``tutor``)."""
    from browser_support import require_browser, shots

    require_browser()
    proc, port = shots.start_server()
    yield port
    shots.stop_server(proc)


@pytest.fixture(scope="module")
def tutor():
    """An in-process tutor (one worker) on a free 127.0.0.1 port, for browser tests that
    read its sessions; skips without Chromium or Playwright (fails under CI)."""
    from browser_support import require_browser

    from jacobian_tutor.app.server import TutorServer

    require_browser()
    tutor = TutorServer("127.0.0.1", 0, workers=1)
    tutor.start()
    yield tutor
    tutor.stop()


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium for the module (fresh profile in a temporary directory)."""
    from browser_support import require_browser, shots

    require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = shots.launch(p)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(browser, server):
    """One page on ``server`` shared by the module's tests, which switch lessons with the
    page's own picker (opening a page costs seconds of rendering); ``page.console_errors``
    lists the console errors and uncaught exceptions since it opened."""
    from browser_support import record_console_errors, shots

    p = shots.open_page(browser, server, prepare=record_console_errors)
    yield p
    p.close()


@pytest.fixture(scope="session")
def panda():
    """The Panda, loaded once per test session."""
    from jacobian_tutor.lessons.robots import load

    return load("panda")


# -- PostgreSQL: one throwaway cluster per test session (tests/postgres_support.py) ------------


@pytest.fixture(scope="session")
def postgres():
    """A throwaway PostgreSQL server (skips without PostgreSQL or psycopg; fails under CI)."""
    from postgres_support import Cluster, require_postgres

    cluster = Cluster(require_postgres())
    yield cluster
    cluster.destroy()


@pytest.fixture(params=["sqlite", "postgres"])
def db(request, tmp_path):
    """A fresh progress database on each backend: an SQLite path, a PostgreSQL URL."""
    if request.param == "sqlite":
        return str(tmp_path / "progress.sqlite3")
    return request.getfixturevalue("postgres").new_database()
