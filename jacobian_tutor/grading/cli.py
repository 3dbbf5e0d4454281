"""``jacobian-tutor grade SUBMISSION.py [--results PATH] [--report PATH] [--seed N]
[--timeout S] [--memory MB]``: grade one submission, write results.json and a report."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from jacobian_tutor.grading.grader import grade
from jacobian_tutor.grading.results import report, write
from jacobian_tutor.grading.sandbox import Limits


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="jacobian-tutor grade",
        description="Grade a student's submission (see examples/assignment.md).",
    )
    p.add_argument("submission", help="the student's .py file")
    p.add_argument(
        "--results", default="results.json", help="Gradescope results file (default results.json)"
    )
    p.add_argument("--report", default=None, help="also write the plain report here")
    p.add_argument("--seed", type=int, default=0, help="seed of the test poses (default 0)")
    p.add_argument("--timeout", type=float, default=10.0, help="seconds per test (default 10)")
    p.add_argument("--memory", type=int, default=1024, help="MiB per test (default 1024)")
    return p


def main(argv: Sequence[str]) -> int:
    """Grade; print the report; exit 0 (a graded submission, whatever its score) or 2."""
    args = parser().parse_args(list(argv))
    if not 0.5 <= args.timeout <= 600 or not 128 <= args.memory <= 65536:
        print(
            "jacobian-tutor grade: error: --timeout 0.5..600, --memory 128..65536", file=sys.stderr
        )
        return 2
    limits = Limits(seconds=args.timeout, cpu_seconds=int(args.timeout) + 1, memory_mb=args.memory)
    try:
        result = grade(Path(args.submission), seed=args.seed, limits=limits)
    except FileNotFoundError as exc:
        print(f"jacobian-tutor grade: error: {exc}", file=sys.stderr)
        return 2
    write(result, Path(args.results), Path(args.report) if args.report else None)
    print(report(result))
    print(f"results written to {args.results}")
    return 0
