"""The lesson contract (lessons.framework.base): controls and questions declared once as
class attributes (the attribute is the value), one required hook that draws, declarative
dispatch of controls and buttons, one verdict from the judge to the panel, the standard
panel as an overridable hook, and an app that changes a lesson only through its methods."""

from __future__ import annotations

import ast
import pathlib
from dataclasses import replace
from typing import Any

import pytest

from jacobian_tutor.lessons import framework
from jacobian_tutor.lessons.catalog import create, lesson_class, lesson_ids
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import MultipleChoice, Verdict
from jacobian_tutor.lessons.framework import (
    Button,
    Lesson,
    Message,
    Panel,
    Question,
    Readout,
    Slider,
    Task,
    Toggle,
)
from jacobian_tutor.lessons.framework.declare import Declared
from jacobian_tutor.lessons.framework.view import Button as ButtonData
from jacobian_tutor.lessons.framework.view import Slider as SliderData

CASES = [(i, r) for i in lesson_ids() for r in lesson_class(i).robots]
APP = pathlib.Path(__file__).resolve().parents[1] / "app"


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_every_declared_control_has_a_handler(lesson_id: str, robot: str) -> None:
    """Each declared value control has a setter and each button an action; the base's
    set_control, press, tick and view are the ones every lesson uses (none overrides them)."""
    lesson = create(lesson_id, robot)
    setters, actions = lesson.setters(), lesson.actions()
    for c in lesson.controls():
        if isinstance(c, ButtonData):
            assert callable(actions.get(c.name)), (lesson_id, c.name)
        else:
            assert callable(setters.get(c.name)), (lesson_id, c.name)
    for method in ("set_control", "press", "tick", "view"):
        assert getattr(type(lesson), method) is getattr(Lesson, method), (lesson_id, method)


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_undeclared_names_are_refused_before_any_handler_runs(lesson_id: str, robot: str) -> None:
    """A button name passed as a value, a value control pressed, or an action the lesson has
    but does not declare now is an InputError."""
    lesson = create(lesson_id, robot)
    declared = {c.name for c in lesson.controls()}
    buttons = {c.name for c in lesson.controls() if isinstance(c, ButtonData)}
    for name in buttons:
        with pytest.raises(InputError):
            lesson.set_control(name, True)
    for name in declared - buttons:
        with pytest.raises(InputError, match="unknown button"):
            lesson.press(name)
    for name in set(lesson.actions()) - buttons:
        with pytest.raises(InputError, match="unknown button"):
            lesson.press(name)


def test_a_lesson_must_define_draw() -> None:
    """Leaving out the one required hook (draw: what the lesson shows) is a TypeError at
    creation, naming it; a lesson that declares nothing has no controls and no checks."""

    class Incomplete(Lesson):
        id = "incomplete"

    with pytest.raises(TypeError, match="draw"):
        Incomplete()  # type: ignore[abstract]

    class Bare(Lesson):
        id = "bare"

        def draw(self) -> tuple[Any, ...]:
            return ()

    bare = Bare()
    assert (bare.controls(), bare.setters(), bare.actions(), bare.check_names()) == ((), {}, {}, ())


class Toy(Lesson):
    """A minimal lesson: a slider with a side effect, a toggle, a button, a task; no standard
    ellipse."""

    id = "toy"
    gain = Slider("gain", 0.0, 2.0, 0.1, 1.0, group="G", then=lambda self: self.restart())
    on = Toggle("on", group="G")
    go = Button("go", then=lambda self: self.went())
    went_check = Task("pressed go", name="went")

    def setup(self) -> None:
        self.presses, self.restarts = 0, 0

    def restart(self) -> None:
        self.restarts += 1

    def went(self) -> None:
        self.presses += 1
        self.pass_check("went", True, "went")

    def draw(self) -> tuple[Any, ...]:
        return (Message("info", "gain is high"),) if self.gain > 1.5 else ()

    def readouts(self) -> tuple[Any, ...]:
        return (Readout("gain", "gain", self.gain, f"{self.gain:g}"),)

    def panel(self) -> Panel:
        p = super().panel()
        return Panel(overlays=(), readouts=p.readouts[-1:], plots=())


