"""A question a lesson asks, declared once as a class attribute, and its rounds.

``tau = Question("predict τ = (τ1, τ2)", "Check τ", "predicted τ = Jᵀ F",
judge=lambda self: check_torques(self.tau.answer, self.jacobian(), self.force()))``
declares the answer field ``predict_tau``, the Check button ``check_tau`` and the check
``predict_tau``; ``self.tau`` is this lesson's :class:`Asked` (the answer typed, the round,
whether it is revealed). A ``choice=`` (a :class:`~lessons.exercises.choice.MultipleChoice`)
makes the answer a choice of its options, judged by it.

Two modes:

- a **prediction** (the default): what the tutor would show stays hidden until a readable
  answer is committed (:attr:`Asked.revealed`); only the round's first readable commit
  counts. A round is (round number, ``key(lesson)``): ``key`` returns the lesson state the
  question is set by (a posture, a force), so changing it starts a fresh round. With
  ``new_label`` a New-numbers button ``new_<name>`` starts the next round (its numbers from
  :meth:`Asked.rng`); ``reveal(lesson)`` runs once when a commit reveals the round and
  returns text added to the verdict.
- an **exercise** (``retry=True``): nothing is hidden, every Check is judged and recorded.

Every judge returns one :class:`~lessons.exercises.predict.Verdict` (``"invalid"``: the
answer could not be read, nothing is committed), which the lesson base records as the
check's result: the one verdict type from the judge to the panel.

Kept for the next issue (predict-then-verify everywhere): everything a question knows is
here, so what gives its answer away, per-field units, a new round after a wrong committed
answer and per-student seeds are each a keyword of this class and a line of
:meth:`Question.check`.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from jacobian_tutor.lessons.exercises.choice import MultipleChoice
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework import controls as wire
from jacobian_tutor.lessons.framework.declare import Declared, Label, When, label_of
from jacobian_tutor.lessons.framework.formatting import fmt_vector

if TYPE_CHECKING:
    from jacobian_tutor.lessons.framework.base import Lesson

HIDDEN = "hidden until you commit your prediction"
ALREADY_SHOWN = "This round's answer is already shown: press New numbers and predict again."
ANSWERED = "You have already committed this prediction: its answer is shown above."


def already_shown(what: str, *state: str) -> str:
    """The feedback on a Check pressed once a round keyed by the lesson's ``state`` is
    revealed (:attr:`Question.shown`): what is shown, for which state, and what starts a
    fresh round ("posture": moving the arm; anything else: changing it).

    Example: ``already_shown("τ", "posture", "F")`` is "τ is already shown for this posture
    and F: move the arm or change F, then predict again."
    """
    changes = [s for s in state if s != "posture"]
    moves = ["move the arm"] if "posture" in state else []
    if changes:
        moves.append("change " + _listed(changes, "or"))
    round_of = _listed(list(state), "and")
    return f"{what} is already shown for this {round_of}: {' or '.join(moves)}, then predict again."


def _listed(words: list[str], conjunction: str) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} {conjunction} {words[-1]}"


def short(v: np.typing.ArrayLike) -> str:
    """A revealed vector in a verdict: three significant digits, round-off shown as 0."""
    return fmt_vector(np.round(np.asarray(v, dtype=float), 9), ".3g")


@dataclass
class Prediction:
    """The rounds of one predict-then-verify question: its check ``name``, the round and
    which rounds are revealed. ``key`` returns the state that makes a round (None: the
    round number alone); ``shown`` is the verdict on a Check after the answer is shown."""

    name: str
    seed: int = 0
    round: int = 0
    history: list[bool] = field(default_factory=list)  # verdict of each committed round
    key: Callable[[], Hashable] | None = field(default=None, compare=False, repr=False)
    shown: str = ALREADY_SHOWN
    _shown_rounds: set[tuple[int, Hashable]] = field(default_factory=set, repr=False)

    def rng(self) -> np.random.Generator:
        """The generator of this round's numbers (the same numbers for the same round)."""
        return np.random.default_rng(self.seed + self.round)

    def current(self) -> tuple[int, Hashable]:
        """This round: (round number, ``key()``)."""
        return self.round, None if self.key is None else self.key()

    @property
    def revealed(self) -> bool:
        """Whether this round's answer is shown (a readable prediction was committed)."""
        return self.current() in self._shown_rounds

    def reveal(self) -> None:
        """Mark this round's answer shown: no later commit of the round counts."""
        self._shown_rounds.add(self.current())

    def commit(self, verdict: Verdict) -> Verdict:
        """Commit a verdict and return what counts: ``"invalid"`` (nothing revealed or
        counted) for an unreadable answer or a round already shown (then with
        :attr:`shown`), else ``verdict``, which reveals the round and counts once."""
        if self.revealed:
            return Verdict("invalid", self.shown)
        if verdict.status == "invalid":
            return verdict
        self.reveal()
        self.history.append(verdict.correct)
        return verdict

    def renew(self) -> None:
        """New numbers: the next round, hidden again."""
        self.round += 1


