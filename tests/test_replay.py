"""Replaying precomputed runs (lessons.framework.replay.ReplayLesson): Play loops the shown
time over the run, the time slider sets it in percent, and the lesson re-poses each time."""

from __future__ import annotations

import math
from collections.abc import Mapping

import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.controls import Control, Slider, Toggle
from jacobian_tutor.lessons.framework.replay import ReplayLesson
from jacobian_tutor.lessons.types import Action, Setter


class _Replay(ReplayLesson):
    """A toy replay of a 2 s run that counts its re-posings."""

    def __init__(self) -> None:
        super().__init__()
        self.length, self.shown = 2.0, 0

    def duration(self) -> float:
        return self.length

    def show(self) -> None:
        self.shown += 1

    def controls(self) -> tuple[Control, ...]:
        return self.replay_controls("time", "time in the run")

    def setters(self) -> Mapping[str, Setter]:
        return {**self.replay_setters("time"), **super().setters()}  # Play is stored

    def actions(self) -> Mapping[str, Action]:
        return {}

    def check_names(self) -> tuple[tuple[str, str], ...]:
        return ()


def test_play_advances_the_shown_time_and_loops() -> None:
    """Paused, a tick changes nothing; playing, it advances t_show modulo the run."""
    lesson = _Replay()
    assert not lesson.animating() and not lesson.tick(0.5) and lesson.t_show == 0.0
    lesson.set_control("play", True)
    assert lesson.animating() and lesson.tick(1.5) and math.isclose(lesson.t_show, 1.5)
    assert lesson.tick(1.0) and math.isclose(lesson.t_show, 0.5) and lesson.shown == 2


def test_the_time_slider_sets_the_shown_time_in_percent() -> None:
    """50 % of a 2 s run is t = 1 s; the slider then shows 50, and the lesson re-posed."""
    lesson = _Replay()
    lesson.set_control("time", 50.0)
    assert math.isclose(lesson.t_show, 1.0) and lesson.shown == 1
    toggle, slider = lesson.controls()
    assert isinstance(toggle, Toggle) and isinstance(slider, Slider) and slider.value == 50.0


def test_the_slider_stays_within_its_range_when_the_run_gets_shorter() -> None:
    """A run shortened below the shown time shows 100 %, never more than the slider's max."""
    lesson = _Replay()
    lesson.set_control("time", 100.0)
    lesson.length = 1.0
    assert lesson.time_percent() == 100.0


@pytest.mark.parametrize("dt", [-1.0, math.nan, "1"])
def test_a_bad_tick_is_refused(dt: object) -> None:
    """A negative, non-finite or non-number dt raises InputError and changes nothing."""
    lesson = _Replay()
    lesson.set_control("play", True)
    with pytest.raises(InputError):
        lesson.tick(dt)  # type: ignore[arg-type]
    assert lesson.t_show == 0.0