def test_the_attribute_is_the_value_and_its_name_the_controls() -> None:
    """A declared control is named after its attribute, shows the instance's value, and
    each lesson keeps its own values (the class attribute stays the declaration)."""
    a, b = Toy(), Toy()
    assert [c.name for c in a.controls()] == ["gain", "on", "go"]
    assert isinstance(a.controls()[0], SliderData) and a.controls()[0].value == 1.0
    a.set_control("gain", 1.5)
    assert (a.gain, b.gain) == (1.5, 1.0) and a.controls()[0].value == 1.5
    assert isinstance(Toy.gain, Slider) and isinstance(Toy.__dict__["go"], Button)
    assert [p.name for p in Toy.parts] == ["gain", "on", "go", "went"]
    assert a.check_names() == (("went", "pressed go"),)


def test_dispatch_validates_then_calls_the_handler() -> None:
    """set_control validates against the declaration, keeps the value, runs ``then``; a bad
    value changes nothing and runs nothing."""
    toy = Toy()
    toy.set_control("gain", 1.5)
    assert (toy.gain, toy.restarts) == (1.5, 1)
    for bad in (float("nan"), 3.0, "1", True):
        with pytest.raises(InputError):
            toy.set_control("gain", bad)
    assert (toy.gain, toy.restarts) == (1.5, 1)  # nothing changed, no restart
    with pytest.raises(InputError, match="unknown control"):
        toy.set_control("nope", 1.0)
    toy.set_control("on", True)
    assert toy.on is True and toy.restarts == 1
    toy.press("go")
    assert toy.presses == 1 and toy.view().checks[0].passed


def two(lesson: Lesson) -> bool:
    return lesson.robot.nq == 2


class PlanarOnly(Lesson):
    """Declarations a lesson has on some robots only (``when=``)."""

    id = "planar-only"
    robots = ("planar2", "planar3")
    both = Toggle("on every arm")
    only = Toggle("on the 2-link arm", when=two)
    press_me = Button("2-link", then=lambda self: None, when=two)
    task = Task(lambda self: f"a {self.robot.nq}-link check", when=two)
    asked = Question("q", "Check", "2-link", judge=lambda self: Verdict("invalid", ""), when=two)

    def draw(self) -> tuple[Any, ...]:
        return ()


def test_a_declaration_with_when_exists_only_where_it_holds() -> None:
    """``when=`` false: no control, setter, action, check or prediction; true: all of them
    (a task's description may be a function of the lesson); set_control and press refuse
    its names where it does not hold."""
    two, three = PlanarOnly("planar2"), PlanarOnly("planar3")
    assert [c.name for c in two.controls()] == [
        "both", "only", "press_me", "predict_asked", "check_asked", "new_asked"
    ]  # fmt: skip
    assert [c.name for c in three.controls()] == ["both"]
    assert set(three.setters()) == {"both"} and not three.actions()
    assert three.check_names() == () and three.predictions() == ()
    assert two.check_names() == (("task", "a 2-link check"), ("predict_asked", "2-link"))
    assert len(two.predictions()) == 1
    with pytest.raises(InputError):
        three.set_control("only", True)
    with pytest.raises(InputError):
        three.press("press_me")
    with pytest.raises(InputError):
        three.restore_passed("task")


def test_controls_are_computed_once_per_input(monkeypatch: pytest.MonkeyPatch) -> None:
    """An input and the app's controls() after it build the declared controls once (not
    once per call); the values follow every input."""
    calls: list[str] = []
    original = Slider.controls_of

    def counted(self: Slider, lesson: Any) -> Any:
        calls.append(self.name)
        return original(self, lesson)

    monkeypatch.setattr(Slider, "controls_of", counted)
    toy = Toy()
    toy.controls()
    calls.clear()
    toy.set_control("gain", 0.5)  # validates against the controls computed before
    assert toy.controls() is toy.controls() and toy.controls()[0].value == 0.5
    assert calls == ["gain"]


def test_the_panel_hook_replaces_the_name_filter() -> None:
    """A lesson's panel() decides what of the standard panel its view shows; the readouts
    hook adds the lesson's own after it, and a frame between panel updates calls neither."""
    toy = Toy()
    view = toy.view()
    assert view.overlays == () and view.plots == ()
    assert [r.name for r in view.readouts] == ["rank", "gain"]
    assert toy.view(readouts=False).readouts == ()
    manip = create("manipulability")
    names = {o.name for o in manip.view().overlays}
    assert "ellipsoid" not in names and "velocity_ellipsoid" in names
    assert {"mu", "kappa", "sigma"} <= {r.name for r in manip.view().readouts}
    assert "ellipsoid" in {o.name for o in create("nullspace").view().overlays}


