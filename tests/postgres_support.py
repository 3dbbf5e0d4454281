"""A throwaway PostgreSQL cluster for the tests: Debian's binaries, its own data directory
in a temporary folder, a free port on 127.0.0.1, run as the ``postgres`` user when the tests
run as root (``initdb`` refuses root). Started once per test session (conftest's
``postgres`` fixture), stopped at its end; each test gets a fresh database.

Without PostgreSQL (or psycopg) the tests that need it skip with the reason, and fail
under ``CI``.
"""

from __future__ import annotations

import glob
import importlib.util
import itertools
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

BINARIES = "/usr/lib/postgresql/*/bin"


def find_bindir() -> Path | None:
    """The folder of ``initdb`` and ``pg_ctl`` (the newest Debian version), or None."""
    found = sorted(glob.glob(f"{BINARIES}/initdb"), key=lambda p: int(p.split("/")[4]))
    if found:
        return Path(found[-1]).parent
    initdb = shutil.which("initdb")
    return Path(initdb).parent if initdb else None


def require_postgres() -> Path:
    """The binaries' folder, or skip (fail under ``CI``) with the reason."""
    bindir, reason = find_bindir(), None
    if bindir is None:
        reason = "PostgreSQL is not installed (apt-get install postgresql)"
    elif importlib.util.find_spec("psycopg") is None:
        reason = "psycopg is not installed (pip install -e '.[test]')"
    if reason is not None:
        if os.environ.get("CI"):
            pytest.fail(f"the PostgreSQL tests need PostgreSQL under CI: {reason}")
        pytest.skip(reason)
    assert bindir is not None
    return bindir


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Cluster:
    """One PostgreSQL server on 127.0.0.1:``port`` with a data directory of its own."""

    def __init__(self, bindir: Path) -> None:
        self.bindir = bindir
        self.user = "postgres" if os.geteuid() == 0 else None  # run as; None: as ourselves
        self.base = Path(tempfile.mkdtemp(prefix="jacobian-tutor-pg-"))
        self.data = self.base / "data"
        self.port = free_port()
        self._names = itertools.count()
        if self.user is not None:
            entry = pwd.getpwnam(self.user)
            os.chown(self.base, entry.pw_uid, entry.pw_gid)
        self._run("initdb", "-D", str(self.data), "-A", "trust", "-U", "postgres",
                  "-E", "UTF8", "--no-sync")  # fmt: skip
        self.start()

    def _run(self, tool: str, *args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
        command = [str(self.bindir / tool), *args]
        if self.user is not None:
            command = ["runuser", "-u", self.user, "--", *command]
        out = subprocess.run(command, capture_output=True, text=True, timeout=120)
        if check and out.returncode != 0:
            raise RuntimeError(f"{tool} failed ({out.returncode}): {out.stderr or out.stdout}")
        return out

    def start(self) -> None:
        options = f"-p {self.port} -k {self.base} -c listen_addresses=127.0.0.1"
        self._run("pg_ctl", "-D", str(self.data), "-l", str(self.base / "log"),
                  "-o", options, "-w", "-t", "60", "start")  # fmt: skip

    def stop(self, mode: str = "fast") -> None:
        self._run("pg_ctl", "-D", str(self.data), "-m", mode, "-w", "-t", "60", "stop",
                  check=False)  # fmt: skip

    def restart(self, mode: str = "immediate") -> float:
        """Stop the server (``immediate``: like a crash, recovery from the WAL at start)
        and start it again; returns the seconds it was away."""
        t0 = time.monotonic()
        self.stop(mode)
        self.start()
        return time.monotonic() - t0

    def url(self, database: str = "postgres", user: str = "postgres") -> str:
        return f"postgresql://{user}@127.0.0.1:{self.port}/{database}"

    def new_database(self) -> str:
        """A fresh, empty database; its URL."""
        import psycopg

        name = f"t{os.getpid()}_{next(self._names)}"
        with psycopg.connect(self.url(), autocommit=True) as conn:
            conn.execute(f"CREATE DATABASE {name}")
        return self.url(name)

    def destroy(self) -> None:
        self.stop("immediate")
        shutil.rmtree(self.base, ignore_errors=True)
