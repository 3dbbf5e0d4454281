"""The concept check: the bundled items load and say true things (checked numerically),
a bad file is refused with a message naming the item, the normalized gain, and the
before/after flow through the join form, the dashboard and the CSV (no browser)."""

from __future__ import annotations

import asyncio
import csv
import io
import subprocess
import sys

import numpy as np
import pytest
from test_classroom import CODE, TEACHER, has_lesson, join
from test_dashboard import start

from jacobian_tutor.app.classroom.concept import (
    DEFAULT_FILE,
    LETTERS,
    POST,
    PRE,
    ConceptCheckError,
    gains,
    load_check,
    normalized_gain,
)
from jacobian_tutor.app.classroom.export import class_csv
from jacobian_tutor.app.progress import Tried

pytestmark = pytest.mark.timeout(180)

CHECK = load_check()
IDEAS = {
    "The Jacobian as a linear map",
    "Singularities and rank",
    "Inverse, pseudoinverse and damped least squares",
    "The null space",
    "Manipulability and the condition number",
    "Statics and the velocity-force duality",
    "Closed-loop control",
}


def right(item_id: str) -> str:
    item = CHECK.item(item_id)
    assert item is not None
    return item.choices[item.answer]


def test_bundled_items_cover_every_key_idea():
    """The default file loads: 2-3 items per key idea of the syllabus, unique ids, answers
    spread over the letters (not always the same)."""
    per_idea = {idea: sum(i.idea == idea for i in CHECK.items) for idea in IDEAS}
    assert {i.idea for i in CHECK.items} == IDEAS and all(2 <= n <= 3 for n in per_idea.values())
    assert len({i.id for i in CHECK.items}) == len(CHECK.items)
    assert len({i.answer for i in CHECK.items}) >= 3


def _planar2_J(t1: float, t2: float, l1: float = 1.0, l2: float = 0.7) -> np.ndarray:
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])  # (2, 2)


def test_the_right_answers_are_true():
    """Each item's right answer, checked numerically on random Jacobians (and the planar
    arm against finite differences of its forward kinematics)."""
    rng = np.random.default_rng(7)
    # linear map: column i is J e_i; doubling q̇ doubles v (same direction)
    J = rng.normal(size=(6, 7))
    assert np.allclose(J @ np.eye(7)[2], J[:, 2]) and "joint i moves at unit rate" in right(
        "linear-map-column"
    )
    qd = rng.normal(size=7)
    assert np.allclose(J @ (2 * qd), 2 * (J @ qd)) and "doubles and keeps" in right(
        "linear-map-scale"
    )
    # planar 2R: det J = l1 l2 sin θ2, zero at 0° and 180° (J checked by finite differences)
    t, h = np.array([0.3, 0.9]), 1e-6

    def fk(q: np.ndarray) -> np.ndarray:
        return np.array(
            [np.cos(q[0]) + 0.7 * np.cos(q[0] + q[1]), np.sin(q[0]) + 0.7 * np.sin(q[0] + q[1])]
        )

    fd = np.column_stack([(fk(t + h * e) - fk(t - h * e)) / (2 * h) for e in np.eye(2)])
    assert np.allclose(fd, _planar2_J(*t), atol=1e-8)
    assert np.isclose(np.linalg.det(_planar2_J(0.4, 1.1)), 0.7 * np.sin(1.1))
    assert (
        abs(np.linalg.det(_planar2_J(0.4, 0.0))) < 1e-12
        and abs(np.linalg.det(_planar2_J(0.4, np.pi))) < 1e-12
    )
    assert "180°" in right("singular-2link")
    # rank 5 of 6x6: a lost twist direction and a nonzero null space
    J5 = rng.normal(size=(6, 5)) @ rng.normal(size=(5, 6))
    assert np.linalg.matrix_rank(J5) == 5 and np.linalg.svd(J5)[1][-1] < 1e-10
    assert "cannot be produced" in right("singular-rank")
    # pseudoinverse: minimum norm among exact solutions; J⁺ = J⁻¹ when square and regular
    J3, v = rng.normal(size=(3, 7)), rng.normal(size=3)
    qd = np.linalg.pinv(J3) @ v
    N = np.eye(7) - np.linalg.pinv(J3) @ J3
    other = qd + N @ rng.normal(size=7)
    assert (
        np.allclose(J3 @ qd, v)
        and np.allclose(J3 @ other, v)
        and np.linalg.norm(qd) < np.linalg.norm(other)
    )
    assert "smallest norm" in right("pinv-minimum-norm")
    Js = rng.normal(size=(4, 4))
    assert np.allclose(np.linalg.pinv(Js), np.linalg.inv(Js)) and "J⁻¹" in right("pinv-square")
    # DLS near a singularity: bounded rates (≤ |v| / 2λ), a small task error
    Jn = _planar2_J(0.4, 1e-4)
    lam, v2 = 0.05, np.array([0.0, 0.1])
    dls = Jn.T @ np.linalg.solve(Jn @ Jn.T + lam**2 * np.eye(2), v2)
    pinv = np.linalg.pinv(Jn) @ v2
    assert np.linalg.norm(dls) <= np.linalg.norm(v2) / (2 * lam) + 1e-12 < np.linalg.norm(pinv)
    assert 0 < np.linalg.norm(Jn @ dls - v2) < np.linalg.norm(v2)
    assert "bounded" in right("dls-tradeoff")
    # null space: J (I - J⁺J) z = 0; dim = 7 - 6
    assert np.allclose(
        J3 @ N @ rng.normal(size=7), 0
    ) and "without moving the end effector" in right("null-space-motion")
    J67 = rng.normal(size=(6, 7))
    assert 7 - np.linalg.matrix_rank(J67) == 1 and right("null-space-dimension") == "1"
    # manipulability: √det(JJᵀ) = Π σ; ellipsoid semi-axes σ_i u_i; κ → ∞ at a singularity
    U, S, Vt = np.linalg.svd(J67)
    assert np.isclose(np.sqrt(np.linalg.det(J67 @ J67.T)), np.prod(S)) and "product" in right(
        "manipulability-product"
    )
    assert np.allclose(J67 @ Vt[0], S[0] * U[:, 0]) and "left singular vectors" in right(
        "manipulability-ellipsoid"
    )
    kappas = [np.linalg.cond(_planar2_J(0.4, t2)) for t2 in (0.5, 0.05, 0.005)]
    assert (
        kappas[0] < kappas[1] < kappas[2]
        and kappas[2] > 100
        and right("condition-number") == "grows without bound"
    )
    # statics: power balance τ·q̇ = F·v for every q̇ gives τ = JᵀF; a force along u (uᵀJ = 0) needs τ = 0
    F = rng.normal(size=6)
    assert np.isclose((J.T @ F) @ qd, F @ (J @ qd)) and right("statics-transpose") == "τ = Jᵀ F"
    Js2 = _planar2_J(0.4, 0.0)
    u = np.linalg.svd(Js2)[0][:, -1]
    assert np.allclose(Js2.T @ (3.0 * u), 0) and "zero" in right("statics-singular")
    # closed loop: ė = ẋd - J q̇ = -K e; the discrete error factor 1 - KΔt
    K, e = 2.0, rng.normal(size=3)
    xd_dot = rng.normal(size=3)
    qd_c = np.linalg.pinv(J3) @ (xd_dot + K * e)
    assert np.allclose(xd_dot - J3 @ qd_c, -K * e) and "ė = −K e" in right("feedback-error")
    factors = {c: abs(1 - float(c.split("= ")[1])) for c in CHECK.item("feedback-gain").choices}
    assert [c for c, f in factors.items() if f > 1] == [right("feedback-gain")]


