"""Running a student's function in a separate process, with time and memory limits.

A submission never runs in the grader's process: :func:`run_calls` starts
``python -I _child.py`` in a new session, with ``resource.setrlimit`` applied in the child
before it starts (CPU seconds, address space, file size, no core dumps), waits at most the
wall-time limit and kills the child's whole process group after that. The child sends back
only numbers (JSON in a file of its own); what the submission prints is kept apart, bounded.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CHILD = Path(__file__).with_name("_child.py")
OUTPUT_LIMIT = 4 * 2**20  # bytes the child may write to any file (its stdout included)


@dataclass(frozen=True)
class Limits:
    """What one child process may use.

    Attributes:
        seconds: Wall-clock seconds for importing the submission and all of one test's calls.
        cpu_seconds: CPU seconds (RLIMIT_CPU); the kernel stops the child past it.
        memory_mb: Address space in MiB (RLIMIT_AS): a larger allocation raises MemoryError.
    """

    seconds: float = 10.0
    cpu_seconds: int = 10
    memory_mb: int = 1024


@dataclass
class Run:
    """What one child returned.

    Attributes:
        calls: One dict per call made (``ok``, ``value`` {shape, values}, ``error``, ``seconds``).
        failure: Why the child gave no (complete) answer: timeout, killed, import error.
        missing: The submission defines no such function.
        printed: The first characters the submission printed.
        seconds: Wall time of the child.
    """

    calls: list[dict[str, Any]] = field(default_factory=list)
    failure: str | None = None
    missing: bool = False
    printed: str = ""
    seconds: float = 0.0


def _limit(limits: Limits) -> None:
    """In the child, before it runs anything: the resource limits."""
    mem = limits.memory_mb * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
    cpu = max(1, int(limits.cpu_seconds))
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
    resource.setrlimit(resource.RLIMIT_FSIZE, (OUTPUT_LIMIT, OUTPUT_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _encode(arg: Any) -> Any:
    if hasattr(arg, "tolist") and getattr(arg, "ndim", 0) > 0:
        return {"array": arg.tolist()}
    return float(arg) if hasattr(arg, "dtype") else arg


def run_calls(
    submission: Path, function: str, calls: Sequence[Sequence[Any]], limits: Limits
) -> Run:
    """Import ``submission`` in a child process and call ``function(*args)`` for each call.

    Args:
        submission: The student's ``.py`` file.
        function: Name of the function to call.
        calls: Argument lists (numpy arrays and floats).
        limits: Time and memory limits of the child.

    Returns:
        The :class:`Run`; every failure of the submission is in it, never raised.
    """
    env = {
        "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
        "OPENBLAS_NUM_THREADS": "1",  # one thread: a small address space, no oversubscription
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "LANG": "C.UTF-8",
    }
    with tempfile.TemporaryDirectory(prefix="jt-grade-") as tmp:
        request, result, log = Path(tmp, "request.json"), Path(tmp, "result.json"), Path(tmp, "out")
        request.write_text(
            json.dumps(
                {
                    "submission": str(submission.resolve()),
                    "function": function,
                    "calls": [[_encode(a) for a in call] for call in calls],
                }
            ),
            encoding="utf-8",
        )
        t0 = time.perf_counter()
        with open(log, "wb") as out:
            child = subprocess.Popen(
                [sys.executable, "-I", str(CHILD), str(request), str(result)],
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=out,
                cwd=tmp,
                env=env,
                start_new_session=True,
                preexec_fn=lambda: _limit(limits),
            )
            try:
                code = child.wait(timeout=limits.seconds)
            except subprocess.TimeoutExpired:
                code = None
            finally:
                _kill_group(child)
        run = Run(seconds=time.perf_counter() - t0)
        if code is None:
            run.failure = f"took longer than {limits.seconds:g} s (stopped: an endless loop?)"
            return run
        if code < 0:
            sig = signal.Signals(-code).name
            reasons = {
                "SIGXCPU": f"used more than {limits.cpu_seconds} s of CPU time (stopped)",
                "SIGXFSZ": "printed or wrote too much output (stopped)",
                "SIGKILL": "was killed (out of memory?)",
            }
            run.failure = reasons.get(sig, f"crashed ({sig})")
            return run
        try:
            data = json.loads(result.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            tail = log.read_bytes()[-300:].decode("utf-8", "replace").strip()
            run.failure = (
                f"stopped before answering (exit code {code}){': ' + tail if tail else ''}"
            )
            return run
    run.calls = list(data.get("calls", []))
    run.missing = bool(data.get("missing"))
    run.printed = str(data.get("printed", ""))
    if data.get("import_error"):
        run.failure = f"could not be imported: {data['import_error']}"
    return run


def _kill_group(child: subprocess.Popen[bytes]) -> None:
    """Kill the child and anything it started (its own session), then reap it."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    child.wait()
