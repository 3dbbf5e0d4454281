"""The guided path: the lessons in a recommended order, each one's prerequisites before it, a
"Next lesson" step at the end of each, and a standard panel that shows only the quantities
the path has introduced by then."""

from __future__ import annotations

import re

import pytest
from lesson_checks import make

from jacobian_tutor.lessons.catalog import Registry, lesson_class, lesson_ids
from jacobian_tutor.lessons.framework.controls import LessonLink
from jacobian_tutor.lessons.framework.panel import PANEL_QUANTITIES
from jacobian_tutor.lessons.robots import SPATIAL

# Where each standard-panel quantity is introduced, and words of its definition there.
INTRODUCED = {
    "ellipse": ("singularity-lock", "sends the circle of joint rates"),
    "sigma": ("singularity-lock", "singular values"),
    "kappa": ("singularity-lock", "κ = σmax/σmin"),
    "det": ("singularity-lock", "det J"),
    "rank": ("singularity-lock", "rank"),
    "mu": ("manipulability", "μ = √det(JJᵀ)"),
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


SVD_LESSON = "manipulability"  # J = UΣVᵀ taken apart: σ, u, v, μ, κ
SCREW_LESSON = "screw-axes"  # the columns of J as screw axes, space and body Jacobians
SVD_WORDS = re.compile(r"σ|κ|singular value")


def _needs(lesson_id: str) -> set[str]:
    """Every lesson ``lesson_id`` builds on, directly or through its prerequisites."""
    registry, seen, todo = Registry(), set(), [lesson_id]
    while todo:
        for entry in registry.path(todo.pop()).prerequisites:
            if entry.id not in seen:
                seen.add(entry.id)
                todo.append(entry.id)
    return seen


def test_svd_lesson_comes_before_every_lesson_relying_on_sigma() -> None:
    """The lesson that takes the SVD apart comes before every lesson whose text or standard
    panel uses σ, κ or μ, and each of those builds on it; the one exception is
    singularity-lock, whose one paragraph introduces σ and κ (and points to the SVD lesson)."""
    ids = lesson_ids()
    svd = ids.index(SVD_LESSON)
    assert "UΣVᵀ" in lesson_class(SVD_LESSON).text
    assert SVD_LESSON in lesson_class("singularity-lock").text  # "the lesson on manipulability"
    relying = [
        lesson_id
        for lesson_id in ids
        if lesson_id not in (SVD_LESSON, "singularity-lock")
        and (
            SVD_WORDS.search(lesson_class(lesson_id).text)
            or {"sigma", "kappa", "mu"} & set(lesson_class(lesson_id).panel_shows)
        )
    ]
    assert "velocity-control" in relying and "nullspace" in relying  # the rule bites
    for lesson_id in relying:
        assert ids.index(lesson_id) > svd, lesson_id
        assert SVD_LESSON in _needs(lesson_id), lesson_id


def test_screw_axes_come_before_every_spatial_arm_lesson() -> None:
    """Screw axes and the space/body Jacobians come before every lesson that offers a
    spatial arm (the Panda, the UR5), except the lessons screw-axes itself builds on (the SVD
    lesson: its spatial arms are an option, and screw-axes reads σ and v_min from it); a
    lesson whose default arm is spatial builds on screw-axes."""
    ids = lesson_ids()
    screw = ids.index(SCREW_LESSON)
    exempt = _needs(SCREW_LESSON)
    assert exempt == {SVD_LESSON, "singularity-lock", "jacobian-2dof"}
    for lesson_id in ids:
        offered = lesson_class(lesson_id).robots
        if lesson_id == SCREW_LESSON or not set(offered) & set(SPATIAL):
            continue
        if lesson_id not in exempt:
            assert ids.index(lesson_id) > screw, lesson_id
        if offered[0] in SPATIAL:
            assert SCREW_LESSON in _needs(lesson_id), lesson_id


def test_prerequisites_are_named_in_the_note() -> None:
    """The page's note names each prerequisite by title and id."""
    registry = Registry()
    step = registry.path("velocity-control")
    assert "lesson 5 of" in step.note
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
    """From manipulability on, every quantity is introduced: the full panel (velocity-control,
    once before μ was defined, shows it too)."""
    for lesson_id in ("task-space-control", "velocity-control"):
        names = {r.name for r in make(lesson_id).view().readouts}
        assert {"mu", "kappa", "sigma", "rank"} <= names, lesson_id
    assert set(lesson_class("screw-axes").panel_shows) == set(PANEL_QUANTITIES)


def test_unknown_panel_quantity_is_refused() -> None:
    """A typo in panel_shows is an error, not a silently empty panel."""
    from jacobian_tutor.lessons.framework.panel import Panel, introduced

    with pytest.raises(ValueError, match="unknown panel quantities"):
        introduced(Panel(), ("kapa",))