BAD = [
    ("", "no items"),
    ("[[item]]\nid = 'Bad Id'\n", "item 1: 'id' must be"),
    (
        "[[item]]\nid='a'\nidea='x'\nquestion='q'\nchoices=['one']\nanswer='A'\n",
        "item 1 (a): 'choices' must be a list of 2",
    ),
    (
        "[[item]]\nid='a'\nidea='x'\nquestion='q'\nchoices=['one','two']\nanswer='C'\n",
        "'answer' must be one of A, B",
    ),
    (
        "[[item]]\nid='a'\nidea=''\nquestion='q'\nchoices=['one','two']\nanswer='A'\n",
        "item 1 (a): 'idea' must be",
    ),
    (
        "[[item]]\nid='a'\nidea='x'\nquestion='q'\nchoices=['one','one']\nanswer='A'\n",
        "two choices are the same",
    ),
    (
        "[[item]]\nid='a'\nidea='x'\nquestion='q'\nchoices=['1','2']\nanswer='A'\nhint='h'\n",
        "unknown key(s) hint",
    ),
    (
        "[[item]]\nid='a'\nidea='x'\nquestion='q'\nchoices=['1','2']\nanswer='A'\n" * 2,
        "'a' is used twice",
    ),
    ("[[item]\n", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_a_bad_file_is_refused_with_a_message(tmp_path, text, message):
    """Every kind of mistake in the file gives a ConceptCheckError naming the item and why."""
    path = tmp_path / "check.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConceptCheckError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_check(path)


def test_serve_refuses_a_bad_concept_check_file(tmp_path):
    """``serve --concept-check FILE`` with a bad file exits 2 with one line naming it."""
    bad = tmp_path / "check.toml"
    bad.write_text("[[item]]\nid = 'x'\n", encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "jacobian_tutor", "serve", "--port", "0", "--db", str(tmp_path / "p.db"),
         "--concept-check", str(bad)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2 and "check.toml: item 1 (x): 'choices'" in run.stderr


def test_normalized_gain_worked_example():
    """⟨g⟩ = (post − pre) / (100 − pre): 40 % → 70 % is 0.5; per item too; a student who
    answered only before is not counted."""
    assert normalized_gain(40.0, 70.0) == pytest.approx(0.5)
    assert normalized_gain(100.0, 100.0) is None
    a, b = CHECK.items[0], CHECK.items[1]
    from jacobian_tutor.app.classroom.concept import ConceptCheck

    two = ConceptCheck("t", (a, b))
    rows = [
        Tried("s1", "S1", PRE, a.id, False, 1), Tried("s1", "S1", PRE, b.id, True, 1),
        Tried("s2", "S2", PRE, a.id, False, 1), Tried("s2", "S2", PRE, b.id, False, 1),
        Tried("s3", "S3", PRE, a.id, True, 1), Tried("s3", "S3", PRE, b.id, True, 1),  # only before
        Tried("s1", "S1", POST, a.id, True, 2), Tried("s1", "S1", POST, b.id, True, 2),
        Tried("s2", "S2", POST, a.id, False, 2), Tried("s2", "S2", POST, b.id, True, 2),
        Tried("s2", "S2", POST, a.id, True, 3),  # a second answer: the first one counts
    ]  # fmt: skip
    g = gains(two, rows)
    assert (g.students, g.pre, g.post, g.pre_only) == (2, 25.0, 75.0, 1)
    assert g.gain == pytest.approx((75 - 25) / 75)
    assert [(i.pre, i.post, i.gain) for i in g.items] == [(0.0, 50.0, 0.5), (50.0, 100.0, 1.0)]
    text = class_csv(rows, two)
    blocks = {
        b.splitlines()[0]: list(csv.reader(io.StringIO(b))) for b in text.strip().split("\r\n\r\n")
    }
    assert blocks["# Concept check: class"][2] == ["2", "25.0", "75.0", "0.667", "1"]
    assert blocks["# Concept check: items"][2] == [a.id, a.idea, "0.0", "50.0", "0.500"]


async def answer_all(client, correct: bool, phase_title: str) -> None:
    last = f"Answer {len(CHECK.items)}"
    await client.wait_for(lambda c: c.find_gui(phase_title) and c.find_gui(last), timeout=30)
    for k, item in enumerate(CHECK.items, 1):
        pick = item.answer if correct else (item.answer + 1) % len(item.choices)
        await client.set_value(f"Answer {k}", LETTERS[pick])
    await client.click("Submit my answers")
    await client.wait_for(lambda c: c.find_gui(phase_title) is None, timeout=10)


def test_before_and_after_through_the_dashboard(tmp_path):
    """With a concept check: a student gets the "before" form above the lesson (an
    incomplete one is refused); the instructor starts the final check and the student gets
    the same items again; the dashboard shows the class's ⟨g⟩ and the CSV holds it."""
    server = start(tmp_path, concept=CHECK)
    before, after = "Concept check (before the lessons)", "Concept check (after the lessons)"

    async def scenario() -> None:
        ada = await join(server.port, CODE, "Ada")
        await ada.wait_for(lambda c: c.find_gui(before) is not None and has_lesson(c), timeout=30)
        await ada.click("Submit my answers")
        await ada.wait_for(lambda c: "Answer every question (missing: 1, 2" in c.markdown())
        await answer_all(ada, correct=False, phase_title=before)
        teacher = await join(server.port, TEACHER, "")
        await teacher.wait_for(lambda c: "check: before ✓" in c.markdown(), timeout=15)
        assert (
            "No student has answered the concept check before and after yet" in teacher.markdown()
        )
        await teacher.click("Start the final concept check")
        await answer_all(ada, correct=True, phase_title=after)
        await teacher.wait_for(lambda c: "Normalized gain ⟨g⟩ = 1.00" in c.markdown(), timeout=15)
        assert (
            "class average 0 % before, 100 % after; 1 student(s) answered both"
            in teacher.markdown()
        )
        await ada.close()
        again = await join(server.port, CODE, "Ada")  # both answered: no form again
        await again.wait_for(has_lesson, timeout=30)
        await asyncio.sleep(0.5)
        assert again.find_gui(before) is None and again.find_gui(after) is None
        await teacher.click("Download progress (CSV)")
        await teacher.wait_for(
            lambda c: any(d["content"] for d in c.downloads.values()), timeout=10
        )
        (download,) = teacher.downloads.values()
        text = download["content"].decode()
        assert (
            "# Concept check: class\r\nstudents_before_and_after,before_percent,after_percent,normalized_gain,students_only_before\r\n1,0.0,100.0,1.000,0"
            in text
        )
        for c in (again, teacher):
            await c.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()
    rows = server.config.store.history(CODE)
    assert (
        sum(r.lesson == PRE for r in rows)
        == sum(r.lesson == POST for r in rows)
        == len(CHECK.items)
    )


def test_default_file_is_the_documented_one():
    """The file the CLI uses by default is the one shipped beside the code."""
    assert DEFAULT_FILE.name == "concept_check.toml" and DEFAULT_FILE.exists()
    assert DEFAULT_FILE.read_text(encoding="utf-8").startswith("# The concept check")
