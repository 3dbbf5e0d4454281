"""How long ``jacobian-tutor grade`` takes per submission (the autograder, issue 21).

Grades the two example submissions ``--repeat`` times each, alternating, and prints the
median wall time per submission, the median time of one test's child process (start,
import numpy and the submission, the calls) and the parent's CPU time per grading.

Usage: ``python bench/grading.py [--repeat 5]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from jacobian_tutor.grading import grade

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    rows: dict[str, list[tuple[float, float, float]]] = {}
    scores: dict[str, float] = {}
    for _ in range(args.repeat):
        for name in ("submission_right.py", "submission_wrong.py"):
            cpu0 = time.process_time()
            result = grade(EXAMPLES / name)
            cpu = time.process_time() - cpu0
            child = statistics.median(t.seconds for t in result.tests)
            rows.setdefault(name, []).append((result.seconds, child, cpu))
            scores[name] = result.score
    print("| submission | score | wall s (median) | one test's child s | parent CPU s |")
    print("|---|---:|---:|---:|---:|")
    for name, runs in rows.items():
        wall, child, cpu = (statistics.median(r[i] for r in runs) for i in range(3))
        print(f"| {name} | {scores[name]:g} | {wall:.2f} | {child:.2f} | {cpu:.2f} |")


if __name__ == "__main__":
    main()
