"""The lesson contract (lessons.framework.base): a few abstract methods, declarative dispatch
of controls and buttons, the standard panel as an overridable hook, one house style for
controls, and an app that changes a lesson only through its methods."""

from __future__ import annotations

import ast
import pathlib
from typing import Any

import pytest

from jacobian_tutor.lessons.catalog import create, lesson_class, lesson_ids
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import (
    Button,
    Lesson,
    Panel,
    Question,
    Slider,
    TextField,
    Toggle,
)

CASES = [(i, r) for i in lesson_ids() for r in lesson_class(i).robots]
APP = pathlib.Path(__file__).resolve().parents[1] / "app"


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_every_declared_control_has_a_handler(lesson_id: str, robot: str) -> None:
    """Each declared value control has a setter and each button an action; the base's
    set_control, press and view are the ones every lesson uses (none overrides them)."""
    lesson = create(lesson_id, robot)
    setters, actions = lesson.setters(), lesson.actions()
    for c in lesson.controls():
        if isinstance(c, Button):
            assert callable(actions.get(c.name)), (lesson_id, c.name)
        else:
            assert callable(setters.get(c.name)), (lesson_id, c.name)
    for method in ("set_control", "press", "view"):
        assert getattr(type(lesson), method) is getattr(Lesson, method), (lesson_id, method)


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_undeclared_names_are_refused_before_any_handler_runs(lesson_id: str, robot: str) -> None:
    """A button name passed as a value, a value control pressed, or an action the lesson has
    but does not declare now (manipulability's check_mu on a spatial arm) is an InputError."""
    lesson = create(lesson_id, robot)
    declared = {c.name for c in lesson.controls()}
    buttons = {c.name for c in lesson.controls() if isinstance(c, Button)}
    for name in buttons:
        with pytest.raises(InputError):
            lesson.set_control(name, True)
    for name in declared - buttons:
        with pytest.raises(InputError, match="unknown button"):
            lesson.press(name)
    for name in set(lesson.actions()) - buttons:
        with pytest.raises(InputError, match="unknown button"):
            lesson.press(name)


def test_a_lesson_must_define_the_contract() -> None:
    """Leaving out the abstract method (controls: what the student sees and changes) is a
    TypeError at creation, naming it; setters, actions and check_names default to the
    lesson's questions' (none here)."""

    class Incomplete(Lesson):
        id = "incomplete"

        def setters(self) -> dict[str, Any]:
            return {}

    with pytest.raises(TypeError, match="controls"):
        Incomplete()  # type: ignore[abstract]

    class Bare(Lesson):
        id = "bare"

        def controls(self) -> tuple[Any, ...]:
            return super().controls()

    bare = Bare()
    assert (bare.controls(), bare.setters(), bare.actions(), bare.check_names()) == ((), {}, {}, ())


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_every_question_is_declared_after_the_lessons_own(lesson_id: str, robot: str) -> None:
    """Each Question a lesson holds has its answer control and Check button (and, with
    rounds, its New-numbers button) in controls(), its setter, its actions and its check, all
    after the lesson's own entries (a lesson that overrides a method and leaves out
    ``super()``'s part fails here)."""
    lesson = create(lesson_id, robot)
    questions = lesson.questions()
    held = tuple(v for v in vars(lesson).values() if isinstance(v, Question))
    assert questions == held
    if not questions:
        return
    tail = [c for q in questions for c in q.controls()]
    assert list(lesson.controls()[-len(tail) :]) == tail, lesson_id
    answers = [name for q in questions for name in q.setters()]
    assert list(lesson.setters())[-len(answers) :] == answers
    buttons = [name for q in questions for name in q.actions(lambda: None)]
    assert list(lesson.actions())[-len(buttons) :] == buttons
    assert list(lesson.check_names()[-len(questions) :]) == [q.check_name() for q in questions]


class Toy(Lesson):
    """A minimal lesson: one slider, one toggle, one button, no standard ellipse."""

    id = "toy"

    def __init__(self, robot: str | None = None, **kwargs: Any) -> None:
        super().__init__(robot, **kwargs)
        self.gain, self.on, self.presses, self.restarts = 1.0, False, 0, 0

    def controls(self) -> tuple[Any, ...]:
        return (
            Slider("gain", "gain", 0.0, 2.0, 0.1, self.gain, group="G"),
            Toggle("on", "on", self.on, group="G", store="on"),
            Button("go", "go"),
        )

    def setters(self) -> dict[str, Any]:
        return {"gain": self.assign("gain", then=self._restart), **super().setters()}

    def actions(self) -> dict[str, Any]:
        return {"go": self._go}

    def check_names(self) -> tuple[tuple[str, str], ...]:
        return (("went", "pressed go"),)

    def _restart(self) -> None:
        self.restarts += 1

    def _go(self) -> None:
        self.presses += 1
        self.pass_check("went", True, "went")

    def panel(self) -> Panel:
        p = super().panel()
        return Panel(overlays=(), readouts=p.readouts[-1:], plots=())


