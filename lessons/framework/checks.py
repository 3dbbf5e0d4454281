"""The record of a lesson's checks (:class:`ChecksMixin`), which
:class:`lessons.framework.base.Lesson` extends: which checks passed, their feedback and
verdicts, the questions and predictions a lesson holds (:mod:`lessons.framework.predict`),
and committing a judged prediction."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar, TypeVar

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework.predict import Prediction, Question
from jacobian_tutor.lessons.framework.view import Check

if TYPE_CHECKING:
    from jacobian_tutor.lessons.robots import Robot

T = TypeVar("T")


class ChecksMixin:
    """The record of a lesson's exercise checks, kept apart from the lesson contract
    (:class:`lessons.framework.base.Lesson` extends it): which checks passed, the feedback
    and verdict of each latest attempt, the questions and predictions the lesson holds, and
    committing a judged prediction. A lesson calls :meth:`pass_check`,
    :meth:`commit_prediction` and :meth:`read_answer` from its own checks; the base's
    ``actions()`` and ``press`` use :meth:`judge_question` and :meth:`predictions`, its
    ``view()`` :meth:`checks`, and the app :meth:`restore_passed` and :meth:`progress_key`.
    """

    id: ClassVar[str]
    robots: ClassVar[tuple[str, ...]]
    shared_checks: ClassVar[frozenset[str]]
    if TYPE_CHECKING:
        robot: Robot

        def check_names(self) -> tuple[tuple[str, str], ...]: ...

    def __init__(self) -> None:
        self.passed: dict[str, bool] = {}
        self.feedback: dict[str, str] = {}
        self.last_verdict: dict[str, bool] = {}

    def questions(self) -> tuple[Question, ...]:
        """The questions (:class:`Question`) the lesson asks: by default every one it holds
        as an attribute, in the order they were set (in ``__init__``)."""
        return tuple(v for v in vars(self).values() if isinstance(v, Question))

    def judge_question(self, question: Question) -> None:
        """Check ``question``: run its judge and commit what it returns
        (:meth:`Question.judged`, :meth:`commit_prediction`); a judge that returns None has
        already said why nothing counts. (The Check button of a revealed round never gets
        here: :meth:`press` refuses it first.)"""
        judged = question.judged()
        if judged is None:
            return
        if question.retry:
            self.pass_check(question.check, judged[0], judged[1])
            return
        if question.reveal is None:
            self.commit_prediction(question.prediction, *judged)
            return
        ok, feedback, readable = judged
        verdict = Verdict(("correct" if ok else "wrong") if readable else "invalid", feedback)
        ok, text, revealed = question.prediction.commit(verdict)
        if revealed:
            text += question.reveal()
        self.pass_check(question.check, ok, text.strip())

    def pass_check(self, name: str, ok: bool, feedback: str) -> None:
        """Record one check's result (a pass is kept once earned; ``feedback`` explains
        this attempt, and a failed attempt after a pass says so)."""
        earlier = self.passed.get(name, False)
        self.passed[name] = earlier or ok
        self.last_verdict[name] = bool(ok)
        self.feedback[name] = feedback if ok or not earlier else f"(Passed earlier.) {feedback}"

    def progress_key(self, name: str) -> str:
        """The key check ``name`` is kept under in a student's progress: ``name@robot``
        when the lesson offers several robots and the question differs by robot (not in
        ``shared_checks``), else ``name`` (what every key was before robots counted)."""
        if len(self.robots) > 1 and name not in self.shared_checks:
            return f"{name}@{self.robot.name}"
        return name

    def predictions(self) -> tuple[Prediction, ...]:
        """The lesson's predict-then-verify exercises: every :class:`Prediction` it holds as
        an attribute, and the :attr:`Question.prediction` of every :class:`Question` that is
        not ``retry`` (:meth:`press` gates their Check buttons)."""
        held = (v for v in vars(self).values() if isinstance(v, Prediction))
        return (*held, *(q.prediction for q in self.questions() if not q.retry))

    def commit_prediction(
        self, prediction: Prediction, ok: bool, feedback: str, readable: bool = True
    ) -> bool:
        """Commit a prediction judged ``(ok, feedback)`` and record its check: only the
        round's first readable commit counts (:meth:`Prediction.commit`); ``readable=False``
        (e.g. a choice left at "(choose one)") commits nothing. Returns whether the answer
        was revealed now (the lesson then shows what was hidden)."""
        verdict = Verdict(("correct" if ok else "wrong") if readable else "invalid", feedback)
        ok, text, revealed = prediction.commit(verdict)
        self.pass_check(prediction.name, ok, text)
        return revealed

    def read_answer(
        self, check: str, read: Callable[[], T], prefix: str = "Could not read your answer: "
    ) -> T | None:
        """``read()`` a typed answer (e.g. ``lambda: parse_vector(self.text, 3)``). If it
        cannot be read (:class:`InputError`, which includes ``ExpressionError``), fail
        ``check`` with ``prefix + reason + "."`` and return None; otherwise return the value."""
        try:
            return read()
        except InputError as exc:
            self.pass_check(check, False, f"{prefix}{exc}.")
            return None

    def restore_passed(self, name: str, feedback: str = "passed on an earlier visit") -> None:
        """Mark check ``name`` passed from a stored result (the app's progress store), keeping
        any feedback it already has. Raises :class:`InputError` for a check it does not have."""
        if name not in {n for n, _ in self.check_names()}:
            raise InputError(f"lesson {self.id!r} has no check {name!r}")
        self.passed[name] = True
        self.feedback.setdefault(name, feedback)

    def checks(self) -> tuple[Check, ...]:
        """Each check of :meth:`check_names` as the view shows it: passed, the latest
        feedback and verdict, and the key the progress store keeps it under."""
        return tuple(
            Check(
                n,
                label,
                self.passed.get(n, False),
                self.feedback.get(n, ""),
                self.last_verdict.get(n),
                self.progress_key(n),
            )
            for n, label in self.check_names()
        )
