"""Command line: ``jacobian-tutor [--host H] [--port P] [--no-browser] [--lesson ID]
[--robot NAME] [--list]``.

Starts the server on 127.0.0.1 (a free port by default), prints the URL and opens the
browser. Bad flags or names print one line and exit with code 2.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
import webbrowser
from collections.abc import Sequence

from app.registry import Registry
from app.server import TutorServer
from lessons.errors import InputError
from lessons.robots import available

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
    p.add_argument("-v", "--verbose", action="store_true", help="log more")
    return p


def list_lessons(registry: Registry) -> str:
    """The text of ``--list``: lessons (id, title, goal, robots), then robots."""
    lines = ["Lessons:"]
    for e in registry.entries.values():
        lines.append(f"  {e.id:20s} {e.title}")
        lines.append(f"  {'':20s} goal: {e.goal}")
        lines.append(f"  {'':20s} robots: {', '.join(e.robots)}")
    for lesson_id, error in registry.broken.items():
        lines.append(f"  {lesson_id:20s} (failed to load: {error})")
    lines.append("Robots:")
    lines.append("  " + ", ".join(available()))
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tutor; returns the process exit code."""
    args = parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    if not 0 <= args.port <= 65535:
        return _fail(f"--port must be in 0..65535, got {args.port}")
    if args.robot is not None and args.robot not in available():
        return _fail(f"unknown robot {args.robot!r}; choose one of: {', '.join(available())}")
    try:
        registry = Registry(extra_modules=args.lesson_module)
    except ImportError as exc:
        return _fail(f"--lesson-module: {exc}")
    if args.list:
        print(list_lessons(registry))
        return 0
    try:
        tutor = TutorServer(args.host, args.port, args.lesson, args.robot, registry)
    except InputError as exc:
        return _fail(str(exc))
    try:
        tutor.start()
    except OSError as exc:
        return _fail(f"cannot serve on {args.host}:{args.port}: {exc}")
    if args.port and tutor.port != args.port:
        print(f"{PROG}: port {args.port} is taken; using {tutor.port}", flush=True)
    if args.host in ("", "0.0.0.0", "::"):
        print(f"{PROG}: listening on every interface (no authentication!)", flush=True)
    print(f"{PROG}: serving at {tutor.url} (Ctrl-C to stop)", flush=True)
    print(tutor.url, flush=True)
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


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _fail(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2