def test_dispatch_validates_then_calls_the_handler() -> None:
    toy = Toy()
    toy.set_control("gain", 1.5)
    assert (toy.gain, toy.restarts) == (1.5, 1)
    for bad in (float("nan"), 3.0, "1", True):
        with pytest.raises(InputError):
            toy.set_control("gain", bad)
    assert (toy.gain, toy.restarts) == (1.5, 1)  # nothing changed, no restart
    with pytest.raises(InputError, match="unknown control"):
        toy.set_control("nope", 1.0)
    toy.press("go")
    assert toy.presses == 1 and toy.view().checks[0].passed
    with pytest.raises(AttributeError):
        toy.assign("no_such_attribute")


def test_a_control_declared_with_store_is_stored_by_the_base() -> None:
    """``store="on"``: the base's setters() keep the validated value in ``lesson.on``; a
    store naming no attribute of the lesson is an AttributeError when setters are built."""
    toy = Toy()
    toy.set_control("on", True)
    assert toy.on is True and toy.restarts == 0
    with pytest.raises(InputError):
        toy.set_control("on", "yes")
    assert toy.on is True

    class Misnamed(Toy):
        def controls(self) -> tuple[Any, ...]:
            return (Toggle("on", "on", self.on, store="of"),)

    with pytest.raises(AttributeError, match="'of'"):
        Misnamed().setters()


def test_the_panel_hook_replaces_the_name_filter() -> None:
    """A lesson's panel() decides what of the standard panel its view shows."""
    toy = Toy()
    view = toy.view()
    assert view.overlays == () and view.plots == ()
    assert [r.name for r in view.readouts] == ["rank"]
    manip = create("manipulability")
    names = {o.name for o in manip.view().overlays}
    assert "ellipsoid" not in names and "velocity_ellipsoid" in names
    assert {"mu", "kappa", "sigma"} <= {r.name for r in manip.view().readouts}
    assert "ellipsoid" in {o.name for o in create("nullspace").view().overlays}


def test_messages_hook_in_the_view() -> None:
    """Lessons that compute their messages override current_messages, not view."""
    screw = create("screw-axes")
    assert len(screw.view().messages) == 2 and "Modern Robotics" in screw.view().messages[0].text
    task = create("task-space-control")
    task.set_control("kp", 60.0)
    task.set_control("dt", 0.05)  # Kp·Δt = 3
    assert any("> 2" in m.text for m in task.view().messages)


def test_groups_and_hints_are_keywords() -> None:
    """One house style: ``group=`` is a keyword (a positional group is a TypeError)."""
    with pytest.raises(TypeError):
        Slider("a", "a", 0.0, 1.0, 0.1, 0.5, "m", "Group")  # type: ignore[misc]
    with pytest.raises(TypeError):
        TextField("a", "a", "", "placeholder", "Group")  # type: ignore[misc]
    assert Button("b", "b", group="G").group == "G"


def test_restore_passed_is_the_way_in_for_stored_results() -> None:
    lesson = create("jacobian-2dof")
    lesson.restore_passed("match")
    check = {c.name: c for c in lesson.view().checks}["match"]
    assert check.passed and check.feedback == "passed on an earlier visit"
    with pytest.raises(InputError):
        lesson.restore_passed("no-such-check")


def test_the_app_never_writes_lesson_internals() -> None:
    """No assignment to ``lesson.<x>`` / ``lesson.<x>[…]`` and no mutating call on
    ``lesson.<x>`` anywhere in app/: the app goes through the lesson's methods."""
    mutators = {"append", "clear", "extend", "pop", "setdefault", "update", "add", "remove"}
    offences = []
    for path in APP.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            targets: list[ast.expr] = []
            if isinstance(node, ast.Assign):
                targets = list(node.targets)
            elif isinstance(node, ast.AugAssign | ast.AnnAssign):
                targets = [node.target]
            elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                if node.func.attr in mutators:
                    targets = [node.func.value]
            for t in targets:
                while isinstance(t, ast.Subscript | ast.Attribute) and not (
                    isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name)
                ):
                    t = t.value
                if (
                    isinstance(t, ast.Attribute)
                    and isinstance(t.value, ast.Name)
                    and t.value.id == "lesson"
                ):
                    offences.append(f"{path.name}:{node.lineno}")
    assert not offences, offences


