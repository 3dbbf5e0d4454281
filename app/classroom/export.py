"""The instructor's CSV: one file, several tables, each after a ``# title`` row and its
header, separated by a blank row (a spreadsheet shows them one under the other).

- ``# Students and questions``: per student and question: attempts, first try right, passed.
- ``# Questions across the class``: per question: students who tried it, how many were right
  at the first try (and the share in %), attempts, passes.
- ``# Concept check: class`` and ``# Concept check: items`` (with a concept check): the
  class averages before and after, the normalized gain, and each item's.
- ``# Attempts``: every stored attempt (name, lesson, question, passed, time in UTC).

Names pass through :func:`app.names.csv_cell` (no cell starts like a formula).
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Sequence

from jacobian_tutor.app.classroom.concept import ConceptCheck, gains
from jacobian_tutor.app.classroom.stats import class_questions, records
from jacobian_tutor.app.names import csv_cell
from jacobian_tutor.app.progress import Tried


def _stamp(t: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(t)) + f".{int(t % 1 * 1000):03d}Z"


def _num(value: float | None, digits: int = 1) -> str:
    return "" if value is None else f"{value:.{digits}f}"


def class_csv(rows: Sequence[Tried], check: ConceptCheck | None = None) -> str:
    """The CSV of a class from its stored attempts (oldest first)."""
    out = io.StringIO()
    w = csv.writer(out)

    def table(title: str, header: list[str], body: list[list[object]]) -> None:
        if out.tell():
            w.writerow([])
        w.writerow([f"# {title}"])
        w.writerow(header)
        for line in body:
            w.writerow([csv_cell(v) for v in line])

    recs = records(rows)
    table(
        "Students and questions",
        ["name", "lesson", "question", "attempts", "first_try_right", "passed"],
        [
            [r.name, q.lesson, q.exercise, q.attempts, q.first_right, q.passed]
            for r in sorted(recs.values(), key=lambda r: r.name.casefold())
            for q in r.questions.values()
        ],
    )
    table(
        "Questions across the class",
        ["lesson", "question", "students_tried", "right_at_first_try",
         "right_at_first_try_percent", "attempts", "passed"],
        [
            [q.lesson, q.exercise, q.students, q.first_right, _num(q.share), q.attempts, q.passed]
            for q in class_questions(recs.values(), "lesson and question")
        ],
    )  # fmt: skip
    if check is not None:
        g = gains(check, rows)
        table(
            "Concept check: class",
            ["students_before_and_after", "before_percent", "after_percent",
             "normalized_gain", "students_only_before"],
            [[g.students, _num(g.pre if g.students else None),
              _num(g.post if g.students else None), _num(g.gain, 3), g.pre_only]],
        )  # fmt: skip
        table(
            "Concept check: items",
            ["item", "idea", "before_percent", "after_percent", "normalized_gain"],
            [
                [i.item.id, i.item.idea, _num(i.pre if g.students else None),
                 _num(i.post if g.students else None), _num(i.gain, 3)]
                for i in g.items
            ],
        )  # fmt: skip
    table(
        "Attempts",
        ["name", "lesson", "question", "passed", "time"],
        [[r.name, r.lesson, r.exercise, r.passed, _stamp(r.time)] for r in rows],
    )
    return out.getvalue()
