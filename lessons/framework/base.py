"""The seam between lessons and the app: declared controls in, a plain-data view out.

A lesson never draws. It declares its controls (:data:`Control`), takes inputs
(:meth:`Lesson.set_control`, :meth:`Lesson.press`, :meth:`Lesson.set_joints`,
:meth:`Lesson.set_target`, :meth:`Lesson.tick`) and returns a :class:`View`.

The contract, small and explicit: every lesson defines the abstract
:meth:`Lesson.controls`; :meth:`Lesson.setters`, :meth:`Lesson.actions` and
:meth:`Lesson.check_names` default to the entries of the :class:`Question` objects the
lesson holds (:meth:`Lesson.questions`), which also close a lesson's own lists
(``*super().controls()``).
``setters()`` maps each value control's name to what it does with
the validated value (a control declared with ``store="attr"`` is kept in ``self.attr`` by
the base's) and ``actions()`` each button's name to what it does: the base's
:meth:`Lesson.set_control` and :meth:`Lesson.press` validate against the declarations and
dispatch (lessons do not override them). Everything else has a default: the overlays,
readouts and plots a lesson adds, its :meth:`Lesson.panel` (the standard panel, overridable)
and :meth:`Lesson.current_messages`. The app reads a lesson only through these methods and
:meth:`Lesson.view`, and changes it only through the input methods and
:meth:`Lesson.restore_passed`. The app turns
declarations into GUI elements and views into scene updates; tests drive a lesson exactly
as the browser does, without a browser. Values from the browser are validated by
:mod:`lessons.framework.inputs` (its helpers are re-exported here).

The record of the checks (passed, feedback, the questions and predictions a lesson holds,
committing a judged prediction) is :class:`~lessons.framework.checks.ChecksMixin`, which
:class:`Lesson` extends; this module is the contract.

Units: radians and metres inside; a :class:`Slider` with ``unit="deg"`` is shown and set in
degrees by the app, but :meth:`Lesson.set_control` always receives the displayed value.
"""

from __future__ import annotations

import abc
import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import partial
from typing import Any, ClassVar, final

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import Analysis
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.checks import ChecksMixin
from jacobian_tutor.lessons.framework.controls import ValueControl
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
from jacobian_tutor.lessons.framework.view import (
    LIVE_T,
    ArmView,
    Button,
    Control,
    Message,
    Overlay,
    Plot,
    Readout,
    TargetSpec,
    View,
)
from jacobian_tutor.lessons.robots import Robot, load, spatial_extras
from jacobian_tutor.lessons.types import Action, Array, Setter

# -- the base class ----------------------------------------------------------------------


