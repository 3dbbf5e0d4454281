"""The grader's child process: import a student's submission and call one function.

Run as ``python -I _child.py REQUEST.json RESULT.json`` by :mod:`jacobian_tutor.grading.sandbox`,
which has set the time and memory limits (``resource.setrlimit``) before this starts. Standard
library and numpy only: the tutor's own modules (the reference answers) and pinocchio are
refused to the submission. The submission's prints go to a bounded buffer, never to the result.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import io
import json
import math
import sys
import time
import traceback

BLOCKED = ("jacobian_tutor", "pinocchio", "pin", "example_robot_data")
PRINT_LIMIT = 2000  # characters of the submission's prints kept


class _Refuse(importlib.abc.MetaPathFinder):
    """Refuses the modules that hold the reference answers."""

    def find_spec(self, name, path=None, target=None):  # type: ignore[no-untyped-def]
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"a submission may not import {name!r} (it holds the answers)")
        return None


class _Bounded(io.TextIOBase):
    """A text stream that keeps the first PRINT_LIMIT characters written to it."""

    def __init__(self) -> None:
        self.kept: list[str] = []
        self.size = 0
        self.dropped = 0

    def write(self, s: str) -> int:
        text = str(s)
        room = PRINT_LIMIT - self.size
        if room > 0:
            self.kept.append(text[:room])
            self.size += min(room, len(text))
        self.dropped += max(0, len(text) - max(room, 0))
        return len(text)

    def text(self) -> str:
        tail = f"\n[... {self.dropped} more characters]" if self.dropped else ""
        return "".join(self.kept) + tail


def _arg(value, np):  # type: ignore[no-untyped-def]
    if isinstance(value, dict) and "array" in value:
        return np.array(value["array"], dtype=float)
    return value


def _plain(value, np):  # type: ignore[no-untyped-def]
    """The returned value as nested lists of floats, or a reason it is not numbers."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        return None, f"returned {type(value).__name__} {str(value)[:80]!r}, not numbers ({exc})"
    if a.dtype != float or a.size > 10_000:
        return None, f"returned an array of shape {a.shape}"
    return {
        "shape": list(a.shape),
        "values": [v if math.isfinite(v) else str(v) for v in a.ravel().tolist()],
    }, None


def _error(exc: BaseException, path: str) -> str:
    """``TypeError: ...`` and the submission's last line in the traceback."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename == path]
    where = f" (line {frames[-1].lineno}: {frames[-1].line})" if frames else ""
    return f"{type(exc).__name__}: {str(exc)[:300]}{where}"


def main() -> None:
    with open(sys.argv[1], encoding="utf-8") as f:
        request = json.load(f)
    out = _Bounded()
    result: dict = {"calls": [], "import_error": None, "missing": False}
    sys.stdout = sys.stderr = out
    sys.meta_path.insert(0, _Refuse())
    path = request["submission"]
    try:
        import numpy as np  # before the submission, so its import is not counted

        spec = importlib.util.spec_from_file_location("submission", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules["submission"] = module
        spec.loader.exec_module(module)
    except BaseException as exc:  # the submission's own failure is the report, not a crash
        if isinstance(exc, KeyboardInterrupt):
            raise
        result["import_error"] = _error(exc, path)
        module = None
    fn = getattr(module, request["function"], None) if module is not None else None
    if module is not None and not callable(fn):
        result["missing"] = True
    elif fn is not None:
        for call in request["calls"]:
            args = [_arg(a, np) for a in call]
            t0 = time.perf_counter()
            try:
                value, bad = _plain(fn(*args), np)
                entry = {"ok": bad is None, "value": value, "error": bad}
            except (Exception, SystemExit) as exc:  # the student's bug, reported per call
                entry = {"ok": False, "value": None, "error": _error(exc, path)}
            entry["seconds"] = time.perf_counter() - t0
            result["calls"].append(entry)
    result["printed"] = out.text()
    with open(sys.argv[2], "w", encoding="utf-8") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
