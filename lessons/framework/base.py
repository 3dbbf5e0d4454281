"""The lesson contract: declarations in, one hook that draws, a plain-data view out.

A lesson is a class. Its metadata are class attributes (``id``, ``title``, ``goal``,
``text``, ``robots``; optional ``prerequisites``, ``panel_shows``, ``hand``,
``shared_checks``); its controls and questions are declared once, as class attributes in
display order (:mod:`lessons.framework.declare`, :mod:`lessons.framework.question`): the
attribute's name is the control's name and ``self.<attr>`` its current value. It defines
one hook, :meth:`Lesson.draw`, and, as it needs, the optional :meth:`Lesson.readouts`,
:meth:`Lesson.step` (with :meth:`Lesson.animating`), :meth:`Lesson.posed` (the arm moved)
and :meth:`Lesson.setup` (state that is not a control). Everything else is the base's:
the student's arm ``q``, the hand gizmo (``hand = True``), the standard panel, the σ/μ
history, validating and dispatching every input, and the record of the checks (a
question's verdict is recorded by the base; a :class:`~lessons.framework.declare.Task` by
:meth:`Lesson.pass_check`).

The app reads a lesson only through :meth:`Lesson.controls` (plain data, computed once per
input), :meth:`Lesson.check_names`, :meth:`Lesson.view`, :meth:`Lesson.target_spec` and
:meth:`Lesson.animating`, and changes it only through the input methods
(:meth:`Lesson.set_control`, :meth:`Lesson.press`, :meth:`Lesson.set_joint`,
:meth:`Lesson.set_target`, :meth:`Lesson.tick`, :meth:`Lesson.reset`) and
:meth:`Lesson.restore_passed`. Tests drive a lesson exactly as the browser does.

Units: radians and metres inside; a ``Slider`` with ``unit="deg"`` is shown and set in
degrees, and the lesson keeps the displayed value.
"""

from __future__ import annotations

import abc
import hashlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any, ClassVar, final

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import Analysis
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework.declare import Declared
from jacobian_tutor.lessons.framework.hand import (
    follow_hand,
    hand_point,
    hand_pose,
    hand_reach,
    hand_spec,
)
from jacobian_tutor.lessons.framework.history import LIVE_SPAN, History
from jacobian_tutor.lessons.framework.inputs import as_float, as_transform, control_value
from jacobian_tutor.lessons.framework.panel import (
    PANEL_QUANTITIES,
    Panel,
    introduced,
    standard_panel,
)
from jacobian_tutor.lessons.framework.question import Prediction, Question
from jacobian_tutor.lessons.framework.view import (
    LIVE_T,
    SIM_T,
    ArmView,
    Button,
    Check,
    Control,
    Message,
    Overlay,
    Plot,
    Readout,
    TargetSpec,
    View,
)
from jacobian_tutor.lessons.robots import Robot, load, spatial_extras
from jacobian_tutor.lessons.types import Array

#: What :meth:`Lesson.draw` returns: the arms (ghosts; the student's is the base's unless
#: one is named "robot"), overlays and messages to show now, in any order.
Drawn = ArmView | Overlay | Message
#: What :meth:`Lesson.readouts` returns: readouts and plots (sent a few times a second).
Read = Readout | Plot


