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

The guarantees of issue 19 are keywords here: every prediction has a New-round button
(no dead end: a wrong committed answer is told ``answer(lesson)`` or a choice's right
option with its explanation, and ``situation(lesson)`` sets up the next round), ``unit=``
and ``expected=`` (an answer in another unit is named, not counted), ``hides=`` (what the
view leaves out until the round is committed), ``inputs=`` and ``formula=`` (the readouts
the answer is computed from, and how: numbers as displayed give a passing answer).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from jacobian_tutor.lessons.exercises.choice import MultipleChoice
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.exercises.units import unit_slip
from jacobian_tutor.lessons.framework import controls as wire
from jacobian_tutor.lessons.framework.declare import Declared, Label, When, label_of
from jacobian_tutor.lessons.framework.formatting import fmt_vector

if TYPE_CHECKING:
    from jacobian_tutor.lessons.framework.base import Lesson

HIDDEN = "hidden until you commit your prediction"
ALREADY_SHOWN = "This round's answer is already shown: press New numbers and predict again."
ANSWERED = "This round is over: press New round and predict again."
NEW_ROUND = "New round"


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
    student: int = 0  # the student's seed (Lesson.set_student): 0 for no one in particular
    history: list[bool] = field(default_factory=list)  # verdict of each committed round
    key: Callable[[], Hashable] | None = field(default=None, compare=False, repr=False)
    shown: str = ALREADY_SHOWN
    _shown_rounds: set[tuple[int, Hashable]] = field(default_factory=set, repr=False)
    _ended: dict[tuple[int, Hashable], str] = field(default_factory=dict, repr=False)

    def rng(self) -> np.random.Generator:
        """The generator of this round's numbers: the same for the same student and round,
        another for another student (with no student: from ``seed + round`` alone)."""
        if self.student:
            return np.random.default_rng((self.seed, self.student, self.round))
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

    def end(self, text: str) -> None:
        """Keep ``text`` (the right answer and why) as what a later Check of this round
        repeats (:meth:`over`)."""
        self._ended[self.current()] = text

    def over(self) -> str:
        """The feedback on a Check of a round already shown: the round's right answer (when
        its question gave one, :meth:`end`), then :attr:`shown`."""
        ended = self._ended.get(self.current(), "")
        if not ended:
            return self.shown
        keyed = "" if self.shown == ANSWERED else f" {self.shown}"  # what else starts a round
        return f"This round is over. {ended}{keyed}"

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
    def shown_options(self) -> tuple[str, ...]:
        """A choice's options as this round shows them: the placeholder first, the others in
        the declared order in round 0 and shuffled in each new round (another situation:
        where the right one sits is not remembered)."""
        options = self.options
        if not options or self.round == 0:
            return options
        rest = list(options[1:])
        order = np.random.default_rng((self.question.seed, self.round, 1)).permutation(len(rest))
        return (options[0], *(rest[i] for i in order))

    @property
    def chosen(self) -> bool:
        """Whether the answer can be committed: typed, or a choice past its placeholder."""
        return not self.options or self.answer != self.options[0]

    def renew(self) -> None:
        """The next round: new numbers, hidden again, the answer cleared."""
        self.prediction.renew()
        self.answer = self.options[0] if self.options else ""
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
        new_label: The New-round button's label (default :data:`NEW_ROUND`); every
            prediction has one, so a wrong committed answer is never a dead end.
        parts: ``(name, label)`` of each typed part (several fields, one Check).
        retry: An exercise: nothing hidden, every Check recorded.
        seed: Seeds the rounds' generator.
        name: The stem of its names (default: the attribute): the button ``check_<name>``
            and ``new_<name>``, the check ``predict_<name>``.
        check: The check's name (default ``predict_<name>``).
        field: The answer field's name (default: the check's).
        when: ``when(lesson)``: whether the lesson asks it (None: always).
        answer: ``answer(lesson) -> str``: this round's right answer as the tutor displays
            it (a choice's is its right option). A wrong committed answer is told it, and
            nothing in the view shows it before the commit.
        unit: The unit a typed answer is asked in (:data:`~lessons.exercises.units.NO_UNIT`
            for a pure number), shown in the field's label.
        expected: ``expected(lesson)``: this round's right numbers in ``unit``; an answer that
            is them in another unit (cm for m, a fraction for %) is told so, not counted.
        hides: Names of readouts, plots, overlays, arms and named messages that give the
            answer away: the view leaves them out until the round is committed.
        situation: ``situation(lesson)``: sets up another situation (a posture, a force)
            when the student asks for a new round.
        inputs: Names of the readouts whose numbers, as displayed before the commit, the
            answer is computed from (e.g. ``("sigma",)`` for 1/σmin).
        formula: ``formula(lesson, *numbers)``: the right answer from those readouts'
            numbers (one array per name, as the readout's text shows them): the judge
            must pass it, as computed and typed to three significant digits.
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
        answer: Callable[[Any], str] | None = None,
        unit: str | None = None,
        expected: Callable[[Any], Any] | None = None,
        hides: tuple[str, ...] = (),
        situation: Callable[[Any], None] | None = None,
        inputs: tuple[str, ...] = (),
        formula: Callable[..., Any] | None = None,
    ) -> None:
        if (choice is None) == (judge is None):
            raise TypeError("a Question takes either choice= or judge=")
        self.label, self.check_label, self.description = label, check_label, description
        self.choice, self.judge, self.placeholder, self.group = choice, judge, placeholder, group
        self.key, self.reveal = key, reveal
        self.new_label = "" if retry else new_label or NEW_ROUND
        self.parts, self.retry, self.seed = tuple(parts), retry, seed
        self.shown = shown or (ALREADY_SHOWN if new_label else ANSWERED)
        self.name, self.check, self.field, self.when = name, check, field, when
        self.answer, self.unit, self.expected = answer, unit, expected
        self.hides, self.situation = tuple(hides), situation
        if bool(inputs) != (formula is not None):
            raise TypeError("a Question's inputs= and formula= come together")
        self.inputs, self.formula = tuple(inputs), formula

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

    @property
    def new_button(self) -> str:
        """The New-round button's name ("" for an exercise)."""
        return f"new_{self.name}" if self.new_label else ""

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        if lesson is None:
            return self
        asked = lesson.__dict__.get(self.attr)
        if asked is None:
            key = None if self.key is None else partial(self.key, lesson)
            prediction = Prediction(self.check, self.seed, key=key, shown=self.shown)
            prediction.student = getattr(lesson, "student", 0)
            answers = dict.fromkeys((n for n, _ in self.parts), "")
            asked = Asked(self, "", answers, prediction)
            # kept before the choice is made: a choice may read its own round and generator
            lesson.__dict__[self.attr] = asked
            choice = self.choice_of(lesson)
            if choice is not None and choice.options:
                asked.options, asked.answer = choice.options, choice.options[0]
        return asked

    # -- what the question knows of its answer ---------------------------------------------
    def answer_of(self, lesson: Lesson) -> str | None:
        """This round's right answer as displayed (None: the question does not say)."""
        if self.answer is not None:
            return self.answer(lesson)
        choice = self.choice_of(lesson)
        return None if choice is None else choice.options[choice.right]

    def ended_text(self, lesson: Lesson) -> str:
        """What a wrong committed answer is told after its own verdict: the right answer,
        why (a choice's explanation), and how to go on."""
        right = self.answer_of(lesson)
        said = f"The right answer: {right}." if right is not None else ""
        choice = self.choice_of(lesson)
        if choice is not None:
            said += f" {choice.feedback[choice.right]}"
        return f"{said} Press «{self.new_label}» to predict in another situation.".strip()

    def labelled(self, label: str) -> str:
        """The field's label naming its unit (unless it already does)."""
        if self.unit is None or self.unit in label:
            return label
        return f"{label} [{self.unit}]"

    # -- what the lesson base asks of a declaration -----------------------------------------
    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        asked: Asked = self.__get__(lesson)
        g = self.group
        fields: tuple[wire.Control, ...]
        if self.parts:
            fields = tuple(
                wire.TextField(
                    n,
                    self.labelled(label_of(lb, lesson)),
                    asked.answers[n],
                    self.placeholder,
                    group=g,
                )  # fmt: skip
                for n, lb in self.parts
            )
        elif asked.options:
            label = label_of(self.label, lesson)
            fields = (wire.Choice(self.field, label, asked.shown_options, asked.answer, group=g),)
        else:
            label = self.labelled(label_of(self.label, lesson))
            fields = (wire.TextField(self.field, label, asked.answer, self.placeholder, group=g),)
        check = wire.Button(self.button, self.check_label, group=g, check=self.check)
        new = (wire.Button(self.new_button, self.new_label, group=g),) if self.new_label else ()
        return (*fields, check, *new)

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        asked: Asked = self.__get__(lesson)
        if self.parts:
            return {n: partial(asked.answers.__setitem__, n) for n in asked.answers}

        def set_answer(text: str) -> None:
            asked.answer = str(text)

        return {self.field: set_answer}

    def actions_of(self, lesson: Lesson) -> Mapping[str, Callable[[], None]]:
        new = {self.new_button: partial(self.new_round, lesson)} if self.new_label else {}
        return {self.button: partial(self.check_answer, lesson), **new}

    def checks_of(self, lesson: Lesson) -> tuple[tuple[str, str], ...]:
        return ((self.check, self.description),)

    def prediction_of(self, lesson: Lesson) -> Prediction | None:
        """Its rounds in ``lesson`` (None for an exercise: nothing to hide)."""
        return None if self.retry else self.__get__(lesson).prediction

    def hidden_in(self, lesson: Lesson) -> tuple[str, ...]:
        """The view's names it hides now (all of :attr:`hides` until the round is shown)."""
        return () if self.retry or self.__get__(lesson).revealed else self.hides

    def new_round(self, lesson: Lesson) -> None:
        """The New-round button: the next round (another situation, when the question sets
        one up), its answer hidden again and the old verdict cleared (a pass is kept)."""
        asked: Asked = self.__get__(lesson)
        asked.renew()
        if self.situation is not None:
            self.situation(lesson)
        lesson.forget(self.check)

    def check_answer(self, lesson: Lesson) -> None:
        """The Check button: judge the answer, commit the verdict (a prediction) and record
        it as the check's result. An answer off by a unit factor is named as such and not
        counted; a wrong committed one is told the right answer and how to go on."""
        asked: Asked = self.__get__(lesson)
        choice = self.choice_of(lesson)
        if choice is not None:
            verdict = choice.verdict(asked.answer)
        else:
            assert self.judge is not None
            verdict = self.judge(lesson)
        verdict = self._unit_slip(lesson, verdict)
        if self.retry:
            lesson.record(self.check, verdict)
            return
        if verdict.status != "invalid" and not asked.chosen:
            verdict = replace(verdict, status="invalid")
        committed = asked.prediction.commit(verdict)
        counted = committed is verdict and verdict.status != "invalid"
        extra = self.reveal(lesson) if self.reveal is not None and counted else ""
        message = (committed.message + extra).strip()
        if counted and not verdict.correct:
            ended = self.ended_text(lesson)
            asked.prediction.end(ended)
            message = f"{message}\n\n{ended}".strip()
        if message != committed.message:
            committed = replace(committed, message=message)
        lesson.record(self.check, committed)

    def _unit_slip(self, lesson: Lesson, verdict: Verdict) -> Verdict:
        """``verdict``, or an uncounted one naming the unit when a wrong answer is the right
        value in another unit."""
        if verdict.status != "wrong" or verdict.given is None or self.expected is None:
            return verdict
        slip = unit_slip(verdict.given, self.expected(lesson), self.unit or "")
        return verdict if slip is None else Verdict("invalid", slip, verdict.given)
