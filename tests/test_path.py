"""The guided path: the lessons in a recommended order, each one's prerequisites before it, a
"Next lesson" step at the end of each, and a standard panel that shows only the quantities
the path has introduced by then."""

from __future__ import annotations

import pytest
from lesson_checks import make

from jacobian_tutor.lessons.catalog import Registry, lesson_class, lesson_ids
from jacobian_tutor.lessons.framework.controls import LessonLink
from jacobian_tutor.lessons.framework.panel import PANEL_QUANTITIES

# Where each standard-panel quantity is introduced, and words of its definition there.
INTRODUCED = {
    "ellipse": ("singularity-lock", "sends the circle of joint rates"),
    "sigma": ("singularity-lock", "singular values"),
    "kappa": ("singularity-lock", "κ = σmax/σmin"),
    "det": ("singularity-lock", "det J"),
    "rank": ("singularity-lock", "rank"),
    "mu": ("nullspace", "μ = √det(JJᵀ)"),
}
READOUT = {"det": "det", "mu": "mu", "kappa": "kappa", "sigma": "sigma", "rank": "rank"}


def test_every_lesson_is_on_the_path_once_after_its_prerequisites() -> None:
    """The catalog order is the path; every declared prerequisite is a lesson that comes
    before; the first lesson needs nothing."""
    registry = Registry()
    ids = registry.ids()
    assert ids == lesson_ids() and len(set(ids)) == len(ids)
    for k, lesson_id in enumerate(ids):
        step = registry.path(lesson_id)
        assert (step.step, step.total) == (k + 1, len(ids))
        for entry in step.prerequisites:
            assert ids.index(entry.id) < k, (lesson_id, entry.id)
        declared = lesson_class(lesson_id).prerequisites
        if declared is not None:
            assert [e.id for e in step.prerequisites] == list(declared)
    assert registry.path(ids[0]).prerequisites == ()
    assert "Start here" in registry.path(ids[0]).note


def test_next_lesson_step_leads_along_the_path() -> None:
    """Each lesson but the last has one LessonLink to the lesson after it; following them
    from the first visits every lesson once."""
    registry = Registry()
    here, seen = registry.ids()[0], []
    while True:
        seen.append(here)
        links = registry.path(here).controls()
        if not links:
            break
        (link,) = links
        assert isinstance(link, LessonLink) and link.label.startswith("Next lesson: ")
        assert registry.get(link.lesson).title in link.label
        here = link.lesson
    assert seen == registry.ids()


def test_prerequisites_are_named_in_the_note() -> None:
    """The page's note names each prerequisite by title and id."""
    registry = Registry()
    step = registry.path("velocity-control")
    assert "lesson 3 of" in step.note
    for entry in step.prerequisites:
        assert entry.title in step.note and f"`{entry.id}`" in step.note


def test_unknown_lesson_has_no_path() -> None:
    """path() of an id not offered is a named error."""
    from jacobian_tutor.lessons.errors import InputError

    with pytest.raises(InputError):
        Registry().path("no-such-lesson")


@pytest.mark.parametrize("quantity", sorted(INTRODUCED))
def test_each_panel_quantity_appears_only_once_introduced(quantity: str) -> None:
    """No lesson before the one that defines a quantity shows it in its standard panel; the
    defining lesson's text defines it; every lesson from there on may."""
    where, words = INTRODUCED[quantity]
    assert words in lesson_class(where).text
    ids = lesson_ids()
    for lesson_id in ids[: ids.index(where)]:
        for robot in lesson_class(lesson_id).robots:
            view = make(lesson_id, robot).view()
            names = {r.name for r in view.readouts} | {o.name for o in view.overlays}
            plots = {s.label for p in view.plots if p.name == "sigma" for s in p.series}
            if quantity == "ellipse":
                assert "ellipsoid" not in names, lesson_id
            elif quantity == "sigma":
                assert "sigma" not in names and not plots, lesson_id
            elif quantity == "mu":
                assert "mu" not in names and "μ" not in plots, lesson_id
            else:
                assert READOUT[quantity] not in names, (lesson_id, quantity)


def test_the_first_lesson_shows_no_svd_quantity() -> None:
    """jacobian-2dof: no σ, κ, μ, det J or rank before the SVD is introduced."""
    names = {r.name for r in make("jacobian-2dof").view().readouts}
    assert not names & set(READOUT.values())


def test_det_joins_the_panel_once_predicted() -> None:
    """singularity-lock shows σ, κ and rank at once, det J only after the det prediction,
    once: the lesson's readout with its formula (the standard panel's det J left out)."""
    from jacobian_tutor.lessons.framework import HIDDEN

    lesson = make("singularity-lock")
    readouts = {r.name: r for r in lesson.view().readouts}
    assert {"sigma", "kappa", "rank"} <= set(readouts) and not {"det", "mu"} & set(readouts)
    assert "det_formula" not in readouts or readouts["det_formula"].text == HIDDEN
    lesson.set_control("det_zero_answer", "0, 180")
    lesson.press("check_det_zero")
    readouts = {r.name: r for r in lesson.view().readouts}
    assert "det" not in readouts and readouts["det_formula"].text != HIDDEN
    assert readouts["det_formula"].label.startswith("det J = ")


def test_later_lessons_show_the_whole_panel() -> None:
    """From manipulability on, every quantity is introduced: the full panel."""
    view = make("task-space-control").view()
    names = {r.name for r in view.readouts}
    assert {"mu", "kappa", "sigma", "rank"} <= names
    assert set(lesson_class("screw-axes").panel_shows) == set(PANEL_QUANTITIES)


def test_unknown_panel_quantity_is_refused() -> None:
    """A typo in panel_shows is an error, not a silently empty panel."""
    from jacobian_tutor.lessons.framework.panel import Panel, introduced

    with pytest.raises(ValueError, match="unknown panel quantities"):
        introduced(Panel(), ("kapa",))
