"""Command line: ``jacobian-tutor [serve] [--host H] [--port P] [--no-browser] [--lesson ID]
[--robot NAME] [--list] [--code C | --no-code] [--instructor-code C] [--db PATH]
[--workers N] [--urdf PATH --ee-frame NAME [--package-dir DIR] [--urdf-name NAME]]``.

Without ``serve``: a tutor for one person on 127.0.0.1 (a free port by default); it prints
the URL and opens the browser. With ``serve``: a classroom server (default 0.0.0.0:8080, no
browser) that prints the URL, a class access code every student must type with their name,
and an instructor code that opens the dashboard (both kept in the database: a restart
reuses them). Progress goes to an SQLite file or a PostgreSQL server (``--db``).
``jacobian-tutor grade SUBMISSION.py`` grades a submission (:mod:`jacobian_tutor.grading`).
``serve`` runs ``--workers`` tutor processes on the one port (default: one per core,
:mod:`app.workers`), one class across all of them.
Bad flags or names print one line and exit with code 2.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sqlite3
import sys
import threading
import webbrowser
from collections.abc import Sequence
from pathlib import Path

from jacobian_tutor.app.classroom import ClassConfig, new_code
from jacobian_tutor.app.classroom.concept import DEFAULT_FILE as DEFAULT_CHECK
from jacobian_tutor.app.classroom.concept import load_check
from jacobian_tutor.app.classroom.config import check_code
from jacobian_tutor.app.limits import quiet_repeats, raise_open_files
from jacobian_tutor.app.progress import DB_ERRORS, BadDatabase, open_store
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.app.viser_internals.guard import Budget
from jacobian_tutor.app.workers import (
    WorkerPool,
    WorkerSettings,
    default_workers,
    reuse_port_supported,
)
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.robots import available, register_urdf
from jacobian_tutor.lessons.urdf import UrdfError

log = logging.getLogger(__name__)

PROG = "jacobian-tutor"


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump) and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        print(f"{PROG}: error: {message} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Interactive tutor for manipulator Jacobians.")
    p.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=0, help="TCP port (default 0: a free port)")
    p.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    p.add_argument("--lesson", metavar="ID", help="lesson to start in (see --list)")
    p.add_argument("--robot", metavar="NAME", help="robot to start with (see --list)")
    p.add_argument("--list", action="store_true", help="list lessons and robots, then exit")
    p.add_argument(
        "--lesson-module",
        metavar="MODULE",
        action="append",
        default=[],
        help="also offer the lesson(s) of this importable module (LESSON or LESSONS)",
    )
    p.add_argument("--code", metavar="CODE", help="class access code (serve: default random)")
    p.add_argument(
        "--no-code", action="store_true", help="classroom without an access code (trusted LAN)"
    )
    p.add_argument(
        "--instructor-code", metavar="CODE", help="code that opens the dashboard (serve: random)"
    )
    p.add_argument("--code-file", metavar="PATH", help="read the class code from this file")
    p.add_argument(
        "--instructor-code-file", metavar="PATH", help="read the instructor code from this file"
    )
    p.add_argument(
        "--db",
        metavar="PATH|URL",
        default=None,
        help=f"progress database: an SQLite file (default {default_db()}) or a"
        " postgresql://user@host:port/dbname URL (a class over several machines)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help=f"serve: tutor processes on the one port (default: one per core, {default_workers()})",
    )
    p.add_argument("--urdf", metavar="PATH", help="offer your own arm from this URDF file")
    p.add_argument("--ee-frame", metavar="NAME", help="--urdf: the end-effector frame (a link)")
    p.add_argument(
        "--package-dir",
        metavar="DIR",
        action="append",
        default=[],
        help="--urdf: a folder holding package:// meshes (repeatable)",
    )
    p.add_argument("--urdf-name", metavar="NAME", help="--urdf: the arm's name in the tutor")
    p.add_argument(
        "--public-name",
        metavar="NAME",
        action="append",
        default=[],
        help="a host name students reach this server by (repeat; IP addresses, localhost "
        "and a --host name always pass): requests for any other name are refused",
    )
    p.add_argument(
        "--per-address",
        type=int,
        default=Budget().per_address,
        metavar="N",
        help=f"serve: websockets one address may hold (default {Budget().per_address}; "
        "raise it for a class behind one NAT address)",
    )
    p.add_argument(
        "--concept-check",
        metavar="FILE",
        nargs="?",
        const=str(DEFAULT_CHECK),
        default=None,
        help="ask a concept check before and after the lessons (serve; FILE: your own items,"
        " default the bundled app/classroom/concept_check.toml)",
    )
    p.add_argument("-v", "--verbose", action="store_true", help="log more")
    return p


def default_db() -> Path:
    """``$XDG_DATA_HOME/jacobian-tutor/progress.sqlite3`` (``~/.local/share`` by default)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "jacobian-tutor" / "progress.sqlite3"


