"""Predict, then verify: the checkers of typed predictions and every lesson's prediction
exercise — right answers, equivalent spellings, the usual mistakes diagnosed, the
boundaries — and that what is predicted stays hidden until the prediction is committed."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from lesson_checks import choose_option, make

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import (
    Mistake,
    check_direction,
    check_null_vector,
    check_numbers,
    read_numbers,
)
from jacobian_tutor.lessons.framework import HIDDEN


def find(items: tuple[Any, ...], name: str) -> Any:
    return next(x for x in items if x.name == name)


def check(lesson: Any, name: str) -> Any:
    return find(lesson.view().checks, name)


def commit(lesson: Any, field: str, text: str, button: str) -> Any:
    """Type ``text`` into ``field``, press ``button``; the check it names."""
    lesson.set_control(field, text)
    lesson.press(button)
    return lesson


def vec(v: Any) -> str:
    return ", ".join(f"{float(x):.6f}" for x in v)


# -- the checkers ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "n", "expected"),
    [("0.5, -sqrt(3)/2", 2, [0.5, -math.sqrt(3) / 2]), ("[1 2 3]", 3, [1, 2, 3]),
     ("(1; pi)", 2, [1, math.pi]), ("−0.25,  1e-3", 2, [-0.25, 1e-3]), ("2*0.5", 1, [1.0])],
)  # fmt: skip
def test_read_numbers_reads_equivalent_spellings(text: str, n: int, expected: list) -> None:
    """Numbers, expressions without variables, brackets, commas, semicolons or spaces."""
    assert np.allclose(read_numbers(text, n), expected)


@pytest.mark.parametrize(
    "text", ["", "1, , 2", "1, 2, 3", "x, 1", "__import__('os'), 1", "1/0, 1", "9" * 600, "a b"]
)
def test_read_numbers_refuses_with_a_reason(text: str) -> None:
    """Wrong count, names, code, division by zero, too long: a named error, nothing run."""
    with pytest.raises(InputError):
        read_numbers(text, 2)


def test_check_numbers_tolerance_is_per_component() -> None:
    """A small component is not swamped by a large one's relative tolerance."""
    assert check_numbers("0.1, 5", (0.1, 5.0), atol=0.002, rtol=0.02).correct
    assert not check_numbers("0, 5", (0.1, 5.0), atol=0.002, rtol=0.02).correct
    assert check_numbers("0.1, 5.09", (0.1, 5.0), atol=0.002, rtol=0.02).correct  # boundary
    assert not check_numbers("0.1, 5.11", (0.1, 5.0), atol=0.002, rtol=0.02).correct


def test_a_mistake_that_gives_the_right_value_is_never_reported() -> None:
    """If the mistake's value equals the answer (a symmetric case) the answer is right."""
    m = Mistake((1.0, 2.0), "never")
    assert check_numbers("1, 2", (1.0, 2.0), atol=1e-3, mistakes=(m,)).correct
    v = check_numbers("2, 1", (1.0, 2.0), atol=1e-3, mistakes=(m, Mistake((2, 1), "swap")))
    assert v.status == "wrong" and v.message == "swap"


@given(
    st.floats(-10, 10).filter(lambda x: abs(x) > 1e-3),
    st.floats(0, 2 * math.pi),
)
def test_any_multiple_of_the_direction_counts(scale: float, angle: float) -> None:
    """check_direction accepts every nonzero multiple of the right direction, either sign."""
    u = np.array([math.cos(angle), math.sin(angle)])
    assert check_direction(vec(scale * u), u, tol_deg=1.0).correct


def test_direction_boundaries() -> None:
    """The zero vector commits nothing; 4° off passes a 5° tolerance, 6° does not."""
    assert check_direction("0, 0", (1, 0), tol_deg=5).status == "invalid"
    a, b = math.radians(4), math.radians(6)
    assert check_direction(f"{math.cos(a)}, {math.sin(a)}", (1, 0), tol_deg=5).correct
    assert not check_direction(f"{math.cos(b)}, {math.sin(b)}", (1, 0), tol_deg=5).correct


@given(st.lists(st.integers(-3, 3), min_size=6, max_size=6), st.floats(0.1, 10))
def test_r1_cross_r2_is_always_a_null_vector(entries: list[int], scale: float) -> None:
    """For a rank-2 J (2×3), any nonzero multiple of r1 × r2 passes check_null_vector."""
    J = np.array(entries, dtype=float).reshape(2, 3)
    n = np.cross(J[0], J[1])
    if np.linalg.norm(n) < 1e-9:
        return  # rank < 2: r1 × r2 = 0
    assert check_null_vector(vec(scale * n), J).correct