def test_messages_come_from_draw() -> None:
    """What draw returns is split by kind: messages to the view's messages, the student's
    arm added by the base."""
    toy = Toy()
    assert toy.view().messages == () and [a.name for a in toy.view().arms] == ["robot"]
    toy.set_control("gain", 2.0)
    assert toy.view().messages == (Message("info", "gain is high"),)
    screw = create("screw-axes")
    assert len(screw.view().messages) == 2 and "Modern Robotics" in screw.view().messages[0].text
    task = create("task-space-control")
    task.set_control("step_factor_answer", "0.5")
    task.press("check_step_factor")  # its regime note is hidden until then (issue 19)
    task.set_control("predict_trend", task.trend.options[1])  # and until the trend is
    task.press("check_trend")
    task.set_control("kp", 60.0)
    task.set_control("dt", 0.05)  # Kp·Δt = 3
    assert any("> 2" in m.text for m in task.view().messages)


def test_restore_passed_is_the_way_in_for_stored_results() -> None:
    lesson = create("jacobian-2dof")
    lesson.restore_passed("match")
    check = {c.name: c for c in lesson.view().checks}["match"]
    assert check.passed and check.feedback == "On an earlier visit."
    with pytest.raises(InputError):
        lesson.restore_passed("no-such-check")


def test_the_framework_exports_at_most_30_names_and_declarations_only_from_it() -> None:
    """``lessons.framework`` is the one import of a lesson author: at most 30 names, and
    every declaration an author writes is among them."""
    assert len(framework.__all__) <= 30
    declared = {n for n in framework.__all__ if isinstance(getattr(framework, n), type)}
    kinds = {n for n in declared if issubclass(getattr(framework, n), Declared)}
    assert kinds == {"Slider", "Toggle", "Choice", "TextField", "Button", "Question", "Task",
                     "LinkLengths"}  # fmt: skip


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


class Rounds(Lesson):
    """A numbered question whose answer is the round number."""

    id = "rounds"
    guess = Question(
        lambda self: f"round {self.guess.round}: type the round", "Check", "typed the round",
        new_label="New numbers", judge=lambda self: self.judge(), reveal=lambda self: self.show(),
    )  # fmt: skip

    def setup(self) -> None:
        self.reveals = 0

    def judge(self) -> Verdict:
        if not self.guess.answer.strip().isdigit():
            return Verdict("invalid", "Type a whole number.")
        ok = int(self.guess.answer) == self.guess.round
        return Verdict("correct" if ok else "wrong", "Right." if ok else "No.")

    def show(self) -> str:
        self.reveals += 1
        return f" It was {self.guess.round}."

    def draw(self) -> tuple[Any, ...]:
        return ()


def test_a_numbered_question_renews_its_round_and_reveals_once() -> None:
    """A question with ``new_label``: its field, Check and New-numbers buttons named from its
    attribute, a label stating the round, ``reveal`` run once, on the round's first
    readable commit (an unreadable answer reveals nothing), New numbers for the next."""
    lesson = Rounds()
    names = [c.name for c in lesson.controls()]
    assert names == ["predict_guess", "check_guess", "new_guess"]
    assert lesson.check_names() == (("predict_guess", "typed the round"),)
    assert lesson.controls()[0].label == "round 0: type the round"
    lesson.set_control("predict_guess", "x")
    lesson.press("check_guess")  # unreadable: nothing revealed
    assert lesson.reveals == 0 and not lesson.guess.revealed
    assert lesson.feedback["predict_guess"] == "Type a whole number."
    lesson.set_control("predict_guess", "0")
    lesson.press("check_guess")
    assert lesson.passed["predict_guess"]
    assert lesson.feedback["predict_guess"] == "Right. It was 0."
    lesson.press("check_guess")  # the round is shown: refused, no second reveal
    assert lesson.reveals == 1 and "New numbers" in lesson.feedback["predict_guess"]
    lesson.press("new_guess")
    assert lesson.guess.round == 1 and lesson.guess.answer == "" and not lesson.guess.revealed
    assert lesson.controls()[0].label == "round 1: type the round"


