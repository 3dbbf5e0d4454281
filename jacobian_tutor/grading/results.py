"""What a grading writes: Gradescope's ``results.json`` and a plain-text report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from jacobian_tutor.grading.grader import GradeResult


def gradescope(result: GradeResult) -> dict[str, Any]:
    """The ``results.json`` dict Gradescope reads: ``score``, ``execution_time``, ``output``
    and ``tests`` (each ``name``, ``score``, ``max_score``, ``output``)."""
    return {
        "score": result.score,
        "execution_time": round(result.seconds, 2),
        "output": f"{result.score:g} / {result.max_score:g} points (poses drawn with seed "
        f"{result.seed}).",
        "visibility": "visible",
        "tests": [
            {
                "name": t.name,
                "score": t.score,
                "max_score": t.max_score,
                "output": t.output,
                "visibility": "visible",
            }
            for t in result.tests
        ],
    }


def report(result: GradeResult) -> str:
    """A plain report for the student or the instructor: one block per test."""
    lines = [
        f"Submission: {result.submission.name}",
        f"Score: {result.score:g} / {result.max_score:g}  (seed {result.seed}, "
        f"graded in {result.seconds:.1f} s)",
        "",
    ]
    for t in result.tests:
        lines.append(f"[{t.score:g}/{t.max_score:g}] {t.name} — {t.function}()")
        lines.extend(f"    {line}" for line in t.output.splitlines())
        lines.append("")
    return "\n".join(lines)


def write(result: GradeResult, results_json: Path, report_txt: Path | None = None) -> None:
    """Write ``results.json`` (and the plain report, if a path is given)."""
    results_json.parent.mkdir(parents=True, exist_ok=True)
    results_json.write_text(
        json.dumps(gradescope(result), indent=2, ensure_ascii=False), encoding="utf-8"
    )
    if report_txt is not None:
        report_txt.write_text(report(result), encoding="utf-8")
