"""The predict-then-verify guarantees of issue 19, as generic properties of a lesson × robot.

Each runs over every prediction a lesson declares (``Question`` without ``retry``), whatever
its kind (a typed answer or a choice), through what a student does: set the answer field,
press Check, press New round. ``screen_is_enough`` and ``mistakes_told_apart`` ask the judge
itself (nothing committed), over many rounds of typed predictions.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.exercises.units import other_units
from jacobian_tutor.lessons.framework.question import Question

ROUNDS = 3  # new rounds tried after the first, per question
SCREEN_ROUNDS = 40  # rounds whose displayed numbers are typed back (screen_is_enough)
MISTAKE_ROUNDS = 40  # rounds the generator makes, per question (mistakes_told_apart)

#: Ported lessons whose predictions do not declare yet what the guarantees need (answer=,
#: unit=, expected=, hides=; lessons/README.md "What every prediction guarantees"). Their
#: guarantees are expected failures (xfail); one that passes fails, so the entry goes.
UNDECLARED: dict[str, str] = {}  # none left (issue 19: all ported)
#: Typed predictions whose answer follows from no readout: from numbers shown exactly
#: (integers or a slider's value in the question's label or controls, or numbers already
#: rounded as shown before the answer is computed), so the answer's own digits are all the
#: screen rounds; they declare no ``inputs=`` (``screen_is_enough``). Every other typed
#: prediction declares them.
SHOWN_EXACTLY: dict[tuple[str, str], str] = {
    ("jacobian-2dof", "predict_v"): "θ (deg), θ̇ (deg/s), l1, l2 in the label, integers",
    ("singularity-lock", "det_zero"): "no input: the angles where sin θ2 = 0",
    ("singularity-lock", "rates"): "θ, v, l1, l2 in the label, exact",
    ("singularity-lock", "lost"): "a direction at the labelled θ1 (integer degrees)",
    ("velocity-control", "dls_peak"): "λ in the label",
    ("nullspace", "null_direction"): "J in the label, integers",
    ("nullspace", "hold_still"): "the joint and hand points in the label, as used",
    ("minimum-norm", "predict_residual"): "ν and θ1 from the sliders, at their steps",
    ("singularity-aware-path", "predict_peak"): "v, d from the sliders",
    ("singularity-aware-path", "predict_speed"): "ω_max, d from the sliders",
    ("task-space-control", "step_factor"): "Kp, Δt in the label",
    ("trajectory-tracking", "predict_lag"): "r, the period and k_p from the sliders",
    ("screw-axes", "screw"): "ω and q in the label, rounded as the answer uses them",
    ("joint-one", "predict_v"): "lessons/README.md's toy: θ̇1 from its slider, the arm drawn",
}
_NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _lesson(lesson_id: str, robot: str) -> Any:
    return catalog.create(lesson_id, robot, clock=lambda: 0.0)


def predictions(lesson: Any) -> tuple[Question, ...]:
    """The prediction questions a lesson declares (its exercises excluded)."""
    return tuple(
        p
        for p in type(lesson).parts
        if isinstance(p, Question) and not p.retry and p.offered(lesson)
    )


def check_of(lesson: Any, q: Question) -> Any:
    """The view's entry of the question's check."""
    (check,) = [c for c in lesson.view().checks if c.name == q.check]
    return check


def shown_numbers(text: str) -> list[str]:
    """The numbers of an answer as displayed (after its last "="), as a student reads them."""
    return [n.replace("−", "-") for n in _NUMBER.findall(text.rsplit("=", 1)[-1])]


def type_answer(lesson: Any, q: Question, wrong: bool) -> None:
    """Set the question's field to its right answer as displayed, or to a readable wrong one
    (another option; the displayed numbers changed)."""
    choice = q.choice_of(lesson)
    if choice is not None:
        right = choice.options[choice.right]
        other = next(o for o in choice.options[1:] if o != right)
        lesson.set_control(q.field, other if wrong else right)
        return
    text = q.answer_of(lesson)
    assert text is not None, f"{lesson.id}: {q.check} must declare answer= (the right answer)"
    numbers = [float(n) for n in shown_numbers(text)]
    assert numbers, f"{lesson.id}: {q.check}'s answer {text!r} shows no number"
    if wrong:  # not a multiple of the right numbers either (a direction's answer)
        numbers = [1.7 * x + 0.9 * (k + 1) for k, x in enumerate(numbers)]
    set_numbers(lesson, q, numbers)


def commit_predictions(lesson: Any) -> None:
    """Commit every open prediction with its right answer as displayed (what each hides is
    then shown); already revealed ones are left as they are."""
    for q in predictions(lesson):
        if not getattr(lesson, q.attr).revealed:
            type_answer(lesson, q, wrong=False)
            lesson.press(q.button)


def set_numbers(lesson: Any, q: Question, numbers: Any) -> None:
    """Type ``numbers`` into the question's field, or split evenly over its parts' fields."""
    values = [float(x) for x in np.ravel(numbers)]
    if not q.parts:
        lesson.set_control(q.field, ", ".join(repr(x) for x in values))
        return
    k = len(values) // len(q.parts)
    assert k * len(q.parts) == len(values), (lesson.id, q.check, values)
    for i, (name, _) in enumerate(q.parts):
        lesson.set_control(name, ", ".join(repr(x) for x in values[i * k : (i + 1) * k]))


def no_dead_end(lesson_id: str, robot: str) -> None:
    """After a wrong committed answer the student is told the right answer (a choice: with
    its explanation), a later Check repeats it, and New round starts another round, hidden
    again with the old verdict cleared, which the right answer as displayed passes; only
    each round's first readable try is recorded (``Prediction.history``)."""
    for q in predictions(_lesson(lesson_id, robot)):
        lesson = _lesson(lesson_id, robot)
        asked = getattr(lesson, q.attr)
        assert q.new_button in {c.name for c in lesson.controls()}, (lesson_id, q.check)
        type_answer(lesson, q, wrong=True)
        right = q.answer_of(lesson)
        lesson.press(q.button)
        check = check_of(lesson, q)
        assert asked.revealed and check.last is False and not check.passed, check
        assert right is not None and right in check.feedback, (right, check.feedback)
        choice = q.choice_of(lesson)
        if choice is not None:
            assert choice.feedback[choice.right] in check.feedback
        assert q.new_label in check.feedback
        type_answer(lesson, q, wrong=False)
        lesson.press(q.button)  # the round is over: repeated, not passed
        check = check_of(lesson, q)
        assert not check.passed and right in check.feedback, check.feedback
        for n in range(ROUNDS):
            lesson.press(q.new_button)
            check = check_of(lesson, q)
            assert not asked.revealed and check.feedback == "" and check.last is None, check
            type_answer(lesson, q, wrong=False)
            lesson.press(q.button)
            check = check_of(lesson, q)
            assert check.passed and check.last is True, (lesson_id, q.check, n, check.feedback)
        assert asked.prediction.history == [False] + [True] * ROUNDS