def test_a_wrong_null_vector_is_told_j_times_it() -> None:
    """'J·(your answer) = …' for a wrong answer; J·0 commits nothing."""
    J = [[1, 0, 1], [0, 1, 1]]
    v = check_null_vector("1, 1, 1", J)
    assert v.status == "wrong" and "J·(1, 1, 1) = (2, 2)" in v.message
    assert check_null_vector("0, 0, 0", J).status == "invalid"


# -- jacobian-2dof: ẋ, ẏ from J and θ̇ -------------------------------------------------


def case_velocity(lesson: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    theta, rates = lesson.predict_case()
    J = planar2.jacobian(np.radians(theta), lesson.l1, lesson.l2)
    return J, rates, J @ np.radians(rates)


def test_velocity_prediction_right_and_revealed() -> None:
    """The right (ẋ, ẏ) passes; the readouts are hidden before and the arm goes to the case."""
    lesson = make("jacobian-2dof")
    assert find(lesson.view().readouts, "v_pred").text == HIDDEN
    _, rates, v = case_velocity(lesson)
    commit(lesson, "predict_v_answer", f"({v[0]:.4f}; {v[1]:.4f})", "check_predict_v")
    assert check(lesson, "predict_v").passed
    assert find(lesson.view().readouts, "v_pred").text != HIDDEN
    assert np.allclose(lesson.qdot, np.radians(rates))
    assert np.allclose(lesson.q, np.radians(lesson.predict_case()[0]))


@pytest.mark.parametrize(
    ("slip", "words"),
    [("degrees", "57.3"), ("transpose", "Jᵀ"), ("swapped rates", "column 2"),
     ("sign", "signs are flipped"), ("swapped xy", "swapped")],
)  # fmt: skip
def test_velocity_prediction_diagnoses(slip: str, words: str) -> None:
    """Each usual slip (deg/s, Jᵀ, rates paired wrong, signs, ẋ ↔ ẏ) gets its own diagnosis."""
    lesson = make("jacobian-2dof")
    while True:  # a round where the slips give distinct answers
        J, rates, v = case_velocity(lesson)
        w = np.radians(rates)
        wrong = {"degrees": J @ rates, "transpose": J.T @ w, "swapped rates": J @ w[::-1],
                 "sign": -v, "swapped xy": v[::-1]}  # fmt: skip
        values = list(wrong.values())
        if all(np.max(np.abs(a - b)) > 0.05 for i, a in enumerate(values) for b in values[:i]):
            if all(np.max(np.abs(a - v)) > 0.05 for a in values):
                break
        lesson.press("new_predict_v")
    commit(lesson, "predict_v_answer", vec(wrong[slip]), "check_predict_v")
    c = check(lesson, "predict_v")
    assert not c.passed and words in c.feedback, c.feedback


def test_velocity_prediction_counts_once_per_round() -> None:
    """After a wrong commit the answer is shown; typing it then passes nothing until new
    numbers; an unreadable answer reveals nothing."""
    lesson = make("jacobian-2dof")
    commit(lesson, "predict_v_answer", "1, x", "check_predict_v")
    assert "Could not read" in check(lesson, "predict_v").feedback
    assert not lesson.prediction.revealed
    commit(lesson, "predict_v_answer", "9, 9", "check_predict_v")
    assert lesson.prediction.revealed and not check(lesson, "predict_v").passed
    _, _, v = case_velocity(lesson)
    commit(lesson, "predict_v_answer", vec(v), "check_predict_v")
    assert not check(lesson, "predict_v").passed
    lesson.press("new_predict_v")
    assert not lesson.prediction.revealed and lesson.prediction.answer == ""
    _, _, v = case_velocity(lesson)
    commit(lesson, "predict_v_answer", vec(v), "check_predict_v")
    assert check(lesson, "predict_v").passed


# -- singularity-lock: det J, θ̇ = J⁻¹v, the lost direction ------------------------------


def test_det_prediction_hides_the_map_until_committed() -> None:
    """No heat map and no formula before the answer; a wrong ±90° is diagnosed."""
    lesson = make("singularity-lock")
    view = lesson.view()
    assert "det_map" not in {o.name for o in view.overlays}
    assert "det_formula" not in {r.name for r in view.readouts}  # hides=
    assert "sin θ2" not in lesson.text.split("**The map**")[0]  # the formula is not given
    commit(lesson, "det_zero_answer", "±90°", "check_det_zero")
    c = check(lesson, "det_zero")
    assert not c.passed and "largest" in c.feedback
    assert "det_map" in {o.name for o in lesson.view().overlays}


def _det_answer(kind: str, question: tuple) -> str:
    """An answer of ``kind`` to a drawn det J = k·l1·l2 question (θ2 in degrees or rad)."""
    _, right, usual, _ = question
    if kind == "right":
        return ", ".join(f"{math.degrees(a):.4g}" for a in right)
    if kind == "rad":
        return ", ".join(f"{a:.6f}" for a in right)
    if kind == "usual":
        return ", ".join(f"{math.degrees(a):.4g}" for a in usual)
    return f"{math.degrees(right[0]):.4g}"  # one of the two


@pytest.mark.parametrize(
    ("round_", "answer", "ok", "words"),
    [(1, "90, -90", True, ""), (1, "pi/2, -pi/2", True, ""), (1, "0, 180", False, "largest"),
     (2, "right", True, ""), (2, "rad", True, ""), (2, "usual", False, "you need sin θ2 = "),
     (2, "one", False, "2 solutions"), (3, "right", True, ""), (3, "usual", False, "cos θ2 = "),
     (4, "right", True, "")],
)  # fmt: skip
@pytest.mark.parametrize("student", ["", "token-a", "token-b"])
def test_det_question_rounds(round_: int, answer: str, ok: bool, words: str, student: str):
    """Round 1 asks where |det J| is largest; from round 2 on, where det J = k·l1·l2 for a k
    drawn per student (±1/2, ±√3/2; the usual wrong answer solves cos θ2 = k)."""
    lesson = make("singularity-lock")
    if student:
        lesson.set_student(student)
    for _ in range(round_):
        lesson.press("new_det_zero")
    question = lesson.det_case()
    text = answer if round_ < 2 else _det_answer(answer, question)
    commit(lesson, "det_zero_answer", text, "check_det_zero")
    c = check(lesson, "det_zero")
    assert c.passed is ok and words in c.feedback, (text, c.feedback)


def sing_rounds(student: str, rounds: int = 5) -> list[tuple]:
    """The numbers of ``student``'s first rounds of singularity-lock's three questions."""
    out = []
    for new, what in (("new_det_zero", "det_case"), ("new_rates", "rate_case"),
                      ("new_lost", "lost_theta1")):  # fmt: skip
        lesson = make("singularity-lock")
        lesson.set_student(student)
        for _ in range(rounds):
            out.append(getattr(lesson, what)())
            lesson.press(new)
    return out


def test_singularity_lock_rounds_are_seeded_per_student() -> None:
    """Issue 19: the θ̇ = J⁻¹v poses, the lost-direction θ1 and the later det J questions
    cycled fixed cases by round number, the same for every student. Now a student's rounds
    repeat for that student and differ between students; consecutive rounds differ."""
    a = sing_rounds("token-a")
    assert a == sing_rounds("token-a")
    assert all(sing_rounds(f"token-{k}") != a for k in "bcd")
    for student in ("", "token-a", "token-b"):
        rounds = sing_rounds(student, 8)
        for part in (rounds[:8], rounds[8:16], rounds[16:]):
            assert all(x != y for x, y in zip(part, part[1:], strict=False)), part


def rate_expected(lesson: Any) -> np.ndarray:
    q = np.radians(lesson.rate_case())
    return np.linalg.solve(planar2.jacobian(q, lesson.l1, lesson.l2), [0.1, 0.0])


@pytest.mark.parametrize("round_", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("student", ["", "token-a"])
def test_rates_prediction_right_grows_as_det_shrinks(round_: int, student: str) -> None:
    """θ̇ = J⁻¹v passes each round (|θ2| in 60–90°, 20–40°, 10–15°, 4–6°, then again) and
    the arm goes there."""
    lesson = make("singularity-lock")
    if student:
        lesson.set_student(student)
    for _ in range(round_):
        lesson.press("new_rates")
    low, high = ((60, 90), (20, 40), (10, 15), (4, 6))[round_ % 4]
    assert lesson.rate_case()[0] == 0.0 and low <= abs(lesson.rate_case()[1]) <= high
    qdot = rate_expected(lesson)
    commit(lesson, "rates_answer", vec(qdot), "check_rates")
    c = check(lesson, "rates")
    assert c.passed and "1/sin θ2" in c.feedback
    assert np.allclose(lesson.q, np.radians(lesson.rate_case()))
    assert f"‖θ̇‖ = {np.linalg.norm(qdot):.3g}" in c.feedback


@pytest.mark.parametrize(("direction", "speed"), [("straight out (radial)", 0.2), ("+y", 0.35)])
def test_a_rates_round_leaves_the_drive_settings_alone(direction: str, speed: float) -> None:
    """Issue 23: committing the J⁻¹v round silently set the Drive to +x at 0.1 m/s (from
    radial at 0.2). Now the student's direction and speed stay, the controls and the
    commanded-v readout show them, and the verdict says how to drive the round's v."""
    lesson = make("singularity-lock")
    lesson.set_control("direction", direction)
    lesson.set_control("speed", speed)
    commit(lesson, "rates_answer", vec(rate_expected(lesson)), "check_rates")
    values = {c.name: getattr(c, "value", None) for c in lesson.controls()}
    assert (values["direction"], values["speed"]) == (direction, speed)
    assert (lesson.direction, lesson.speed) == (direction, speed)
    c = check(lesson, "rates")
    assert f"Drive keeps your settings ({direction}, {speed:g} m/s)" in c.feedback
    assert "choose +x at 0.1 m/s" in c.feedback
    v = lesson.command(lesson.q)
    assert find(lesson.view().readouts, "command").value == speed
    assert np.linalg.norm(v) == pytest.approx(speed)


def test_rates_grow_like_one_over_sin() -> None:
    """The fact behind the rounds: ‖J⁻¹v‖ sin θ2 stays within a factor 2 while ‖J⁻¹v‖
    grows more than 10× from θ2 = 90° to 5°."""
    lesson = make("singularity-lock")
    norms = []
    for t2 in (90.0, 30.0, 10.0, 5.0):
        J = planar2.jacobian(np.radians([0.0, t2]), 1.0, 0.8)
        norms.append(float(np.linalg.norm(np.linalg.solve(J, [0.1, 0.0]))))
        assert 0.5 < norms[-1] * math.sin(math.radians(t2)) / norms[0] < 2.0
    assert norms[-1] > 10 * norms[0]
    assert lesson.rate_case()[0] == 0.0 and abs(lesson.rate_case()[1]) >= 60.0


@pytest.mark.parametrize(
    ("slip", "words"),
    [("Jv", "J·v"), ("adj", "divide by det J"), ("transpose", "Jᵀ/det J"), ("deg", "deg/s")],
)
def test_rates_prediction_diagnoses(slip: str, words: str) -> None:
    """J·v, forgetting 1/det J, Jᵀ/det J and deg/s are each named."""
    lesson = make("singularity-lock")
    lesson.press("new_rates")  # |θ2| in 20–40°: the slips differ from the answer
    q = np.radians(lesson.rate_case())
    J = planar2.jacobian(q, lesson.l1, lesson.l2)
    det = float(np.linalg.det(J))
    adj = np.array([[J[1, 1], -J[0, 1]], [-J[1, 0], J[0, 0]]])
    v = np.array([0.1, 0.0])
    wrong = {"Jv": J @ v, "adj": adj @ v, "transpose": J.T @ v / det,
             "deg": np.degrees(rate_expected(lesson))}  # fmt: skip
    commit(lesson, "rates_answer", vec(wrong[slip]), "check_rates")
    c = check(lesson, "rates")
    assert not c.passed and words in c.feedback, c.feedback


def test_lost_direction_prediction() -> None:
    """Along the arm (either sign, any length) passes stretched and folded; tangential is
    diagnosed as the direction still possible; the arrows appear only on commit."""
    lesson = make("singularity-lock")
    lesson.press("new_lost")  # θ1 drawn in −45…45°
    t1 = math.radians(lesson.lost_theta1())
    radial, tangential = (math.cos(t1), math.sin(t1)), (-math.sin(t1), math.cos(t1))
    assert "lost_direction" not in {o.name for o in lesson.view().overlays}
    lesson.set_control("lost_stretched", f"{radial[0]:.3f}, {radial[1]:.3f}")
    lesson.set_control("lost_folded", f"{-2 * radial[0]:.3f}, {-2 * radial[1]:.3f}")
    lesson.press("check_lost")
    assert check(lesson, "lost").passed
    lost = find(lesson.view().overlays, "lost_direction").vector[:2]
    assert abs(float(lost @ radial)) / np.linalg.norm(lost) == pytest.approx(1.0, abs=1e-9)
    lesson = make("singularity-lock")
    lesson.set_control("lost_stretched", "1, 0")
    lesson.set_control("lost_folded", f"{tangential[1]}, {-tangential[0]}")  # θ1 = 0: (0, 1)
    lesson.set_control("lost_folded", "0, 1")
    lesson.press("check_lost")
    c = check(lesson, "lost")
    assert not c.passed and "still possible" in c.feedback


def test_lost_direction_needs_both_answers_readable() -> None:
    """An empty folded answer commits nothing and says which one is unreadable."""
    lesson = make("singularity-lock")
    lesson.set_control("lost_stretched", "1, 0")
    lesson.press("check_lost")
    c = check(lesson, "lost")
    assert not c.passed and c.feedback.startswith("Folded") and not lesson.lost.revealed


def test_the_folded_arm_loses_the_radial_direction_too() -> None:
    """The fact: at θ2 = 180° (any θ1, l1 ≠ l2 or l1 = l2) u_min is along the arm."""
    for l1, l2 in ((1.0, 0.8), (0.5, 0.5)):
        for t1 in np.linspace(-3, 3, 7):
            u = analyze(planar2.jacobian([t1, math.pi], l1, l2)).U[:, -1]
            assert abs(float(u @ [math.cos(t1), math.sin(t1)])) == pytest.approx(1.0, abs=1e-9)


# -- velocity-control: the DLS peak -----------------------------------------------------


@pytest.mark.parametrize(
    ("answer", "ok", "words"),
    [("0.1, 5", True, "1/(2λ)"), ("1/10, 1/(2*0.1)", True, ""), ("[0.1 5.05]", True, ""),
     ("0.1, 10", False, "half"), ("0, 10", False, "vanishes"), ("inf", False, "bounded"),
     ("0, 5", False, "reached at σ = λ"), ("0.1, 100", False, "1/(2λ)"), ("5", False, "2 numbers")],
)  # fmt: skip
def test_dls_peak_prediction(answer: str, ok: bool, words: str) -> None:
    """σ = λ and gain 1/(2λ) pass (any spelling); 1/λ, σ = 0, ∞ are diagnosed; the gain
    plot appears only on commit."""
    lesson = make("velocity-control")
    assert "gain" not in {p.name for p in lesson.view().plots}
    commit(lesson, "dls_peak_answer", answer, "check_dls_peak")
    c = check(lesson, "dls_peak")
    assert c.passed is ok and words in c.feedback, c.feedback
    shown = "gain" in {p.name for p in lesson.view().plots}
    assert shown is (words != "2 numbers")


def test_dls_peak_is_where_the_gain_plot_peaks() -> None:
    """The fact: σ/(σ² + λ²) peaks at σ = λ with value 1/(2λ), on a fine grid."""
    from jacobian_tutor.lessons.control import dls_gain

    for lam in (0.05, 0.1, 0.25, 0.5):
        s = np.linspace(1e-4, 2, 200001)
        g = dls_gain(s, lam)
        assert s[np.argmax(g)] == pytest.approx(lam, abs=1e-4)
        assert float(g.max()) == pytest.approx(1 / (2 * lam), rel=1e-6)


# -- nullspace: the null direction of a 2×3 J -------------------------------------------


@pytest.mark.parametrize("round_", range(5))
def test_null_direction_every_round(round_: int) -> None:
    """r1 × r2 and its multiples pass each round; a row of J is diagnosed with J·(answer)."""
    lesson = make("nullspace")
    for _ in range(round_):
        lesson.press("new_null_direction")
    J = lesson.null_case()
    n = np.cross(J[0], J[1])
    assert "ex_null" not in {r.name for r in lesson.view().readouts}  # hides=("ex_null",)
    commit(lesson, "null_direction_answer", vec(-3 * n), "check_null_direction")
    assert check(lesson, "null_direction").passed
    assert find(lesson.view().readouts, "ex_null").text != HIDDEN
    lesson.press("new_null_direction")
    J = lesson.null_case()
    commit(lesson, "null_direction_answer", vec(J[0]), "check_null_direction")
    c = check(lesson, "null_direction")
    assert "J·(" in c.feedback and "row 1" in c.feedback


def nullspace_rounds(student: str, rounds: int = 6) -> list[list]:
    """``student``'s first rounds of nullspace's two typed questions: J and the pose."""
    out = []
    for new, what in (("new_null_direction", "null_case"), ("new_hold_still", "still_q")):
        lesson = make("nullspace")
        lesson.set_student(student)
        part = []
        for _ in range(rounds):
            part.append(getattr(lesson, what)().tolist())
            lesson.press(new)
        out.append(part)
    return out


def test_nullspace_rounds_are_seeded_per_student() -> None:
    """Issue 19: the 2×3 J of the null direction and the named pose of hold-the-hand-still
    cycled fixed cases by round number, the same for every student. Now a student's rounds
    repeat for that student, differ between students (the first round too), consecutive
    rounds differ, and every case a round may draw tells the diagnosed mistakes apart."""
    from jacobian_tutor.lessons.topics.nullspace.predictions import (
        columns_from_points,
        joint_points,
        null_cases,
        still_poses,
        tells_apart,
    )

    a = nullspace_rounds("token-a")
    assert a == nullspace_rounds("token-a")
    others = [nullspace_rounds(f"token-{k}") for k in "bcd"]
    for part in range(2):
        assert all(o[part] != a[part] for o in others)
        assert len({str(r[part][0]) for r in [a, *others]}) > 1  # the first round too
    for student in ("", "token-a", "token-b"):
        for part in nullspace_rounds(student, 10):
            assert all(x != y for x, y in zip(part, part[1:], strict=False)), part
    cases = null_cases()
    assert len(cases) > 100 and all(
        abs(x) <= 2 and x == int(x) for J in cases for r in J for x in r
    )
    for J in cases[::50]:
        J = np.array(J)
        assert tells_apart(J, (J[0], J[1]))
    lengths = make("nullspace").robot.link_lengths
    poses = still_poses(tuple(lengths))
    assert len(poses) >= 8
    for pose in poses:
        J = columns_from_points(joint_points(lengths, np.radians(pose)))
        assert tells_apart(J, ((1.0, 0.0, 0.0), J[0], J[1])), pose


def test_null_direction_sign_slip_and_zero() -> None:
    """The middle component's sign slip is named; the zero vector commits nothing."""
    lesson = make("nullspace")
    commit(lesson, "null_direction_answer", "0, 0, 0", "check_null_direction")
    assert not lesson.null_direction.revealed
    J = lesson.null_case()
    slip = np.cross(J[0], J[1]) * [1, -1, 1]
    commit(lesson, "null_direction_answer", vec(slip), "check_null_direction")
    c = check(lesson, "null_direction")
    assert not c.passed and "middle component" in c.feedback


# -- manipulability: the force ellipsoid's longest half-axis ---------------------------


@pytest.mark.parametrize("robot", ["planar2", "planar3", "panda", "ur5"])
def test_force_axis_prediction(robot: str) -> None:
    """1/σmin of the drawn J passes; σmax is diagnosed; the force ellipsoid appears only on
    commit; predicting again needs a new posture."""
    lesson = make("manipulability", robot)
    lesson.set_control("force", True)
    choose_option(lesson, "force_shape")  # the ellipsoid waits for both predictions
    assert "force_ellipsoid" not in {o.name for o in lesson.view().overlays}
    sigma = analyze(lesson.part_jacobian()).singular_values
    commit(lesson, "force_axis_answer", f"1/{sigma[-1]:.6f}", "check_force_axis")
    assert check(lesson, "force_axis").passed
    assert "force_ellipsoid" in {o.name for o in lesson.view().overlays}
    seen = lesson.q.copy()
    lesson.press("new_force_axis")  # another posture (Question(situation=))
    assert not np.allclose(lesson.q, seen, atol=1e-3)
    assert "force_ellipsoid" not in {o.name for o in lesson.view().overlays}
    moved = lesson.q.copy()
    lesson.set_joints(seen)  # dragged back where the answer was shown
    commit(lesson, "force_axis_answer", f"{sigma[0]:.6f}", "check_force_axis")
    assert "move the arm first" in check(lesson, "force_axis").feedback
    lesson.set_joints(moved)
    sigma = analyze(lesson.part_jacobian()).singular_values
    commit(lesson, "force_axis_answer", f"{sigma[0]:.6f}", "check_force_axis")
    assert "inverse" in check(lesson, "force_axis").feedback


def _shown_sigma_min(lesson) -> float:
    """σmin as the lesson's σ readout shows it (the number a student reads)."""
    (readout,) = [r for r in lesson.view().readouts if r.name == "sigma_part"]
    return float(readout.text.split(", ")[-1])


def test_force_axis_from_the_sigma_as_displayed_passes() -> None:
    """The screen is enough (issue 19): at θ2 = 1.5° the readout shows σmin = 0.011 (it is
    0.01063), and 1/0.011 = 90.9 is 3.3 % off 1/σmin = 94.05: it was rejected (3 % rule)."""
    lesson = make("manipulability", "planar2")
    lesson.set_joints([0.3, math.radians(1.5)])
    assert _shown_sigma_min(lesson) == 0.011
    commit(lesson, "force_axis_answer", f"{1 / 0.011:.3g}", "check_force_axis")
    assert check(lesson, "force_axis").passed, check(lesson, "force_axis").feedback


@pytest.mark.parametrize("robot", ["planar2", "planar3", "panda", "ur5"])
def test_force_axis_from_the_displayed_sigma_passes_every_round(robot: str) -> None:
    """Over random new rounds and postures near a singularity, 1/σ of the displayed σmin
    (rounded to 3 digits, as a student writes it) passes, and σmax never does."""
    rng = np.random.default_rng(19)
    for k in range(12):
        lesson = make("manipulability", robot)
        for _ in range(k % 4):
            lesson.press("new_force_axis")
        if k >= 6:  # near the stretched singularity (θ2 small), where the rounding matters
            q = lesson.q.copy()
            q[1] = rng.uniform(0.01, 0.05) * rng.choice([-1, 1])
            lesson.set_joints(lesson.robot.clamp(q))
        if analyze(lesson.part_jacobian()).singular_values[-1] < 2e-3:
            continue
        commit(
            lesson, "force_axis_answer", f"{1 / _shown_sigma_min(lesson):.3g}", "check_force_axis"
        )
        assert check(lesson, "force_axis").passed, (robot, k, check(lesson, "force_axis").feedback)
    lesson = make("manipulability", robot)
    sigma = analyze(lesson.part_jacobian()).singular_values
    commit(lesson, "force_axis_answer", f"{sigma[0]:.3g}", "check_force_axis")
    assert not check(lesson, "force_axis").passed


def test_force_axis_at_a_singularity_commits_nothing() -> None:
    """σmin = 0: the answer would be ∞; the student is told to move off first."""
    lesson = make("manipulability", "planar2")
    lesson.set_joints([0.3, 0.0])
    commit(lesson, "force_axis_answer", "100", "check_force_axis")
    assert "infinitely long" in check(lesson, "force_axis").feedback
    assert not lesson.force_axis.revealed


# -- task-space-control: the per-step factor -------------------------------------------


# What each answer of the per-step factor question is, from the round's (Kp, Δt).
FACTOR_ANSWERS = {
    "right": lambda kp, dt: f"{1 - kp * dt:.4g}",
    "spelled": lambda kp, dt: f"1 - {kp:g}*{dt:g}",
    "negated": lambda kp, dt: f"{-(1 - kp * dt):.4g}",
    "exp": lambda kp, dt: f"{math.exp(-kp * dt):.4f}",
    "kp_dt": lambda kp, dt: f"{kp * dt:.4g}",
    "plus": lambda kp, dt: f"{1 + kp * dt:.4g}",
}


@pytest.mark.parametrize(
    ("round_", "answer", "ok", "words"),
    [(0, "right", True, "shrinks monotonically"), (0, "spelled", True, ""),
     (0, "negated", False, "keeps its sign"), (0, "exp", False, "continuous"),
     (0, "kp_dt", False, "what is left"),
     (1, "right", True, "flips sign"), (1, "negated", False, "overshoots"),
     (1, "plus", False, "e ← e"),
     (2, "right", True, "diverges"), (2, "kp_dt", False, "what is left"),
     (3, "right", True, "shrinks monotonically"), (5, "right", True, "diverges")],
)  # fmt: skip
@pytest.mark.parametrize("student", ["", "token-a"])
def test_step_factor_prediction(round_: int, answer: str, ok: bool, words: str, student: str):
    """1 − Kp·Δt with its sign passes; −(…), e^(−KpΔt), Kp·Δt, 1 + Kp·Δt are diagnosed;
    committing sets Kp and Δt and shows the factor readout. The regimes come in turn: the
    error shrinks (rounds 0, 3, …), flips sign and shrinks (1, 4, …), diverges (2, 5, …)."""
    lesson = make("task-space-control", "ur5")
    if student:
        lesson.set_student(student)
    for _ in range(round_):
        lesson.press("new_step_factor")
    kp, dt = lesson.factor_case()
    lo, hi = ((0.0, 1.0), (1.0, 2.0), (2.0, 3.1))[round_ % 3]
    assert lo < kp * dt < hi, (round_, kp, dt)
    assert "factor" not in {r.name for r in lesson.view().readouts}  # hides=("factor",)
    commit(lesson, "step_factor_answer", FACTOR_ANSWERS[answer](kp, dt), "check_step_factor")
    c = check(lesson, "step_factor")
    assert c.passed is ok and words in c.feedback, c.feedback
    assert (lesson.kp, lesson.dt_sim) == (kp, dt)
    assert find(lesson.view().readouts, "factor").text != HIDDEN


def factor_rounds(student: str, rounds: int = 6) -> list[tuple[float, float]]:
    """The (Kp, Δt) of ``student``'s first ``rounds`` rounds of the per-step factor."""
    lesson = make("task-space-control", "panda")
    lesson.set_student(student)
    out = []
    for _ in range(rounds):
        out.append(lesson.factor_case())
        lesson.press("new_step_factor")
    return out


def test_step_factor_rounds_are_seeded_per_student() -> None:
    """Issue 19: every student met the same fixed (Kp, Δt) cycle, so answers were shared.
    Now a student's rounds repeat for that student (a new lesson, the same token) and
    differ between two students, the first round included."""
    a = factor_rounds("token-a")
    assert a == factor_rounds("token-a")
    others = [factor_rounds(f"token-{k}") for k in "bcd"]
    assert all(o != a for o in others)
    assert len({o[0] for o in [a, *others]}) > 1  # the first round too


def test_every_step_factor_round_tells_the_mistakes_apart() -> None:
    """Rounds tell mistakes apart (issue 19): the first round (Kp = 10, Δt = 0.05) had
    1 − Kp·Δt = Kp·Δt = 0.5, and at Kp = 5, Δt = 0.02 e^(−Kp·Δt) = 0.905 passed for 0.9.
    Now every case a round may draw is at least 0.07 from each mistake that differs from it
    (all of them: the generator's whole range), every regime has cases, and in drawn rounds
    of several students each of those mistakes typed is not passed."""
    from jacobian_tutor.lessons.topics.task_space_rounds import (
        FACTOR_ATOL,
        FACTOR_REGIMES,
        factor_cases,
        factor_mistake_values,
    )

    for regime in range(len(FACTOR_REGIMES)):
        cases = factor_cases(regime)
        assert len(cases) >= 5, regime
        for kp, dt in cases:
            assert kp <= 60 and dt in (0.02, 0.05)
            factor = 1 - kp * dt
            values = [v for v in factor_mistake_values(kp, dt) if abs(v - factor) > 1e-9]
            assert min(abs(w - factor) for w in values) >= 0.07 - 1e-12, (kp, dt, values)
    for student in ("", "token-a", "token-b"):
        for round_ in range(6):
            lesson = make("task-space-control", "panda")
            if student:
                lesson.set_student(student)
            for _ in range(round_):
                lesson.press("new_step_factor")
            factor = 1 - math.prod(lesson.factor_case())
            wrong = [m.value for m in lesson.factor_mistakes() if abs(m.value - factor) > 1e-9]
            assert min(abs(w - factor) for w in wrong) > 2 * FACTOR_ATOL, (round_, factor, wrong)
            for w in wrong:
                trial = make("task-space-control", "panda")
                if student:
                    trial.set_student(student)
                for _ in range(round_):
                    trial.press("new_step_factor")
                commit(trial, "step_factor_answer", f"{w:.4f}", "check_step_factor")
                assert not check(trial, "step_factor").passed, (round_, w)


# -- screw-axes: S_i at home ------------------------------------------------------------


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_screw_prediction_right_is_the_column_of_j_s(robot: str) -> None:
    """(ω; −ω × q) passes, equals column i of J_s at home (to the shown rounding), and the
    tables show '?' in that column until committed."""
    lesson = make("screw-axes", robot)
    i = lesson.screw_joint() - 1
    w, q, S_i = lesson.screw_case()
    J_s = lesson.robot.space_jacobian(lesson.robot.neutral())
    assert np.allclose(S_i, J_s[:, i], atol=2e-3)
    table = lesson.view().messages[0].text
    assert all(line.split("|")[i + 2].strip() == "?" for line in table.splitlines()[4:])
    commit(lesson, "screw_answer", "[" + vec(S_i) + "]", "check_screw")
    assert check(lesson, "screw").passed
    assert "?" not in lesson.view().messages[0].text
    assert np.allclose(lesson.q, lesson.robot.neutral())


@pytest.mark.parametrize(
    ("slip", "words"),
    [("sign", "sign of v"), ("order", "Rows swapped"), ("point", "not the point")],
)
def test_screw_prediction_diagnoses(slip: str, words: str) -> None:
    """v = ω × q (sign), [v; ω] (pinocchio's order) and v = q are each named (UR5 joint 2)."""
    lesson = make("screw-axes", "ur5")
    w, q, S_i = lesson.screw_case()
    wrong = {"sign": np.concatenate([w, np.cross(w, q)]), "order": np.concatenate([S_i[3:], w]),
             "point": np.concatenate([w, q])}  # fmt: skip
    commit(lesson, "screw_answer", vec(wrong[slip]), "check_screw")
    c = check(lesson, "screw")
    assert not c.passed and words in c.feedback, c.feedback


def test_already_shown_says_what_starts_a_fresh_round() -> None:
    """The revealed-round feedback names what is shown, the state of the round, and how to
    leave it: "posture" is moving the arm, anything else is changing it."""
    from jacobian_tutor.lessons.framework.question import already_shown

    assert already_shown("τ", "posture", "F") == (
        "τ is already shown for this posture and F: move the arm or change F, then predict again."
    )
    assert already_shown("μ1", "posture") == (
        "μ1 is already shown for this posture: move the arm, then predict again."
    )
    assert already_shown("The lag", "r", "period", "k_p") == (
        "The lag is already shown for this r, period and k_p: change r, period or k_p, then "
        "predict again."
    )
