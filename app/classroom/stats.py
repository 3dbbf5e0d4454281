"""What the dashboard derives from the stored attempts: per student and question the
attempts and the first try, who is stuck, and per question the share right at the first try.

The attempts table holds one row per changed verdict (:mod:`app.classroom.recorder`): a new
wrong answer is a new row, the same wrong answer checked again is not. So "attempts" here
counts distinct verdicts, the first row of a question is its first try, and the rows since
a student's last pass are their wrong answers in a row. Concept-check answers (lessons
under :data:`app.classroom.concept.PREFIX`) are not exercises and are left out.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from jacobian_tutor.app.classroom.concept import PREFIX
from jacobian_tutor.app.progress import Tried

STUCK_WRONG = 3  # wrong answers in a row (no pass between) that make a student stuck
STUCK_IDLE = 300.0  # seconds in a lesson without a pass that make a student stuck


@dataclass
class Question:
    """One student's record on one question (lesson, exercise)."""

    lesson: str
    exercise: str
    attempts: int = 0
    first_right: bool = False
    passed: bool = False


@dataclass
class Record:
    """One student's attempts, derived from their rows (oldest first)."""

    token: str
    name: str
    questions: dict[tuple[str, str], Question] = field(default_factory=dict)
    wrong_in_a_row: int = 0  # wrong rows since the last pass (any question)
    last_wrong: tuple[str, str] | None = None  # the question of the latest wrong row
    last_pass: float | None = None  # time of the latest pass

    @property
    def attempts(self) -> int:
        return sum(q.attempts for q in self.questions.values())

    @property
    def first_right(self) -> int:
        return sum(q.first_right for q in self.questions.values())

    @property
    def first_wrong(self) -> int:
        return sum(not q.first_right for q in self.questions.values())


def records(rows: Iterable[Tried]) -> dict[str, Record]:
    """Per student token, their :class:`Record` (exercises only, no concept check)."""
    out: dict[str, Record] = {}
    for r in rows:
        if r.lesson.startswith(PREFIX):
            continue
        rec = out.setdefault(r.token, Record(r.token, r.name))
        key = (r.lesson, r.exercise)
        q = rec.questions.get(key)
        if q is None:
            q = rec.questions[key] = Question(r.lesson, r.exercise, first_right=r.passed)
        q.attempts += 1
        q.passed = q.passed or r.passed
        if r.passed:
            rec.wrong_in_a_row, rec.last_wrong, rec.last_pass = 0, None, r.time
        else:
            rec.wrong_in_a_row += 1
            rec.last_wrong = key
    return out


def stuck_reason(record: Record | None, since: float, now: float) -> str | None:
    """Why a connected student looks stuck (None: they do not): :data:`STUCK_WRONG` wrong
    answers in a row, or no pass for :data:`STUCK_IDLE` seconds since ``since`` (when they
    were first seen in their current lesson) or their last pass, whichever is later."""
    if record is not None and record.wrong_in_a_row >= STUCK_WRONG:
        where = f" on {record.last_wrong[1]}" if record.last_wrong else ""
        return f"{record.wrong_in_a_row} wrong in a row{where}"
    last = max(since, record.last_pass or 0.0) if record is not None else since
    idle = now - last
    if idle >= STUCK_IDLE:
        return f"no progress for {int(idle // 60)} min"
    return None


@dataclass(frozen=True)
class ClassQuestion:
    """One question across the class: who tried it, who got it right at the first try."""

    lesson: str
    exercise: str
    students: int
    first_right: int
    attempts: int
    passed: int

    @property
    def share(self) -> float:
        """Per cent of the students who tried it that were right at the first try."""
        return 100.0 * self.first_right / self.students if self.students else 0.0


SORTS = {
    "right at first try (lowest first)": lambda q: (q.share, q.lesson, q.exercise),
    "attempts per student (most first)": lambda q: (-q.attempts / q.students, q.share),
    "lesson and question": lambda q: (q.lesson, q.exercise),
}


def class_questions(recs: Iterable[Record], sort: str = next(iter(SORTS))) -> list[ClassQuestion]:
    """Every question someone tried, across the class, in the order ``sort`` names."""
    tally: dict[tuple[str, str], list[int]] = {}
    for rec in recs:
        for key, q in rec.questions.items():
            t = tally.setdefault(key, [0, 0, 0, 0])
            t[0] += 1
            t[1] += q.first_right
            t[2] += q.attempts
            t[3] += q.passed
    found = [ClassQuestion(le, ex, *t) for (le, ex), t in tally.items()]
    return sorted(found, key=SORTS.get(sort, SORTS[next(iter(SORTS))]))