CODE_ENV, INSTRUCTOR_CODE_ENV = "JACOBIAN_TUTOR_CODE", "JACOBIAN_TUTOR_INSTRUCTOR_CODE"


def _code_from(flag: str, value: str | None, file: str | None, env: str) -> str | None:
    """A code from its flag, else its file (first line), else its environment variable;
    checked for strength (:func:`app.classroom.config.check_code`)."""
    source = flag
    if value is None and file is not None:
        try:
            value = Path(file).read_text(encoding="utf-8").strip().splitlines()[0]
        except (OSError, UnicodeDecodeError, IndexError) as exc:
            raise InputError(f"{flag}-file {file}: cannot read a code ({exc})") from exc
        source = f"{flag}-file"
    if value is None and os.environ.get(env):
        value, source = os.environ[env].strip(), f"${env}"
    if value is None:
        return None
    try:
        return check_code(value, source)
    except ValueError as exc:
        raise InputError(str(exc)) from exc


def class_config(args: argparse.Namespace, serve: bool) -> ClassConfig:
    """The class from the flags: codes (generated when serving) and the progress store.

    A code may come from its flag, a file (``--code-file``) or the environment
    (``JACOBIAN_TUTOR_CODE``, ``JACOBIAN_TUTOR_INSTRUCTOR_CODE``), which keeps it out of
    the process list; a weak code is refused.
    """
    code = _code_from("--code", args.code, args.code_file, CODE_ENV)
    if code is not None and args.no_code:
        raise InputError("--code and --no-code exclude each other")
    instructor_code = _code_from(
        "--instructor-code", args.instructor_code, args.instructor_code_file, INSTRUCTOR_CODE_ENV
    )
    classroom = serve or code is not None or args.no_code or bool(instructor_code)
    concept = None
    if args.concept_check is not None:  # checked before anything is opened
        if not classroom:
            raise InputError("--concept-check is for a class (serve)")
        concept = load_check(args.concept_check)
    db = args.db or default_db()
    try:
        store = open_store(db)
    except BadDatabase as exc:
        raise InputError(f"--db {exc}") from exc
    except (OSError, sqlite3.Error) as exc:
        raise InputError(f"--db {db}: {exc}") from exc
    class_code = None if args.no_code else code
    instructor = instructor_code or (new_code(10) if classroom else None)
    if serve:  # kept in the database: a restart, or another machine on it, reuses them
        try:
            if not args.no_code:
                class_code = store.keep_code("class_code", code or new_code(), code is not None)
            instructor = store.keep_code(
                "instructor_code", instructor or new_code(10), instructor_code is not None
            )
        except DB_ERRORS as exc:
            store.close()
            raise InputError(f"--db {store.where}: cannot keep the class codes: {exc}") from exc
    if class_code and instructor and class_code.upper() == instructor.upper():
        store.close()
        raise InputError("the class code and the instructor code must differ")
    budget = Budget(per_address=args.per_address)
    return ClassConfig(
        store, class_code, instructor, ask_name=classroom, budget=budget, concept=concept
    )


