"""Predict, then verify: the state of one prediction exercise.

The student types a prediction for a numbered *round* (its numbers come from a seeded
generator); what the tutor would show is hidden until the prediction is committed
(:attr:`Prediction.revealed`). Only the first readable commit of a round counts: once the
answer is shown, a right answer typed afterwards proves nothing, so the student asks for
new numbers (:meth:`Prediction.renew`) and predicts again.

A round is the pair (round number, ``key()``): a lesson whose question is set by its own
state (the posture, a force, a gain) passes ``key=`` that state, so moving the arm or
changing the setting starts a fresh round, and coming back to a round already shown does
not. A question with one fixed answer (a choice) has no key and no new numbers: one round.

:class:`Question` is how a lesson declares one: its answer control (a typed field, a
choice, or several typed parts) and the Check button that submits it
(:func:`answer_controls`), the check it feeds and its ``judge``; with numbered rounds
(:meth:`Question.numbered`) a New-numbers button, and a ``reveal`` that shows what was
hidden; with ``retry=True`` an exercise that may be tried again, nothing hidden. Its reveal
state is a :class:`Prediction` (:attr:`Question.prediction`). The lesson base collects the
questions a lesson holds (:meth:`~lessons.framework.base.Lesson.questions`): their
controls, setters, actions and checks come after the lesson's own, and the base commits
what the judge returns. The record of a lesson's checks is
:class:`lessons.framework.checks.ChecksMixin`.

The rule is kept at the root: :meth:`lessons.framework.base.Lesson.press` refuses the Check
button of a prediction whose round is revealed before the lesson's own code runs, for every
:class:`Prediction` (or :class:`Question`) a lesson holds
(:meth:`~lessons.framework.base.Lesson.predictions`).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field
from functools import partial
from typing import TypeAlias

import numpy as np

from jacobian_tutor.lessons.exercises.choice import MultipleChoice
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework.controls import Button, Choice, Control, TextField
from jacobian_tutor.lessons.framework.formatting import fmt_vector
from jacobian_tutor.lessons.framework.question import (  # noqa: E402
    ALREADY_SHOWN,
    ANSWERED,
    Prediction,
)
from jacobian_tutor.lessons.types import Action, Setter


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


def answer_controls(
    name: str,
    label: str,
    answer: str,
    check_label: str,
    *,
    options: tuple[str, ...] = (),
    placeholder: str = "",
    group: str = "exercises",
    field: str = "",
    check: str = "",
) -> tuple[TextField | Choice, Button]:
    """One question's answer control and the Check button that submits it.

    The answer control is a :class:`Choice` of ``options`` when there are any, else a
    :class:`TextField` showing ``placeholder``; ``answer`` is its current value and ``label``
    its label. Names, by default from ``name``: the answer control ``predict_<name>``, the
    check the button submits (the answer control's name), and the button
    ``check_<name>``; ``field=`` and ``check=`` name them otherwise.

    Example: ``*answer_controls("tau", "predict τ", self.tau_answer, "Check τ")`` declares
    ``TextField("predict_tau", …)`` and ``Button("check_tau", "Check τ",
    check="predict_tau")``, both in the group ``exercises``.
    """
    field = field or f"predict_{name}"
    control: TextField | Choice = (
        Choice(field, label, options, answer, group=group)
        if options
        else TextField(field, label, answer, placeholder, group=group)
    )
    button = Button(f"check_{name}", check_label, group=group, check=check or field)
    return control, button


def _text(label: str | Callable[[], str]) -> str:
    """A label, or the label a function gives now (one that states the round's numbers)."""
    return label() if callable(label) else label


#: What a :attr:`Question.judge` returns: ``(ok, feedback)`` for a readable answer, a
#: :class:`Verdict` (``"invalid"``: unreadable, nothing is revealed), or None when the judge
#: has already failed the check with its reason (``Lesson.read_answer``) and nothing is
#: committed.
Judgement: TypeAlias = Verdict | tuple[bool, str] | None


@dataclass
class Question:
    """One question a lesson asks and judges itself, declared in one place: its answer
    control ``predict_<name>`` (a :class:`Choice` of ``options``, or a :class:`TextField`
    showing ``placeholder``), its Check button ``check_<name>``, the check
    ``predict_<name>`` that button submits, listed as ``description``, and its ``judge``.

    ``answer`` holds what the student typed or chose (the first option until then).
    ``judge`` is a method of the lesson (``judge=self._check_tau``) that reads :attr:`answer`
    and the lesson's state and returns a :data:`Judgement`, or, for a choice, the
    :class:`~lessons.exercises.choice.MultipleChoice` that diagnoses the chosen option
    (``judge=ZERO_CHOICE``; its options are the question's). The lesson base commits the
    verdict to :attr:`prediction` (:meth:`judged`, ``Lesson.commit_prediction``).
    ``key`` returns the lesson state that makes a round (None: one round), ``shown`` is the
    feedback on a Check pressed once the round is revealed. A lesson declares none of this
    again: ``Lesson.controls()``, ``setters()``, ``actions()`` and ``check_names()`` add
    every question's :meth:`controls`, :meth:`setters`, :meth:`actions` and
    :meth:`check_name` after the lesson's own.

    A question with numbered rounds (new numbers from :attr:`Prediction.round`;
    :meth:`numbered` declares one with a Prediction's names) declares ``new_label``: a
    button ``new_<name>`` starts the next round (:meth:`renew`), and ``shown`` then
    defaults to :data:`ALREADY_SHOWN`. Its ``label`` may be a function that states this
    round's numbers. ``reveal`` (optional) is called once, when a commit reveals the round:
    it shows what was hidden (moves the arm, sets a gain, …) and returns the text added to
    the feedback. ``seed`` seeds the rounds' generator (:meth:`rng`). ``check=`` and
    ``answer_name=`` name the check and the answer control otherwise (a lesson keeps the
    names its students' progress is stored under).

    ``parts`` (``(name, label)`` pairs) asks for an answer in several typed parts, one text
    field each, all submitted by the one Check button; they are in :attr:`answers`.

    ``retry=True`` makes it an exercise rather than a prediction: nothing is hidden, every
    Check is judged and recorded (``Lesson.pass_check``), and the student may try again.
    """

    name: str
    label: str | Callable[[], str]
    check_label: str
    description: str
    options: tuple[str, ...] = ()
    placeholder: str = ""
    group: str = "exercises"
    answer: str = ""
    key: Callable[[], Hashable] | None = field(default=None, compare=False, repr=False)
    shown: str = ""
    judge: Callable[[], Judgement] | MultipleChoice = field(kw_only=True, compare=False, repr=False)
    new_label: str = field(default="", kw_only=True)
    reveal: Callable[[], str] | None = field(default=None, kw_only=True, compare=False, repr=False)
    retry: bool = field(default=False, kw_only=True)
    parts: tuple[tuple[str, str | Callable[[], str]], ...] = field(
        default=(), kw_only=True, compare=False, repr=False
    )
    answers: dict[str, str] = field(init=False, compare=False, repr=False)
    check: str = field(default="", kw_only=True)
    answer_name: str = field(default="", kw_only=True)
    seed: int = field(default=0, kw_only=True)
    prediction: Prediction = field(init=False, compare=False, repr=False)

    @classmethod
    def numbered(
        cls,
        name: str,
        label: str | Callable[[], str],
        check_label: str,
        description: str,
        *,
        placeholder: str = "",
        group: str = "exercises",
        new_label: str = "New numbers",
        seed: int = 0,
        judge: Callable[[], Judgement],
        reveal: Callable[[], str] | None = None,
        parts: tuple[tuple[str, str | Callable[[], str]], ...] = (),
    ) -> Question:
        """A typed prediction with numbered rounds, named as a :class:`Prediction` names
        them: the check ``<name>``, the field ``<name>_answer``, the buttons ``check_<name>``
        and ``new_<name>`` (labelled ``new_label``)."""
        return cls(
            name,
            label,
            check_label,
            description,
            placeholder=placeholder,
            group=group,
            new_label=new_label,
            check=name,
            answer_name=f"{name}_answer",
            seed=seed,
            judge=judge,
            reveal=reveal,
            parts=parts,
        )

    def __post_init__(self) -> None:
        if isinstance(self.judge, MultipleChoice):
            if self.options and self.options != self.judge.options:
                raise ValueError(f"question {self.name!r}: options differ from its judge's")
            self.options = self.judge.options
        if self.options and not self.answer:
            self.answer = self.options[0]
        self.check = self.check or f"predict_{self.name}"
        self.answer_name = self.answer_name or self.check
        self.shown = self.shown or (ALREADY_SHOWN if self.new_label else ANSWERED)
        self.answers = dict.fromkeys((name for name, _ in self.parts), "")
        self.prediction = Prediction(self.check, self.seed, key=self.key, shown=self.shown)

    @property
    def revealed(self) -> bool:
        """Whether this round's answer is shown (:attr:`Prediction.revealed`)."""
        return self.prediction.revealed

    @property
    def round(self) -> int:
        """This round's number (:attr:`Prediction.round`): what numbered rounds draw from."""
        return self.prediction.round

    def rng(self) -> np.random.Generator:
        """The generator of this round's numbers (:meth:`Prediction.rng`, from ``seed``)."""
        return self.prediction.rng()

    @property
    def chosen(self) -> bool:
        """Whether the answer can be committed: typed, or a choice past the first option
        (the "(choose one)" placeholder)."""
        return not self.options or self.answer != self.options[0]

    @property
    def button(self) -> str:
        """The Check button's name."""
        return f"check_{self.name}"

    def controls(self) -> tuple[Control, ...]:
        """The answer control (showing :attr:`answer`), the Check button and, with rounds,
        the New-numbers button."""
        answer: tuple[Control, ...]
        if self.parts:
            answer = (
                *(
                    TextField(n, _text(label), self.answers[n], self.placeholder, group=self.group)
                    for n, label in self.parts
                ),
                Button(self.button, self.check_label, group=self.group, check=self.check),
            )
        else:
            answer = answer_controls(
                self.name,
                _text(self.label),
                self.answer,
                self.check_label,
                options=self.options,
                placeholder=self.placeholder,
                group=self.group,
                field=self.answer_name,
                check=self.check,
            )
        if not self.new_label:
            return answer
        return (*answer, Button(f"new_{self.name}", self.new_label, group=self.group))

    def setters(self) -> Mapping[str, Setter]:
        """The answer control's setter (one per part): it stores the answer."""
        if self.parts:
            return {n: partial(self.answers.__setitem__, n) for n in self.answers}
        return {self.answer_name: self._set_answer}

    def actions(self, check: Action) -> Mapping[str, Action]:
        """``check`` on the Check button; with rounds, :meth:`renew` on New numbers."""
        return {self.button: check, **({f"new_{self.name}": self.renew} if self.new_label else {})}

    def renew(self) -> None:
        """The next round: new numbers, hidden again, the answer cleared."""
        self.prediction.renew()
        self.answer = ""
        self.answers.update(dict.fromkeys(self.answers, ""))

    def check_name(self) -> tuple[str, str]:
        """``(check, description)``, an entry of ``Lesson.check_names()``."""
        return self.check, self.description

    def judged(self) -> tuple[bool, str, bool] | None:
        """Run :attr:`judge`: ``(ok, feedback, readable)`` to commit, or None (nothing to
        commit). A choice still on its first option (not :attr:`chosen`) is unreadable
        whatever the judge says."""
        judge = self.judge
        verdict = judge.diagnose(self.answer) if isinstance(judge, MultipleChoice) else judge()
        if verdict is None:
            return None
        if isinstance(verdict, Verdict):
            return verdict.correct, verdict.message, verdict.status != "invalid" and self.chosen
        ok, feedback = verdict
        return ok, feedback, self.chosen

    def _set_answer(self, text: str) -> None:
        self.answer = str(text)