@dataclass
class Asked:
    """One lesson's state of a :class:`Question`: what is typed or chosen (``answer``; the
    parts' in ``answers``) and its rounds (``prediction``)."""

    question: Question
    answer: str
    answers: dict[str, str]
    prediction: Prediction
    options: tuple[str, ...] = ()  # a choice's options in this lesson

    @property
    def revealed(self) -> bool:
        """Whether this round's answer is shown."""
        return self.prediction.revealed

    @property
    def round(self) -> int:
        """This round's number (what numbered rounds draw from)."""
        return self.prediction.round

    def rng(self) -> np.random.Generator:
        """The generator of this round's numbers."""
        return self.prediction.rng()

    @property
    def chosen(self) -> bool:
        """Whether the answer can be committed: typed, or a choice past its placeholder."""
        return not self.options or self.answer != self.options[0]

    def renew(self) -> None:
        """The next round: new numbers, hidden again, the answer cleared."""
        self.prediction.renew()
        self.answer = ""
        self.answers.update(dict.fromkeys(self.answers, ""))


class Question(Declared):
    """A question the lesson asks and judges (see the module docstring).

    Args:
        label: The answer field's label (or a function of the lesson: one that states this
            round's numbers).
        check_label: The Check button's label.
        description: The check as listed with the lesson's checks.
        choice: A multiple choice: the answer is one of its options, judged by it (or a
            function of the lesson giving it: a question that differs by robot).
        judge: ``judge(lesson) -> Verdict`` of a typed answer (``lesson.<attr>.answer``).
        placeholder: Shown in an empty answer field.
        group: The GUI folder of its controls.
        key: ``key(lesson)``: the state a round is set by (None: one round per number).
        shown: The verdict on a Check once the round is shown.
        reveal: ``reveal(lesson) -> str``: run when a commit reveals the round.
        new_label: The New-numbers button's label ("": no numbered rounds).
        parts: ``(name, label)`` of each typed part (several fields, one Check).
        retry: An exercise: nothing hidden, every Check recorded.
        seed: Seeds the rounds' generator.
        name: The stem of its names (default: the attribute): the button ``check_<name>``
            and ``new_<name>``, the check ``predict_<name>``.
        check: The check's name (default ``predict_<name>``).
        field: The answer field's name (default: the check's).
        when: ``when(lesson)``: whether the lesson asks it (None: always).
    """

    def __init__(
        self,
        label: Label,
        check_label: str,
        description: str,
        *,
        choice: MultipleChoice | Callable[[Any], MultipleChoice] | None = None,
        judge: Callable[[Any], Verdict] | None = None,
        placeholder: str = "",
        group: str = "exercises",
        key: Callable[[Any], Hashable] | None = None,
        shown: str = "",
        reveal: Callable[[Any], str] | None = None,
        new_label: str = "",
        parts: tuple[tuple[str, Label], ...] = (),
        retry: bool = False,
        seed: int = 0,
        name: str = "",
        check: str = "",
        field: str = "",
        when: When | None = None,
    ) -> None:
        if (choice is None) == (judge is None):
            raise TypeError("a Question takes either choice= or judge=")
        self.label, self.check_label, self.description = label, check_label, description
        self.choice, self.judge, self.placeholder, self.group = choice, judge, placeholder, group
        self.key, self.reveal, self.new_label = key, reveal, new_label
        self.parts, self.retry, self.seed = tuple(parts), retry, seed
        self.shown = shown or (ALREADY_SHOWN if new_label else ANSWERED)
        self.name, self.check, self.field, self.when = name, check, field, when

    def __set_name__(self, owner: type, attr: str) -> None:
        super().__set_name__(owner, attr)
        self.check = self.check or f"predict_{self.name}"
        self.field = self.field or self.check

    def choice_of(self, lesson: Lesson) -> MultipleChoice | None:
        """Its multiple choice in ``lesson`` (None: a typed answer)."""
        if self.choice is None or isinstance(self.choice, MultipleChoice):
            return self.choice
        return self.choice(lesson)

    @property
    def button(self) -> str:
        """The Check button's name."""
        return f"check_{self.name}"

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        if lesson is None:
            return self
        asked = lesson.__dict__.get(self.attr)
        if asked is None:
            key = None if self.key is None else partial(self.key, lesson)
            prediction = Prediction(self.check, self.seed, key=key, shown=self.shown)
            choice = self.choice_of(lesson)
            options = choice.options if choice is not None else ()
            answer = options[0] if options else ""
            answers = dict.fromkeys((n for n, _ in self.parts), "")
            asked = Asked(self, answer, answers, prediction, options)
            lesson.__dict__[self.attr] = asked
        return asked

    # -- what the lesson base asks of a declaration -----------------------------------------
    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        asked: Asked = self.__get__(lesson)
        g = self.group
        fields: tuple[wire.Control, ...]
        if self.parts:
            fields = tuple(
                wire.TextField(n, label_of(lb, lesson), asked.answers[n], self.placeholder, group=g)
                for n, lb in self.parts
            )
        elif asked.options:
            label = label_of(self.label, lesson)
            fields = (wire.Choice(self.field, label, asked.options, asked.answer, group=g),)
        else:
            label = label_of(self.label, lesson)
            fields = (wire.TextField(self.field, label, asked.answer, self.placeholder, group=g),)
        check = wire.Button(self.button, self.check_label, group=g, check=self.check)
        new = (wire.Button(f"new_{self.name}", self.new_label, group=g),) if self.new_label else ()
        return (*fields, check, *new)

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        asked: Asked = self.__get__(lesson)
        if self.parts:
            return {n: partial(asked.answers.__setitem__, n) for n in asked.answers}

        def set_answer(text: str) -> None:
            asked.answer = str(text)

        return {self.field: set_answer}

    def actions_of(self, lesson: Lesson) -> Mapping[str, Callable[[], None]]:
        asked: Asked = self.__get__(lesson)
        new = {f"new_{self.name}": asked.renew} if self.new_label else {}
        return {self.button: partial(self.check_answer, lesson), **new}

    def checks_of(self, lesson: Lesson) -> tuple[tuple[str, str], ...]:
        return ((self.check, self.description),)

    def prediction_of(self, lesson: Lesson) -> Prediction | None:
        """Its rounds in ``lesson`` (None for an exercise: nothing to hide)."""
        return None if self.retry else self.__get__(lesson).prediction

    def check_answer(self, lesson: Lesson) -> None:
        """The Check button: judge the answer, commit the verdict (a prediction) and record
        it as the check's result."""
        asked: Asked = self.__get__(lesson)
        choice = self.choice_of(lesson)
        if choice is not None:
            verdict = choice.verdict(asked.answer)
        else:
            assert self.judge is not None
            verdict = self.judge(lesson)
        if self.retry:
            lesson.record(self.check, verdict)
            return
        if verdict.status != "invalid" and not asked.chosen:
            verdict = replace(verdict, status="invalid")
        committed = asked.prediction.commit(verdict)
        if self.reveal is not None:
            revealed = committed is verdict and verdict.status != "invalid"
            extra = self.reveal(lesson) if revealed else ""
            message = (committed.message + extra).strip()
            if message != committed.message:
                committed = replace(committed, message=message)
        lesson.record(self.check, committed)