def list_lessons(registry: Registry) -> str:
    """The text of ``--list``: lessons (id, title, goal, robots), then each robot some lesson
    offers with the lessons that offer it."""
    lines = ["Lessons:"]
    for e in registry.entries.values():
        lines.append(f"  {e.id:20s} {e.title}")
        lines.append(f"  {'':20s} goal: {e.goal}")
        lines.append(f"  {'':20s} robots: {', '.join(e.robots)}")
    for lesson_id, error in registry.broken.items():
        lines.append(f"  {lesson_id:20s} (failed to load: {error})")
    lines.append("Robots (and the lessons that offer them):")
    for robot in registry.robots():
        lines.append(f"  {robot:20s} {', '.join(registry.offering(robot))}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tutor; returns the process exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "grade":  # the autograder (jacobian_tutor.grading), no server
        from jacobian_tutor.grading.cli import main as grade

        return grade(argv[1:])
    serve = bool(argv) and argv[0] == "serve"
    if serve:
        argv = argv[1:]
        defaults = {"--host": "0.0.0.0", "--port": "8080"}
        given = {a.split("=")[0] for a in argv}
        argv = [x for k, v in defaults.items() if k not in given for x in (k, v)] + argv
    args = parser().parse_args(argv)
    if serve:
        args.no_browser = True
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    quiet_repeats()  # a visitor's flood of bad messages cannot fill the log
    if serve:
        os.umask(0o077)  # the progress database, its journal and exports: 0600
        before, now = raise_open_files()
        if now > before:
            log.info("open-file limit raised from %d to %d", before, now)
    if not 0 <= args.port <= 65535:
        return _fail(f"--port must be in 0..65535, got {args.port}")
    if not 1 <= args.per_address <= 100_000:
        return _fail(f"--per-address must be in 1..100000, got {args.per_address}")
    urdf = _own_arm(args)
    if isinstance(urdf, int):
        return urdf
    if args.robot is not None and args.robot not in available():
        return _fail(f"unknown robot {args.robot!r}; choose one of: {', '.join(available())}")
    try:
        registry = Registry(extra_modules=args.lesson_module)
    except ImportError as exc:
        return _fail(f"--lesson-module: {exc}")
    if args.list:
        print(list_lessons(registry))
        return 0
    workers = 1
    if args.workers is not None:
        if not serve:
            return _fail("--workers is for serve (a class); the local tutor is one process")
        if not 1 <= args.workers <= 256:
            return _fail(f"--workers must be in 1..256, got {args.workers}")
    if serve:
        workers = args.workers if args.workers is not None else default_workers()
        if workers > 1 and not reuse_port_supported():
            print(f"{PROG}: this system cannot share a port (SO_REUSEPORT): one worker")
            workers = 1
    try:
        config = class_config(args, serve)
        if workers > 1:
            return _serve_workers(args, config, workers)
        tutor = TutorServer(
            args.host,
            args.port,
            args.lesson,
            args.robot,
            registry,
            config=config,
            public_names=tuple(args.public_name),
        )
    except InputError as exc:
        return _fail(str(exc))
    try:
        tutor.start()
    except OSError as exc:
        return _fail(f"cannot serve on {args.host}:{args.port}: {exc.strerror or exc}")
    if args.host in ("", "0.0.0.0", "::"):
        print(f"{PROG}: listening on every interface (no authentication!)", flush=True)
    print(f"{PROG}: serving at {tutor.url} (Ctrl-C to stop)", flush=True)
    _print_class(config)
    if not args.no_browser:
        webbrowser.open(tutor.url)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        print(f"\n{PROG}: stopping", flush=True)
    finally:
        tutor.stop()
    return 0


def _print_class(config: ClassConfig) -> None:
    if config.ask_name:
        code = config.class_code or "none (--no-code)"
        print(f"{PROG}: class code: {code}   instructor code: {config.instructor_code}")
        print(f"{PROG}: progress in {config.store.where if config.store else '(not kept)'}")
        if config.concept is not None:
            check = config.concept
            print(f"{PROG}: concept check: {len(check.items)} items from {check.path}")


def _serve_workers(args: argparse.Namespace, config: ClassConfig, workers: int) -> int:
    """``serve`` with several worker processes on one port (:mod:`app.workers`)."""
    assert config.store is not None
    settings = WorkerSettings(
        host=args.host,
        port=args.port,
        lesson=args.lesson,
        robot=args.robot,
        lesson_modules=tuple(args.lesson_module),
        class_code=config.class_code,
        instructor_code=config.instructor_code,
        db=config.store.path,
        concept=config.concept,
        verbose=args.verbose,
        urdf=_urdf_spec(args),
        public_names=tuple(args.public_name),
        per_address=args.per_address,
    )
    config.store.close()  # each worker opens the file itself
    try:
        pool = WorkerPool(settings, workers)
    except OSError as exc:
        return _fail(f"cannot serve on {args.host}:{args.port}: {exc}")
    stop = threading.Event()
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        try:
            pool.start()
        except RuntimeError as exc:
            return _fail(str(exc))
        host = "127.0.0.1" if args.host in ("", "0.0.0.0", "::") else args.host
        url = f"http://{host}:{pool.port}/"
        if args.host in ("", "0.0.0.0", "::"):
            print(f"{PROG}: listening on every interface (no authentication!)", flush=True)
        print(f"{PROG}: {workers} worker processes share the port", flush=True)
        print(f"{PROG}: serving at {url} (Ctrl-C to stop)", flush=True)
        _print_class(config)
        pool.watch(stop)
        return _fail("every worker process has stopped")
    except KeyboardInterrupt:
        print(f"\n{PROG}: stopping", flush=True)
        return 0
    finally:
        stop.set()
        pool.stop()


def _urdf_spec(args: argparse.Namespace) -> tuple[str, str, tuple[str, ...], str | None] | None:
    if args.urdf is None:
        return None
    return (args.urdf, args.ee_frame, tuple(args.package_dir), args.urdf_name)


def _own_arm(args: argparse.Namespace) -> tuple[str, ...] | int:
    """Register ``--urdf``'s arm (offered by every lesson taking a spatial arm); its
    warnings are printed; an exit code 2 when it cannot be used."""
    spec = _urdf_spec(args)
    if spec is None:
        if args.ee_frame or args.package_dir or args.urdf_name:
            return _fail("--ee-frame, --package-dir and --urdf-name go with --urdf")
        return ()
    if not args.ee_frame:
        return _fail("--urdf needs --ee-frame NAME (the end effector's link)")
    try:
        name, warnings = register_urdf(*spec)
    except UrdfError as exc:
        return _fail(f"--urdf: {exc}")
    for warning in warnings:
        print(f"{PROG}: warning: {args.urdf}: {warning}", file=sys.stderr)
    print(f"{PROG}: your arm {name!r} is offered in the lessons that take a spatial arm")
    return (name,)


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _fail(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2
