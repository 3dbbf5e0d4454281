"""Replaying precomputed runs: **Play** advances the shown time, looping over the run, and a
time slider sets it in percent of the run (one place for every lesson that replays)."""

from __future__ import annotations

import abc
import time
from collections.abc import Callable, Mapping

import numpy as np

from jacobian_tutor.lessons.framework.controls import Slider, Toggle
from jacobian_tutor.lessons.framework.inputs import as_float
from jacobian_tutor.lessons.framework.legacy import LegacyLesson as Lesson
from jacobian_tutor.lessons.types import Setter


class ReplayLesson(Lesson):
    """A lesson that computes its runs ahead and shows them at the time ``t_show`` (s).

    ``playing`` (the **Play** toggle, ``play``) makes :meth:`tick` advance ``t_show``,
    looping over :meth:`duration`; the time slider sets ``t_show`` in percent of it. After
    each change of ``t_show`` the lesson's :meth:`show` poses what is drawn at that time.
    """

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        super().__init__(robot, clock)
        self.playing, self.t_show = False, 0.0

    @abc.abstractmethod
    def duration(self) -> float:
        """The length of the replayed run (s), > 0."""

    @abc.abstractmethod
    def show(self) -> None:
        """Pose the student's arm (and whatever follows it) at ``t_show``."""

    def time_percent(self) -> float:
        """``t_show`` in percent of :meth:`duration`, within [0, 100]."""
        return float(np.clip(100.0 * self.t_show / self.duration(), 0.0, 100.0))

    def replay_controls(self, slider: str, label: str, group: str = "run") -> tuple[Toggle, Slider]:
        """The **Play** toggle ``play`` and the time slider ``slider`` (0–100 %)."""
        return (
            Toggle("play", "Play", self.playing, group=group, store="playing"),
            Slider(slider, label, 0.0, 100.0, 1.0, self.time_percent(), "%", group=group),
        )

    def replay_setters(self, slider: str) -> Mapping[str, Setter]:
        """The time slider's setter (for :meth:`Lesson.setters`; Play is stored)."""
        return {slider: self._set_percent}

    def _set_percent(self, value: float) -> None:
        self.t_show = float(value) / 100.0 * self.duration()
        self.show()

    def animating(self) -> bool:
        """While Play is on."""
        return self.playing

    def tick(self, dt: float) -> bool:
        """Advance the shown time by ``dt`` (looping at the end of the run)."""
        dt = as_float("dt", dt, 0.0, 10.0)
        if not self.playing:
            return False
        self.t_show = (self.t_show + dt) % self.duration()
        self.show()
        return True
