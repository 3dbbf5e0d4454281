"""The dashboard's tables as markdown, from derived records (no GUI, no database).

Every name and id shown goes through :func:`app.names.markdown_text`; no internal id (a
token, a backend) is ever shown. A stuck student's row is highlighted.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from jacobian_tutor.app.classroom.concept import ConceptCheck, Gains
from jacobian_tutor.app.classroom.stats import ClassQuestion, Record
from jacobian_tutor.app.names import markdown_text as text

STUCK_MARK = (
    '<span style="background:#ffd8d8;color:#a00000;font-weight:700;padding:0 4px;'
    'border-radius:3px">STUCK</span>'
)


@dataclass(frozen=True)
class Row:
    """One connected student as the students' table shows them."""

    name: str
    lesson: str
    passed_here: int
    checks: int
    record: Record | None
    stuck: str | None  # why, or None
    tabs: int = 1  # sessions of this student open now (each is a row)
    concept: str = ""  # "before ✓", "before ✓ after ✓", ...


def students_table(rows: Sequence[Row], backends: int = 1) -> str:
    """Connected students, the stuck ones first: lesson, passes, attempts, first tries
    (with several backends, how many: a count, never their ids)."""
    if not rows:
        return "_no students connected_"
    ordered = sorted(rows, key=lambda r: (r.stuck is None, r.name.casefold()))
    stuck = sum(r.stuck is not None for r in rows)
    lines = [
        "| student | lesson | passed here | attempts | first try ✓ / ✗ | wrong in a row | |",
        "|:--|:--|--:|--:|:-:|--:|:--|",
    ]
    for r in ordered:
        rec = r.record
        attempts = rec.attempts if rec else 0
        first = f"{rec.first_right} / {rec.first_wrong}" if rec else "0 / 0"
        wrong = rec.wrong_in_a_row if rec else 0
        flag = f"{STUCK_MARK} {text(r.stuck)}" if r.stuck else ""
        name = text(r.name) + (f" (open {r.tabs} times)" if r.tabs > 1 else "")
        if r.concept:
            flag = (flag + " " if flag else "") + r.concept  # fixed text of ours
        lines.append(
            f"| {name} | {text(r.lesson)} | {r.passed_here} of {r.checks} | {attempts} |"
            f" {first} | {wrong} | {flag} |"
        )
    head = f"**{len(rows)} student(s) connected**"
    if backends > 1:
        head = f"**{len(rows)} student(s) connected on {backends} backends**"
    if stuck:
        head += f", **{stuck} stuck**"
    return head + "\n\n" + "\n".join(lines)


def questions_table(questions: Sequence[ClassQuestion]) -> str:
    """Each question across the class: the share right at the first try (the ideas that
    failed show first in the default order)."""
    if not questions:
        return "_no answers yet_"
    lines = [
        "| lesson | question | tried | right at first try | attempts per student | passed |",
        "|:--|:--|--:|--:|--:|--:|",
    ]
    for q in questions:
        lines.append(
            f"| {text(q.lesson)} | {text(q.exercise)} | {q.students} |"
            f" {q.share:.0f} % ({q.first_right}) | {q.attempts / q.students:.1f} | {q.passed} |"
        )
    return "\n".join(lines)


def detail_table(records: Sequence[Record]) -> str:
    """Every student and question: attempts, first try right or wrong, passed."""
    lines = [
        "| student | lesson | question | attempts | first try | passed |",
        "|:--|:--|:--|--:|:-:|:-:|",
    ]
    for rec in sorted(records, key=lambda r: r.name.casefold()):
        for q in rec.questions.values():
            lines.append(
                f"| {text(rec.name)} | {text(q.lesson)} | {text(q.exercise)} | {q.attempts} |"
                f" {'✓' if q.first_right else '✗'} | {'✓' if q.passed else ''} |"
            )
    return "\n".join(lines) if len(lines) > 2 else "_no answers yet_"


def _pct(value: float | None) -> str:
    return "—" if value is None else f"{value:.0f} %"


def gains_table(check: ConceptCheck, g: Gains) -> str:
    """The class's normalized gain and the per-item table."""
    if not g.students:
        head = "_No student has answered the concept check before and after yet._"
        if g.pre_only:
            head += f" {g.pre_only} answered it before the lessons."
        return head
    gain = "—" if g.gain is None else f"{g.gain:.2f}"
    lines = [
        f"**Normalized gain ⟨g⟩ = {gain}** (class average {g.pre:.0f} % before, "
        f"{g.post:.0f} % after; {g.students} student(s) answered both"
        + (f", {g.pre_only} only before" if g.pre_only else "")
        + ")",
        "",
        "| idea | item | before | after | g |",
        "|:--|:--|--:|--:|--:|",
    ]
    for ig in g.items:
        item_gain = "—" if ig.gain is None else f"{ig.gain:.2f}"
        lines.append(
            f"| {text(ig.item.idea)} | {text(ig.item.id)} | {_pct(ig.pre)} | {_pct(ig.post)} |"
            f" {item_gain} |"
        )
    return "\n".join(lines)