def test_one_verdict_from_the_judge_to_the_panel() -> None:
    """The Verdict a judge returns is the one the lesson records and the panel's check
    shows (its message and outcome), not a copy in another shape; a wrong committed one
    gets only the way on added (issue 19: no dead end)."""
    seen: list[Verdict] = []

    class Once(Rounds):
        id = "once"

        def judge(self) -> Verdict:
            seen.append(super().judge())
            return seen[-1]

        def show(self) -> str:
            return ""

    lesson = Once()
    lesson.set_control("predict_guess", "3")
    lesson.press("check_guess")
    (verdict,) = seen
    recorded = lesson.verdicts["predict_guess"]
    assert verdict.status == "wrong" and recorded == replace(verdict, message=recorded.message)
    assert recorded.message.startswith(verdict.message) and "«New numbers»" in recorded.message
    (check,) = lesson.view().checks
    assert (check.passed, check.last, check.feedback) == (False, False, recorded.message)


def test_a_retry_question_is_an_exercise_not_a_prediction() -> None:
    """``retry=True``: each Check is judged and recorded, a wrong answer can be corrected,
    and press() never refuses it as an already-shown round; a choice is judged by its
    MultipleChoice."""

    class Quiz(Lesson):
        id = "quiz"
        pick = Question(
            "2 + 2 =", "Check", "added", retry=True,
            choice=MultipleChoice(("(choose one)", "3", "4"), ("Pick.", "No: 3.", "Yes: 4."), 2),
        )  # fmt: skip

        def draw(self) -> tuple[Any, ...]:
            return ()

    lesson = Quiz()
    assert lesson.predictions() == ()
    lesson.set_control("predict_pick", "3")
    lesson.press("check_pick")
    assert not lesson.passed["predict_pick"] and lesson.feedback["predict_pick"] == "No: 3."
    lesson.set_control("predict_pick", "4")
    lesson.press("check_pick")
    assert lesson.passed["predict_pick"] and lesson.feedback["predict_pick"] == "Yes: 4."


def test_a_choice_left_on_its_placeholder_commits_nothing() -> None:
    """A prediction by choice: "(choose one)" is unreadable (nothing revealed), a pick is
    committed once."""

    class Pick(Lesson):
        id = "pick"
        pick = Question(
            "2 + 2 =", "Check", "added",
            choice=MultipleChoice(("(choose one)", "3", "4"), ("Pick.", "No: 3.", "Yes: 4."), 2),
        )  # fmt: skip

        def draw(self) -> tuple[Any, ...]:
            return ()

    lesson = Pick()
    lesson.press("check_pick")
    assert not lesson.pick.revealed and lesson.feedback["predict_pick"] == "Pick."
    lesson.set_control("predict_pick", "3")
    lesson.press("check_pick")
    assert lesson.pick.revealed and lesson.last_verdict["predict_pick"] is False


def test_a_question_in_parts_keeps_each_part_and_new_numbers_clears_them() -> None:
    """singularity-lock's lost direction: two typed parts, one Check; New numbers moves to
    the next round and empties both fields."""
    lesson = create("singularity-lock")
    lesson.set_control("lost_stretched", "1, 0")
    lesson.set_control("lost_folded", "-1, 0")
    assert lesson.lost.answers == {"lost_stretched": "1, 0", "lost_folded": "-1, 0"}
    values = {c.name: getattr(c, "value", None) for c in lesson.controls()}
    assert (values["lost_stretched"], values["lost_folded"]) == ("1, 0", "-1, 0")
    label = next(c.label for c in lesson.controls() if c.name == "lost_folded")
    lesson.press("new_lost")
    values = {c.name: getattr(c, "value", None) for c in lesson.controls()}
    assert (values["lost_stretched"], values["lost_folded"]) == ("", "")
    assert lesson.lost.round == 1
    assert next(c.label for c in lesson.controls() if c.name == "lost_folded") != label


def test_a_declaration_may_not_hide_the_base() -> None:
    """A control named like a hook of the base (here ``home``, the reset hook) is a
    TypeError when the class is defined, not a recursion when the student resets."""
    with pytest.raises(TypeError, match="home"):

        class Clash(Lesson):
            id = "clash"
            home = Button("home", then=lambda self: self.reset())

            def draw(self) -> tuple[Any, ...]:
                return ()
