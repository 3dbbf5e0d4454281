"""Link lengths the student sets: the ``l1``, ``l2``, … sliders of a planar arm, and the
rebuild of ``lesson.robot`` they cause (one place for every lesson that offers them)."""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.controls import Slider
from jacobian_tutor.lessons.framework.declare import LENGTH_RANGE, LENGTH_STEP  # noqa: E402
from jacobian_tutor.lessons.framework.legacy import LegacyLesson as Lesson
from jacobian_tutor.lessons.robots import planar_arm
from jacobian_tutor.lessons.types import Setter


class LinkLengthsLesson(Lesson):
    """A lesson on a planar arm whose link lengths are controls (``l1``, ``l2``, …).

    :meth:`set_link_length` *replaces* ``lesson.robot`` with ``planar_arm(lengths, name)``
    (same name, new lengths; its model is cached per lengths): the view's ``ArmView``
    carries the new geometry and the app redraws the arm from it.
    """

    @property
    def l1(self) -> float:
        """Length of link 1 (m)."""
        return float(self.robot.link_lengths[0])

    @property
    def l2(self) -> float:
        """Length of link 2 (m)."""
        return float(self.robot.link_lengths[1])

    def length_sliders(self, group: str = "Arm") -> tuple[Slider, ...]:
        """One slider per link, ``l1``, ``l2``, …, in ``LENGTH_RANGE`` metres."""
        lo, hi = LENGTH_RANGE
        return tuple(
            Slider(
                f"l{i}", f"Link {i} length l{i}", lo, hi, LENGTH_STEP, float(x), "m", group=group
            )
            for i, x in enumerate(self.robot.link_lengths, start=1)
        )

    def length_setters(self) -> Mapping[str, Setter]:
        """The setters of :meth:`length_sliders` (for :meth:`Lesson.setters`): each calls
        :meth:`set_link_length`."""
        names = (f"l{i}" for i in range(1, len(self.robot.link_lengths) + 1))
        return {name: partial(self.set_link_length, name) for name in names}

    def lengths_changed(self) -> None:
        """Called after the arm was rebuilt with new link lengths: forget what the old arm
        left (override; the default does nothing)."""

    def set_link_length(self, name: str, value: float) -> None:
        """Rebuild the arm with link ``name`` (``"l1"``, …) at ``value`` m, already validated
        against its slider; samples the σ/μ history at the new arm, then calls
        :meth:`lengths_changed`."""
        lengths = list(self.robot.link_lengths)
        index = int(name[1:]) - 1 if name[:1] == "l" and name[1:].isdigit() else -1
        if not 0 <= index < len(lengths):
            raise InputError(f"unknown link length {name!r}")
        lengths[index] = float(value)
        self.robot = planar_arm(lengths, self.robot.name)
        self._record()
        self.lengths_changed()
