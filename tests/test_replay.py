"""Replaying precomputed runs (lessons.framework.declare.Replay): Play loops the shown time
over the run, the time slider sets it in percent, and the lesson re-poses each time."""

from __future__ import annotations

import math
from typing import Any

import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.declare import Replay
from jacobian_tutor.lessons.framework.view import Slider, Toggle


class _Replay(Lesson):
    """A toy replay of a 2 s run that counts its re-posings."""

    id = "toy-replay"
    run = Replay(
        "time in the run", duration=lambda self: self.length, then=lambda self: self.show()
    )

    def setup(self) -> None:
        self.length, self.shown = 2.0, 0

    def show(self) -> None:
        self.shown += 1

    def animating(self) -> bool:
        return bool(self.run.playing)

    def step(self, dt: float) -> bool:
        return self.run.advance(dt)

    def draw(self) -> tuple[Any, ...]:
        return ()


def test_play_advances_the_shown_time_and_loops() -> None:
    """Paused, a tick changes nothing; playing, it advances the shown time modulo the run."""
    lesson = _Replay()
    assert not lesson.animating() and not lesson.tick(0.5) and lesson.run.t == 0.0
    lesson.set_control("play", True)
    assert lesson.animating() and lesson.tick(1.5) and math.isclose(lesson.run.t, 1.5)
    assert lesson.tick(1.0) and math.isclose(lesson.run.t, 0.5) and lesson.shown == 2


def test_the_time_slider_sets_the_shown_time_in_percent() -> None:
    """50 % of a 2 s run is t = 1 s; the slider then shows 50, and the lesson re-posed."""
    lesson = _Replay()
    lesson.set_control("time", 50.0)
    assert math.isclose(lesson.run.t, 1.0) and lesson.shown == 1
    toggle, slider = lesson.controls()
    assert isinstance(toggle, Toggle) and isinstance(slider, Slider) and slider.value == 50.0


def test_the_slider_stays_within_its_range_when_the_run_gets_shorter() -> None:
    """A run shortened below the shown time shows 100 %, never more than the slider's max."""
    lesson = _Replay()
    lesson.set_control("time", 100.0)
    lesson.length = 1.0
    assert lesson.run.percent() == 100.0


def test_two_lessons_keep_their_own_replay() -> None:
    """The component's state is each lesson's own."""
    a, b = _Replay(), _Replay()
    a.set_control("time", 50.0)
    assert (a.run.t, b.run.t) == (1.0, 0.0)


@pytest.mark.parametrize("dt", [-1.0, math.nan, "1"])
def test_a_bad_tick_is_refused(dt: object) -> None:
    """A negative, non-finite or non-number dt raises InputError and changes nothing."""
    lesson = _Replay()
    lesson.set_control("play", True)
    with pytest.raises(InputError):
        lesson.tick(dt)  # type: ignore[arg-type]
    assert lesson.run.t == 0.0