def student_seed(student: int | str) -> int:
    """A student's seed from their token or id: a 63-bit number (0 stays 0)."""
    if student in (0, ""):
        return 0
    digest = hashlib.sha256(str(student).encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1 or 1


class Lesson(abc.ABC):
    """Base class of an interactive lesson: declare, then define :meth:`draw`."""

    id: ClassVar[str] = ""
    title: ClassVar[str] = ""
    goal: ClassVar[str] = ""
    text: ClassVar[str] = ""  # markdown: what to do, what to notice
    robots: ClassVar[tuple[str, ...]] = ("planar2",)  # the first is the default
    #: Lessons (ids) to do first; ``None``: the lesson before this one on the guided path.
    prerequisites: ClassVar[tuple[str, ...] | None] = None
    #: The standard-panel quantities shown (names from ``PANEL_QUANTITIES``).
    panel_shows: ClassVar[tuple[str, ...]] = PANEL_QUANTITIES
    hand: ClassVar[bool] = False  # pose the arm by dragging its hand
    #: The one clock of the lesson's time plots, the σ/μ history's too: ``LIVE_T`` (seconds
    #: since the lesson opened) or ``SIM_T`` (its simulated time, kept in ``self.t_sim``).
    plot_clock: ClassVar[str] = LIVE_T
    #: The longest step :meth:`step` integrates at once (seconds; a tick of ``dt`` runs
    #: ``ceil(dt / substep)`` of them), or None. When a full class limits the simulated
    #: time per frame, the app then gives whole substeps (a tick of 1.25 substeps costs
    #: two, for a quarter more motion).
    substep: ClassVar[float | None] = None
    #: Checks whose question is the same on every robot: kept once per lesson.
    shared_checks: ClassVar[frozenset[str]] = frozenset()
    #: A lesson offering a spatial arm (ur5/panda) offers the instructor's own (--urdf)
    #: too, unless it says False (its numbers are tied to its robots).
    own_arm: ClassVar[bool] = True
    #: The declarations, in declared order (base classes' first), found once per class.
    parts: ClassVar[tuple[Declared, ...]] = ()
    robot: Robot  # the student's arm: its model ...
    student: int = 0  # the seed of the student's rounds (set_student)
    q: Array  # ... and its joint values (n,)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        found: dict[str, Declared] = {}
        for klass in reversed(cls.__mro__):
            for attr, value in klass.__dict__.items():
                if isinstance(value, Declared):
                    if hasattr(Lesson, attr):
                        raise TypeError(f"{cls.__name__}.{attr} would hide Lesson.{attr}")
                    found[attr] = value
        cls.parts = tuple(found.values())

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        name = robot or self.robots[0]
        if name not in self.robots and name not in spatial_extras(self.robots, self.own_arm):
            raise InputError(
                f"lesson {self.id!r} offers robots {', '.join(self.robots)}, not {name!r}"
            )
        self.robot: Robot = load(name)
        self.q: Array = self.robot.neutral()
        self.clock = clock
        self.t0 = clock()
        self.passed: dict[str, bool] = {}
        self.feedback: dict[str, str] = {}
        self.last_verdict: dict[str, bool] = {}
        self.verdicts: dict[str, Verdict] = {}
        self.sigma_history = History(["σ_min", "σ_max", "μ"], span=LIVE_SPAN)
        self._hand_goal: tuple[Array, Array] | None = None  # (goal, the q it produced)
        self._record()
        self.setup()
        self._changed()

    # -- the hooks a lesson defines ---------------------------------------------------------
    @abc.abstractmethod
    def draw(self) -> Sequence[Drawn]:
        """What the lesson draws now, beside the standard panel: overlays, ghost arms and
        messages (every frame)."""

    def readouts(self) -> Sequence[Read]:
        """The lesson's readouts and plots (read a few times a second); none by default."""
        return ()

    def setup(self) -> None:
        """Called once when the lesson opens: set the state that is not a control."""
        return None

    def step(self, dt: float) -> bool:
        """Advance the lesson's own time by ``dt`` s (validated); return whether anything
        changed. Called while :meth:`animating`."""
        return False

    def animating(self) -> bool:
        """Whether the lesson wants :meth:`step` calls now (a run is playing)."""
        return False

    def posed(self) -> None:
        """Called after the student's arm moved (a slider, the hand, :meth:`set_joints`); it
        may move ``self.q`` on (a replay shows its run from the new start)."""
        return None

    def panel(self) -> Panel:
        """The standard panel (velocity ellipse(oid), det J, μ, κ, σ, rank, the σ/μ plot),
        limited to :attr:`panel_shows`; override to change or drop parts."""
        return self._standard_panel(readouts=True)

    def _standard_panel(self, readouts: bool) -> Panel:
        """:meth:`panel` of the framework; ``readouts=False``: its scene part only (the
        ellipsoid), for a view without readouts and plots (their texts are not built)."""
        ellipsoid, read = standard_panel(self.robot, self.q, self.current_analysis(), readouts)
        clock = self.plot_clock
        plots = (
            (self.sigma_history.plot("sigma", "Singular values and μ", clock),) if readouts else ()
        )
        panel = Panel(overlays=(ellipsoid,), readouts=read, plots=plots)
        return introduced(panel, self.panel_shows)

    # -- what the app reads -----------------------------------------------------------------
    def controls(self) -> tuple[Control, ...]:
        """The declared controls as plain data with their current values (joint sliders and
        the target are the app's), computed once per input."""
        cached = self.__dict__.get("_controls")
        if cached is None:
            cached = tuple(c for p in self._offered() for c in p.controls_of(self))
            self.__dict__["_controls"] = cached
        return cached

    def setters(self) -> Mapping[str, Callable[[Any], None]]:
        """``{name: setter}`` of every declared value control."""
        return {k: f for p in self._offered() for k, f in p.setters_of(self).items()}

    def actions(self) -> Mapping[str, Callable[[], None]]:
        """``{name: action}`` of every declared button."""
        return {k: f for p in self._offered() for k, f in p.actions_of(self).items()}

    def check_names(self) -> tuple[tuple[str, str], ...]:
        """``(name, description)`` of each check, in declared order."""
        return tuple(c for p in self._offered() for c in p.checks_of(self))

    def predictions(self) -> tuple[Prediction, ...]:
        """The rounds of every declared prediction (not the ``retry`` exercises)."""
        found = (p.prediction_of(self) for p in self._offered() if isinstance(p, Question))
        return tuple(p for p in found if p is not None)

    def hidden(self) -> frozenset[str]:
        """The names of what the view leaves out now: what each prediction declares gives
        its answer away (``Question(hides=…)``), until its round is committed."""
        questions = (p for p in self._offered() if isinstance(p, Question))
        return frozenset(n for q in questions for n in q.hidden_in(self))

    def target_spec(self) -> TargetSpec | None:
        """A draggable target, or None (the hand gizmo when ``hand`` is declared)."""
        return hand_spec(self.robot) if self.hand else None

    def target(self) -> Array | None:
        """``T_world_target`` (4, 4) when the lesson has a target. With ``hand``: the hand,
        or where the student left the gizmo while the arm has not moved since."""
        if not self.hand:
            return None
        goal = self._hand_goal
        if goal is not None and np.array_equal(goal[1], self.q):
            return hand_pose(self.robot, goal[0])
        return hand_pose(self.robot, hand_point(self.robot, self.q))

    # -- inputs -----------------------------------------------------------------------------
    def set_joints(self, q: ArrayLike) -> None:
        """Set the arm; clamped to the joint limits. Raises :class:`InputError` on a wrong
        shape or a value that is not finite."""
        try:
            self.q = self.robot.clamp(q)
        except ValueError as exc:
            raise InputError(str(exc)) from exc
        self.posed()
        self._record()
        self._changed()

    @final
    def set_joint(self, index: int, value: float) -> None:
        """Set one joint (radians) from its slider."""
        if not isinstance(index, int) or not 0 <= index < self.robot.nq:
            raise InputError(f"joint index must be 0..{self.robot.nq - 1}, got {index!r}")
        v = as_float(self.robot.joint_names[index], value, -1e3, 1e3)
        q = self.q.copy()
        q[index] = v
        self.set_joints(q)

    def set_target(self, T_world_target: ArrayLike) -> None:
        """Move the target (from the gizmo), validated (a rigid transform within three arm
        lengths of the base): with ``hand``, the arm follows the dragged hand; a lesson with
        a target of its own (:meth:`target_spec`) gets :meth:`goal_moved`."""
        if self.target_spec() is None:
            raise InputError(f"lesson {self.id!r} has no target")
        T = as_transform("target", T_world_target, 3.0 * hand_reach(self.robot))
        if self.hand:
            goal = T[:2, 3] if self.robot.planar else T[:3, 3]
            self.set_joints(follow_hand(self.robot, self.q, goal))
            self._hand_goal = (goal, self.q.copy())
        else:
            self.goal_moved(T)
        self._changed()

    def goal_moved(self, T_world_target: Array) -> None:
        """The lesson's own target (its :meth:`target_spec`) was dragged to
        ``T_world_target`` (4, 4), already validated; override with :meth:`target`."""
        raise InputError(f"lesson {self.id!r} has no target of its own")

    @final
    def set_control(self, name: str, value: Any) -> None:
        """Change one declared control: validate ``value`` against its declaration, then
        keep it (and run its ``then``). Raises :class:`InputError` and changes nothing on an
        unknown name or a bad value."""
        checked = control_value(self.controls(), name, value)
        setter = self.setters().get(name)
        if setter is None:
            raise InputError(f"unknown control {name!r}")
        setter(checked)
        self._changed()

    @final
    def press(self, name: str) -> None:
        """Press a declared button. Raises :class:`InputError` on a name that is not a button
        declared now. The Check button of a prediction whose round is already revealed runs
        nothing: its check fails with the prediction's ``shown`` text."""
        buttons = {c.name: c for c in self.controls() if isinstance(c, Button)}
        button = buttons.get(name) if isinstance(name, str) else None
        action = self.actions().get(name) if button is not None else None
        if button is None or action is None:
            raise InputError(f"unknown button {name!r}")
        shown = [p for p in self.predictions() if p.name == button.check and p.revealed]
        if shown:
            self.pass_check(shown[0].name, False, shown[0].over())
        else:
            action()
        self._changed()

    @final
    def tick(self, dt: float) -> bool:
        """Advance time by ``dt`` seconds (:meth:`step`); return whether anything changed."""
        dt = as_float("dt", dt, 0.0, 10.0)
        changed = bool(self.step(dt))
        if changed:
            self._record()
            self._changed()
        return changed

    def reset(self) -> None:
        """The app's "reset" button: :meth:`home`."""
        self.home()
        self._changed()

    def home(self) -> None:
        """Back to the start: by default the home posture (override to also restart a run)."""
        self.set_joints(self.robot.neutral())

    # -- the record of the checks -----------------------------------------------------------
    def record(self, name: str, verdict: Verdict) -> None:
        """Record ``verdict`` as check ``name``'s latest result (a pass is kept once earned;
        a failed attempt after a pass says so)."""
        earlier = self.passed.get(name, False)
        ok = verdict.correct
        self.passed[name] = earlier or ok
        self.last_verdict[name] = ok
        self.verdicts[name] = verdict
        message = verdict.message
        self.feedback[name] = message if ok or not earlier else f"(Passed earlier.) {message}"

    def set_student(self, student: int | str) -> None:
        """Seed every prediction's rounds for one student (their token or client id: hashed,
        so a string works): reproducible for them, different between students. Called by the
        app once, before the student answers; 0 is no one in particular."""
        self.student = student_seed(student)
        for p in self.predictions():
            p.student = self.student

    def forget(self, name: str) -> None:
        """Clear check ``name``'s last verdict (a new round starts); a pass is kept."""
        for kept in (self.last_verdict, self.verdicts, self.feedback):
            kept.pop(name, None)

    def pass_check(self, name: str, ok: bool, feedback: str) -> None:
        """Record a check the lesson grades itself: right or wrong, and why."""
        self.record(name, Verdict("correct" if ok else "wrong", feedback))

    def restore_passed(self, name: str, feedback: str = "On an earlier visit.") -> None:
        """Mark check ``name`` passed from a stored result (the app's progress store).
        Raises :class:`InputError` for a check it does not have."""
        if name not in {n for n, _ in self.check_names()}:
            raise InputError(f"lesson {self.id!r} has no check {name!r}")
        self.passed[name] = True
        self.feedback.setdefault(name, feedback)

    def progress_key(self, name: str) -> str:
        """The key check ``name`` is kept under: ``name@robot`` when the lesson offers
        several robots and the check is not in ``shared_checks``, else ``name``."""
        if len(self.robots) > 1 and name not in self.shared_checks:
            return f"{name}@{self.robot.name}"
        return name

    def checks(self) -> tuple[Check, ...]:
        """Each check as the view shows it."""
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

    # -- output -----------------------------------------------------------------------------
    def now(self) -> float:
        """Seconds since the lesson started, from its clock."""
        return self.clock() - self.t0

    def plot_time(self) -> float:
        """Now on :attr:`plot_clock`: :meth:`now`, or for ``SIM_T`` the lesson's simulated
        time ``t_sim`` (0 before its setup has set it)."""
        if self.plot_clock == SIM_T:
            return float(self.__dict__.get("t_sim", 0.0))
        return self.now()

    def current_analysis(self) -> Analysis:
        """``analyze(robot.task_jacobian(q))`` at the current ``q`` (computed once per q)."""
        return self.robot.posture(self.q).analysis

    @final
    def view(self, readouts: bool = True) -> View:
        """Everything to draw now: the panel, then the lesson's own.

        Args:
            readouts: False for a frame between two panel updates: no readouts or plots
                (the lesson's :meth:`readouts` is not called).
        """
        own = type(self).panel is not Lesson.panel  # a lesson's own panel: always whole
        panel = self.panel() if readouts or own else self._standard_panel(readouts=False)
        hidden = self.hidden()
        drawn = tuple(d for d in self.draw() if getattr(d, "name", None) not in hidden)
        arms = [d for d in drawn if isinstance(d, ArmView)]
        if not any(a.name == "robot" for a in arms):
            arms.insert(0, ArmView("robot", self.q.copy()))
        read = tuple(r for r in self.readouts() if r.name not in hidden) if readouts else ()
        robot, lengths = self.robot.name, self.robot.link_lengths
        return View(
            arms=tuple(
                a if a.robot else replace(a, robot=robot, link_lengths=lengths) for a in arms
            ),
            overlays=(
                *panel.overlays,
                *(d for d in drawn if not isinstance(d, ArmView | Message)),
            ),
            readouts=(*panel.readouts, *(r for r in read if isinstance(r, Readout)))
            if readouts
            else (),
            plots=(*panel.plots, *(p for p in read if isinstance(p, Plot))) if readouts else (),
            messages=tuple(d for d in drawn if isinstance(d, Message)),
            checks=self.checks(),
            target=self.target(),
        )

    # -- the framework's own ----------------------------------------------------------------
    def _record(self) -> None:
        """Sample the σ/μ history at the current arm (the framework calls it on every
        change of the arm)."""
        self._recorded = (self.robot, self.q.copy())
        a = self.current_analysis()
        sigma = a.singular_values
        t = self.plot_time()
        if self.sigma_history.x and t < self.sigma_history.x[-1]:  # the simulation restarted
            self.sigma_history.clear()
        self.sigma_history.add(
            t,
            {"σ_min": a.sigma_min, "σ_max": float(sigma[0]), "μ": a.manipulability},
        )

    def _offered(self) -> tuple[Declared, ...]:
        """The declarations this lesson has (``when=``), in declared order."""
        return tuple(p for p in self.parts if p.offered(self))

    def _changed(self) -> None:
        """An input changed the lesson: the controls are computed again when next asked, and
        the σ/μ history samples the arm if it moved (or was rebuilt) since its last sample."""
        self.__dict__.pop("_controls", None)
        robot, q = self._recorded
        if robot is not self.robot or not np.array_equal(q, self.q):
            self._record()