def units_named(lesson_id: str, robot: str) -> None:
    """Every typed prediction names its unit in the answer field's label, and an answer that
    is the right value in another unit of it (cm for m, a fraction for %, deg for rad, ms for
    s) is told "That is in X; the field asks Y" and is not counted."""
    for q in predictions(_lesson(lesson_id, robot)):
        lesson = _lesson(lesson_id, robot)
        if q.choice_of(lesson) is not None:
            continue
        assert q.unit is not None, f"{lesson_id}: {q.check} must declare unit="
        assert q.expected is not None, f"{lesson_id}: {q.check} must declare expected="
        labels = {c.name: c.label for c in lesson.controls()}
        fields = [n for n, _ in q.parts] or [q.field]
        assert all(q.unit in labels[f] for f in fields), (lesson_id, [labels[f] for f in fields])
        for other, factor in other_units(q.unit):
            for _ in range(ROUNDS):  # a round whose answer is not 0 (every unit gives 0)
                if np.max(np.abs(np.asarray(q.expected(lesson), dtype=float))) > 1e-6:
                    break
                lesson.press(q.new_button)
            given = np.atleast_1d(np.asarray(q.expected(lesson), dtype=float)) * factor
            set_numbers(lesson, q, given)
            lesson.press(q.button)
            check = check_of(lesson, q)
            assert f"That is in {other}; the field asks" in check.feedback, check.feedback
            assert not getattr(lesson, q.attr).revealed, (lesson_id, q.check, other)


def _strings(obj: Any) -> Iterator[str]:
    """Every string inside a view, recursively."""
    if isinstance(obj, str):
        yield obj
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _strings(getattr(obj, f.name))
    elif isinstance(obj, list | tuple):
        for x in obj:
            yield from _strings(x)