class Lesson(ChecksMixin, abc.ABC):
    """Base class of an interactive lesson: define the four abstract methods, override the
    rest as the lesson needs.

    Class attributes: ``id``, ``title``, ``goal`` (one line), ``robots`` (names it offers;
    the first is the default), ``text`` (markdown: what to do, what to notice),
    ``shared_checks`` (checks whose question is the same on every robot: kept once per
    lesson; every other check of a lesson offering several robots is kept per robot).

    The base keeps the student's arm ``q``, the joint sliders, an optional target, the
    standard panel and σ/μ plot, and the checks passed; subclasses add controls and overlays.

    ``hand = True`` declares the "pose by dragging the hand" target: a gizmo on the end
    effector that moves the arm (:func:`~lessons.framework.hand.follow_hand`); the sliders,
    readouts and plots follow. A lesson whose target is something else (a controller's
    goal) overrides :meth:`target_spec`, :meth:`set_target` and :meth:`target` instead.
    """

    id: ClassVar[str] = ""
    title: ClassVar[str] = ""
    goal: ClassVar[str] = ""
    text: ClassVar[str] = ""
    robots: ClassVar[tuple[str, ...]] = ("planar2",)
    #: Lessons (ids) to do first; ``None``: the lesson before this one on the guided path
    #: (:meth:`lessons.catalog.Registry.path`).
    prerequisites: ClassVar[tuple[str, ...] | None] = None
    #: The standard-panel quantities this lesson has introduced by now (names from
    #: :data:`~lessons.framework.panel.PANEL_QUANTITIES`); the panel shows only these.
    panel_shows: ClassVar[tuple[str, ...]] = PANEL_QUANTITIES
    hand: ClassVar[bool] = False  # pose the arm by dragging its hand
    shared_checks: ClassVar[frozenset[str]] = frozenset()
    # A lesson offering a spatial arm (ur5/panda) offers the instructor's own (--urdf) too,
    # unless it says False (its numbers are tied to its robots).
    own_arm: ClassVar[bool] = True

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
        super().__init__()  # the checks' record (ChecksMixin)
        self.messages: list[Message] = []
        self.sigma_history = History(["σ_min", "σ_max", "μ"], span=LIVE_SPAN)
        self._hand_goal: tuple[Array, Array] | None = None  # (goal, the q it produced)
        self._record()

    # -- the contract: every lesson defines controls(); questions come from the base ------
    @abc.abstractmethod
    def controls(self) -> tuple[Control, ...]:
        """The lesson's controls (joint sliders and the target are the app's), each with
        ``group=`` as a keyword when it has one. A lesson returns its own, then
        ``*super().controls()``: the answer control(s), Check button and (numbered rounds)
        New-numbers button of each of its :meth:`questions` (a lesson whose only controls
        are questions returns just that)."""
        return tuple(c for q in self.questions() for c in q.controls())

    def setters(self) -> Mapping[str, Setter]:
        """``{name: setter}`` for every declared slider, toggle, choice and text field: what
        :meth:`set_control` does with the validated value. By default: each control declared
        with ``store="attr"`` stores its value in ``self.attr`` (:meth:`assign`), and the
        answer setters of the :meth:`questions`; a lesson with value controls that do more
        returns ``{…its own…, **super().setters()}``."""
        values = (c for c in self.controls() if isinstance(c, ValueControl))
        stored = {c.name: self.assign(c.store) for c in values if c.store}
        questions = (q.setters() for q in self.questions())
        return {**stored, **{name: setter for s in questions for name, setter in s.items()}}

    def actions(self) -> Mapping[str, Action]:
        """``{name: action}`` for every declared button: what :meth:`press` does. By default
        each question's Check button, which runs its judge and commits the verdict
        (:meth:`judge_question`), and its New-numbers button (:meth:`Question.renew`); a
        lesson with buttons of its own returns
        ``{…its own…, **super().actions()}``."""
        checks = (q.actions(partial(self.judge_question, q)) for q in self.questions())
        return {name: action for a in checks for name, action in a.items()}

    def check_names(self) -> tuple[tuple[str, str], ...]:
        """``(name, label)`` of each exercise check, in order. By default the
        :meth:`questions`' checks; a lesson with checks of its own returns
        ``(…its own…, *super().check_names())``."""
        return tuple(q.check_name() for q in self.questions())

    # -- declarations ---------------------------------------------------------------------

    def target_spec(self) -> TargetSpec | None:
        """A draggable target, or None (the hand gizmo when ``hand`` is declared)."""
        return hand_spec(self.robot) if self.hand else None

    # -- inputs ---------------------------------------------------------------------------
    def set_joints(self, q: ArrayLike) -> None:
        """Set the arm (from the sliders); clamped to the joint limits."""
        self.q = self.checked_joints(q)
        self._record()

    def checked_joints(self, q: ArrayLike) -> Array:
        """Joint values from the browser, clamped to the limits (:meth:`Robot.clamp`); raises
        :class:`InputError` on a wrong shape or a value that is not finite."""
        try:
            return self.robot.clamp(q)
        except ValueError as exc:
            raise InputError(str(exc)) from exc

    def set_joint(self, index: int, value: float) -> None:
        """Set one joint (radians) from its slider."""
        if not isinstance(index, int) or not 0 <= index < self.robot.nq:
            raise InputError(f"joint index must be 0..{self.robot.nq - 1}, got {index!r}")
        v = as_float(self.robot.joint_names[index], value, -1e3, 1e3)
        q = self.q.copy()
        q[index] = v
        self.set_joints(q)

    def set_target(self, T_world_target: ArrayLike) -> None:
        """Move the target (from the gizmo): with ``hand``, the arm follows the dragged hand
        (through :meth:`set_joints`). Lessons with another kind of target override this."""
        if not self.hand:
            raise InputError(f"lesson {self.id!r} has no target")
        T = as_transform("target", T_world_target, 3.0 * hand_reach(self.robot))
        goal = T[:2, 3] if self.robot.planar else T[:3, 3]
        self.set_joints(follow_hand(self.robot, self.q, goal))
        self._hand_goal = (goal, self.q.copy())

    def assign(self, attribute: str, then: Action | None = None) -> Setter:
        """A setter (for :meth:`setters`) that stores the value in ``self.<attribute>``, then
        calls ``then`` if given: ``{"kp": self.assign("kp", then=self._restart)}``."""
        if not hasattr(self, attribute):
            raise AttributeError(f"{type(self).__name__} has no attribute {attribute!r}")

        def setter(value: Any) -> None:
            setattr(self, attribute, value)
            if then is not None:
                then()

        return setter

    @final
    def set_control(self, name: str, value: Any) -> None:
        """Change one declared control: validate ``value`` against its declaration
        (:func:`~lessons.framework.inputs.control_value`), then call its setter. Raises
        :class:`InputError` and changes nothing on an unknown name or a bad value."""
        checked = control_value(self.controls(), name, value)
        setter = self.setters().get(name)
        if setter is None:
            raise InputError(f"unknown control {name!r}")
        setter(checked)

    @final
    def press(self, name: str) -> None:
        """Press a declared button: call its action. Raises :class:`InputError` on a name that
        is not a button declared now.

        The Check button of a prediction whose round is already revealed runs nothing: its
        check fails with :attr:`Prediction.shown` (a right answer typed after the answer was
        shown proves nothing), whatever the lesson's own action would do."""
        buttons = {c.name: c for c in self.controls() if isinstance(c, Button)}
        button = buttons.get(name) if isinstance(name, str) else None
        action = self.actions().get(name) if button is not None else None
        if button is None or action is None:
            raise InputError(f"unknown button {name!r}")
        shown = [p for p in self.predictions() if p.name == button.check and p.revealed]
        if shown:
            self.pass_check(shown[0].name, False, shown[0].shown)
            return
        action()

    def reset(self) -> None:
        """Back to the home posture (the app's "reset" button)."""
        self.set_joints(self.robot.neutral())

    def animating(self) -> bool:
        """Whether the lesson wants :meth:`tick` calls (a controller is running)."""
        return False

    def tick(self, dt: float) -> bool:
        """Advance time by ``dt`` seconds; return whether anything changed."""
        return False

    # -- output ---------------------------------------------------------------------------
    def now(self) -> float:
        """Seconds since the lesson started, from its clock."""
        return self.clock() - self.t0

    def current_analysis(self) -> Analysis:
        """``analyze(robot.task_jacobian(q))`` at the current ``q``, computed once per ``q``
        (the σ/μ history and the standard panel of the next view share it)."""
        return self.robot.posture(self.q).analysis  # Robot.posture keeps it

    def _record(self) -> None:
        a = self.current_analysis()
        sigma = a.singular_values
        self.sigma_history.add(
            self.now(),
            {"σ_min": a.sigma_min, "σ_max": float(sigma[0]), "μ": a.manipulability},
        )

    def overlays(self) -> tuple[Overlay, ...]:
        """The lesson's own overlays."""
        return ()

    def readouts(self) -> tuple[Readout, ...]:
        """The lesson's own readouts."""
        return ()

    def plots(self) -> tuple[Plot, ...]:
        """The lesson's own plots."""
        return ()

    def arms(self) -> tuple[ArmView, ...]:
        """Arms to draw: the student's (and ghosts)."""
        return (ArmView("robot", self.q.copy()),)

    def target(self) -> Array | None:
        """``T_world_target`` (4, 4) when the lesson has a target. With ``hand``: the hand,
        or where the student left the gizmo while the arm has not moved since (a goal out
        of reach keeps the gizmo where it was dropped)."""
        if not self.hand:
            return None
        goal = self._hand_goal
        if goal is not None and np.array_equal(goal[1], self.q):
            return hand_pose(self.robot, goal[0])
        return hand_pose(self.robot, hand_point(self.robot, self.q))

    def panel(self) -> Panel:
        """The standard panel: the velocity ellipse(oid), readouts of det J, μ, κ, σ, rank and
        the σ/μ plot, shown before the lesson's own. Override to change or drop parts, e.g.
        ``replace(super().panel(), overlays=())`` for a lesson that draws its own ellipse."""
        ellipsoid, readouts = standard_panel(self.robot, self.q, self.current_analysis())
        plot = self.sigma_history.plot("sigma", "Singular values and μ", LIVE_T)
        panel = Panel(overlays=(ellipsoid,), readouts=readouts, plots=(plot,))
        return introduced(panel, self.introduced_quantities())

    def introduced_quantities(self) -> tuple[str, ...]:
        """What the standard panel shows now: :attr:`panel_shows` (override to show a
        quantity only once the student has predicted it)."""
        return self.panel_shows

    def current_messages(self) -> tuple[Message, ...]:
        """The messages to show now: by default those the lesson posted in ``self.messages``;
        override to compute them from the state."""
        return tuple(self.messages)

    @final
    def view(self, readouts: bool = True) -> View:
        """Everything to draw now: the panel, then the lesson's own.

        Args:
            readouts: False for a frame between two panel updates (the app sends readouts
                and plots at the few Hz a person reads): the lesson's own readouts and
                plots are not computed and the view has none; arms, overlays, target,
                messages and checks are as always.
        """
        panel = self.panel()
        robot, lengths = self.robot.name, self.robot.link_lengths
        return View(
            arms=tuple(
                a if a.robot else replace(a, robot=robot, link_lengths=lengths) for a in self.arms()
            ),
            overlays=(*panel.overlays, *self.overlays()),
            readouts=(*panel.readouts, *self.readouts()) if readouts else (),
            plots=(*panel.plots, *self.plots()) if readouts else (),
            messages=self.current_messages(),
            checks=self.checks(),
            target=self.target(),
        )