def test_read_answer_fails_the_check_with_the_reason() -> None:
    """An unreadable typed answer fails its check with the parser's reason; a readable one
    is returned and leaves the check alone."""
    from jacobian_tutor.lessons.expr import parse_vector

    toy = Toy()
    assert toy.read_answer("went", lambda: parse_vector("1, 2", 2)).tolist() == [1.0, 2.0]
    assert "went" not in toy.feedback
    assert toy.read_answer("went", lambda: parse_vector("1, x", 2)) is None
    check = toy.view().checks[0]
    assert not check.passed and check.feedback.startswith("Could not read your answer: ")
    screw = create("screw-axes")
    screw.set_control("rank_answer", "five")
    screw.press("check_rank")
    assert {c.name: c for c in screw.view().checks}["rank"].feedback.startswith("Could not read")


def test_a_numbered_question_renews_its_round_and_reveals_once() -> None:
    """``Question.numbered``: Prediction's names, a label stating the round, New numbers for
    the next round, and ``reveal`` run once, on the round's first readable commit."""
    from jacobian_tutor.lessons.exercises.predict import Verdict

    class Rounds(Lesson):
        id = "rounds"

        def __init__(self) -> None:
            super().__init__()
            self.reveals = 0
            self.guess = Question.numbered(
                "guess", lambda: f"round {self.guess.round}: type the round", "Check",
                "typed the round", judge=self._judge, reveal=self._reveal,
            )  # fmt: skip

        def controls(self) -> tuple[Any, ...]:
            return super().controls()  # the question's field and buttons

        def _judge(self) -> Verdict:
            if not self.guess.answer.strip().isdigit():
                return Verdict("invalid", "Type a whole number.")
            ok = int(self.guess.answer) == self.guess.round
            return Verdict("correct" if ok else "wrong", "Right." if ok else "No.")

        def _reveal(self) -> str:
            self.reveals += 1
            return f" It was {self.guess.round}."

    lesson = Rounds()
    names = [c.name for c in lesson.controls()]
    assert names == ["guess_answer", "check_guess", "new_guess"]
    assert lesson.check_names() == (("guess", "typed the round"),)
    assert lesson.controls()[0].label == "round 0: type the round"
    lesson.set_control("guess_answer", "x")
    lesson.press("check_guess")  # unreadable: nothing revealed
    assert lesson.reveals == 0 and not lesson.guess.revealed
    lesson.set_control("guess_answer", "0")
    lesson.press("check_guess")
    assert lesson.passed["guess"] and lesson.feedback["guess"] == "Right. It was 0."
    lesson.press("check_guess")  # the round is shown: refused, no second reveal
    assert lesson.reveals == 1 and "New numbers" in lesson.feedback["guess"]
    lesson.press("new_guess")
    assert lesson.guess.round == 1 and lesson.guess.answer == "" and not lesson.guess.revealed
    assert lesson.controls()[0].label == "round 1: type the round"


def test_a_retry_question_is_an_exercise_not_a_prediction() -> None:
    """``retry=True``: each Check is judged and recorded, a wrong answer can be corrected,
    and press() never refuses it as an already-shown round."""

    class Quiz(Lesson):
        id = "quiz"

        def __init__(self) -> None:
            super().__init__()
            self.pick = Question(
                "pick", "2 + 2 =", "Check", "added", options=("(choose one)", "3", "4"),
                check="pick", answer_name="pick", retry=True, judge=self._judge,
            )  # fmt: skip

        def controls(self) -> tuple[Any, ...]:
            return super().controls()

        def _judge(self) -> tuple[bool, str]:
            return self.pick.answer == "4", f"you chose {self.pick.answer}"

    lesson = Quiz()
    assert lesson.predictions() == ()
    lesson.set_control("pick", "3")
    lesson.press("check_pick")
    assert not lesson.passed["pick"] and lesson.feedback["pick"] == "you chose 3"
    lesson.set_control("pick", "4")
    lesson.press("check_pick")
    assert lesson.passed["pick"] and lesson.feedback["pick"] == "you chose 4"


def test_a_question_in_parts_keeps_each_part_and_new_numbers_clears_them() -> None:
    """singularity-lock's lost direction: two typed parts, one Check; New numbers moves to
    the next round and empties both fields."""
    lesson = create("singularity-lock")
    lesson.set_control("lost_stretched", "1, 0")
    lesson.set_control("lost_folded", "-1, 0")
    assert lesson.lost_prediction.answers == {"lost_stretched": "1, 0", "lost_folded": "-1, 0"}
    values = {c.name: getattr(c, "value", None) for c in lesson.controls()}
    assert (values["lost_stretched"], values["lost_folded"]) == ("1, 0", "-1, 0")
    label = next(c.label for c in lesson.controls() if c.name == "lost_folded")
    lesson.press("new_lost")
    values = {c.name: getattr(c, "value", None) for c in lesson.controls()}
    assert (values["lost_stretched"], values["lost_folded"]) == ("", "")
    assert lesson.lost_prediction.round == 1
    assert next(c.label for c in lesson.controls() if c.name == "lost_folded") != label