def _shows(text: str, secret: str) -> bool:
    """Whether ``text`` shows ``secret``: as a substring, and for an answer that begins or
    ends with a digit, not inside a longer number (0.2 is not shown by 0.225; 0.20 shows
    it)."""
    if not secret[:1].isdigit() and not secret[-1:].isdigit():
        return secret in text
    tail = r"0*(?!\d)" if "." in secret else r"(?![\d.])"
    return re.search(r"(?<![\d.])" + re.escape(secret) + tail, text) is not None


def _names(view: Any) -> set[str]:
    """The names of what a view shows: readouts, plots, overlays, arms and named messages."""
    parts = (view.readouts, view.plots, view.overlays, view.arms, view.messages)
    return {x.name for part in parts for x in part} - {""}


def _assert_hidden(lesson: Any, q: Question) -> None:
    view = lesson.view()
    names = _names(view)
    assert not names & set(q.hides), (lesson.id, q.check, names & set(q.hides))
    choice = q.choice_of(lesson)
    if choice is not None:
        secret = choice.feedback[choice.right]
    else:
        shown = q.answer_of(lesson)
        assert shown is not None
        secret = shown.rsplit("=", 1)[-1].strip()
    labels = (c.label for c in lesson.controls())
    leaks = [s for s in (*_strings(view), *labels) if _shows(s, secret)]
    assert not leaks, (lesson.id, q.check, secret, leaks)


def hidden_by_declaration(lesson_id: str, robot: str) -> None:
    """Before a round is committed the view holds nothing the question declares gives its
    answer away (``hides``) and no string of it (readouts, messages, checks, labels) shows
    the answer as displayed; a commit shows them; a new round hides them again."""
    for q in predictions(_lesson(lesson_id, robot)):
        lesson = _lesson(lesson_id, robot)
        _assert_hidden(lesson, q)
        type_answer(lesson, q, wrong=True)
        lesson.press(q.button)
        names = _names(lesson.view())
        shown = set(q.hides) - lesson.hidden()  # another open question may hide some too
        assert shown <= names, (q.hides, names)
        for _ in range(ROUNDS):
            lesson.press(q.new_button)
            _assert_hidden(lesson, q)


def typed(lesson: Any) -> Iterator[Question]:
    """The typed (numeric) predictions of a lesson."""
    return (q for q in predictions(lesson) if q.choice_of(lesson) is None)


def judged(lesson: Any, q: Question, numbers: Any) -> Any:
    """The judge's verdict on ``numbers`` typed into the question's field (not committed)."""
    set_numbers(lesson, q, numbers)
    assert q.judge is not None
    return q.judge(lesson)


def three_digits(values: Any) -> np.ndarray:
    """``values`` rounded to three significant digits, as a student types a result."""
    x = np.atleast_1d(np.asarray(values, dtype=float))
    return np.array([float(f"{v:.3g}") for v in x])


def _readout_numbers(lesson: Any, name: str) -> np.ndarray:
    """The numbers of the readout ``name`` as the view shows it now."""
    texts = [x.text for x in lesson.view().readouts if x.name == name and hasattr(x, "text")]
    assert len(texts) == 1, f"{lesson.id}: no readout {name!r} shown before the commit"
    numbers = _NUMBER.findall(texts[0])
    assert numbers, (lesson.id, name, texts[0])
    return np.array([float(n.replace("−", "-")) for n in numbers])


def screen_is_enough(lesson_id: str, robot: str) -> None:
    """Every typed prediction's answer computed from the numbers as displayed passes, over
    many rounds: the answer as displayed (``answer=``), and the answer ``formula=`` gives
    from the numbers its ``inputs=`` readouts show before the commit, as computed and
    typed to three significant digits (a question without inputs is listed in
    :data:`SHOWN_EXACTLY`)."""
    for q in typed(_lesson(lesson_id, robot)):
        lesson = _lesson(lesson_id, robot)
        exact = (lesson_id, q.check) in SHOWN_EXACTLY
        assert bool(q.inputs) != exact, f"{lesson_id}: {q.check} must declare inputs="
        for n in range(SCREEN_ROUNDS):
            if n:
                lesson.press(q.new_button)
            text = q.answer_of(lesson)
            assert text is not None, (lesson_id, q.check)
            verdict = judged(lesson, q, [float(x) for x in shown_numbers(text)])
            assert verdict.correct, (lesson_id, q.check, n, text, verdict.message)
            if not q.inputs:
                continue
            assert q.formula is not None
            shown = [_readout_numbers(lesson, name) for name in q.inputs]
            computed = np.atleast_1d(np.asarray(q.formula(lesson, *shown), dtype=float))
            for given in (computed, three_digits(computed)):
                verdict = judged(lesson, q, given)
                said = (lesson_id, q.check, n, text, [list(x) for x in shown], list(given))
                assert verdict.correct, (*said, verdict.message)


def mistakes_told_apart(lesson_id: str, robot: str) -> None:
    """No round the generator makes has its right answer within the judge's tolerance of one
    of the judge's usual mistakes (``Verdict.mistakes``): over many rounds, each mistake's
    value typed is not judged right."""
    for q in typed(_lesson(lesson_id, robot)):
        lesson = _lesson(lesson_id, robot)
        for n in range(MISTAKE_ROUNDS):
            if n:
                lesson.press(q.new_button)
            type_answer(lesson, q, wrong=False)
            assert q.judge is not None
            right = q.judge(lesson)
            assert right.correct, (lesson_id, q.check, n, right.message)
            size = np.size(q.expected(lesson)) if q.expected is not None else None
            for m in right.mistakes:
                value = np.ravel(np.asarray(m.value, dtype=float))
                if not np.all(np.isfinite(value)) or (q.parts and value.size != size):
                    continue
                verdict = judged(lesson, q, value)
                said = (lesson_id, q.check, n, q.answer_of(lesson), list(value), m.message)
                assert not verdict.correct, said


def _guarantee(check: Callable[[str, str], None]) -> Callable[[str, str], None]:
    """``check``, with the lessons of :data:`UNDECLARED` as strict expected failures."""

    @functools.wraps(check)
    def run(lesson_id: str, robot: str) -> None:
        if lesson_id not in UNDECLARED:
            check(lesson_id, robot)
            return
        try:
            check(lesson_id, robot)
        except AssertionError as exc:
            pytest.xfail(f"{UNDECLARED[lesson_id]} ({exc})")
        pytest.fail(f"{lesson_id} now keeps {check.__name__}: remove it from UNDECLARED")

    return run


#: Predictions whose rounds follow the round number, not the student's generator, and why.
SAME_FOR_EVERYONE: dict[tuple[str, str, str], str] = {  # (lesson, check, robot): why
    ("nullspace", "null_size", "panda"): "the Panda's four tasks (pose, position, …) in "
    "turn: a choice of task, no numbers to draw",
    ("screw-axes", "screw", "planar3"): "two joints to ask, in turn (the spatial arms draw "
    "theirs per student)",
}
ROUNDS_SEEN = 6  # rounds compared per student (drawn rounds of two students rarely all agree)


def _rounds_seen(lesson_id: str, robot: str, student: str) -> dict[str, list[Any]]:
    """Per prediction, what a student is shown over :data:`ROUNDS_SEEN` rounds: its label and
    its right answer as displayed, round after round (New round between)."""
    lesson = _lesson(lesson_id, robot)
    lesson.set_student(student)
    seen: dict[str, list[Any]] = {}
    for q in predictions(lesson):
        shown = []
        for _ in range(ROUNDS_SEEN):
            label = next((c.label for c in lesson.controls() if c.name == q.field), None)
            shown.append((label, q.answer_of(lesson)))
            lesson.press(q.new_button)
        seen[q.check] = shown
    return seen


def numbers_per_student(lesson_id: str, robot: str) -> None:
    """Rounds are seeded per student: one student's rounds repeat exactly, and a prediction
    whose rounds change from round to round changes them differently for another student
    (not by the round number alone), unless it is listed in :data:`SAME_FOR_EVERYONE`."""
    a = _rounds_seen(lesson_id, robot, "student-a")
    assert a == _rounds_seen(lesson_id, robot, "student-a"), lesson_id  # reproducible
    b = _rounds_seen(lesson_id, robot, "student-b")
    for check, rounds in a.items():
        varies = len({repr(r) for r in rounds}) > 1
        if varies and (lesson_id, check, robot) not in SAME_FOR_EVERYONE:
            assert rounds != b[check], (lesson_id, robot, check, rounds)


GUARANTEES = tuple(
    _guarantee(c)
    for c in (
        no_dead_end,
        units_named,
        hidden_by_declaration,
        screen_is_enough,
        mistakes_told_apart,
        numbers_per_student,
    )
)
