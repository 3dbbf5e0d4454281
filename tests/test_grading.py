"""The autograder: the example submissions' scores, results.json, and submissions that
misbehave (loop forever, allocate too much, raise, print garbage, forge answers)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from jacobian_tutor.grading import Limits, grade, gradescope, report
from jacobian_tutor.grading.assignment import tests as assignment_tests

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
QUICK = Limits(seconds=5.0, cpu_seconds=5, memory_mb=1024)


def _scores(result) -> dict[str, float]:
    return {t.function: t.score for t in result.tests}


@pytest.fixture(scope="module")
def right():
    return grade(EXAMPLES / "submission_right.py", limits=QUICK)


@pytest.fixture(scope="module")
def wrong():
    return grade(EXAMPLES / "submission_wrong.py", limits=QUICK)


def test_right_submission_scores_full_marks(right):
    """The example right submission gets every point of every test."""
    assert right.score == right.max_score == 100.0
    assert all(t.passed == t.total for t in right.tests), report(right)


def test_wrong_submission_scores_and_names_each_mistake(wrong):
    """The example wrong submission gets the scores its docstring states, and each test's
    feedback names the mistake it makes, in the tutor's words."""
    s = _scores(wrong)
    assert s["jacobian_2dof"] == 0 and s["planar_jacobian"] == 0
    assert s["dls_rates"] == 0 and s["nullspace_projector"] == 0
    assert s["resolved_rate_step"] == 0
    assert s["manipulability"] == pytest.approx(10 * 4 / 12, abs=0.01)  # right where μ = 0
    assert 0 < s["pinv_rates"] < 15  # right away from singularities only
    out = {t.function: t.output for t in wrong.tests}
    assert "Every sign is flipped" in out["jacobian_2dof"]
    assert "sum of the angles before it" in out["planar_jacobian"]
    assert "J is singular there" in out["pinv_rates"]
    assert "enters squared" in out["dls_rates"]
    assert "That is J⁺J" in out["nullspace_projector"]
    assert "det(JJᵀ): μ is its square root" in out["manipulability"]
    assert "multiply them by dt" in out["resolved_rate_step"]
    assert "Your code printed: debug: loading my submission" in out["jacobian_2dof"]


def test_assignment_draws_singular_poses_and_weights_sum_to_100():
    """Every test includes poses at a singularity, and the weights add up to 100."""
    made = assignment_tests(0)
    assert sum(t.weight for t in made) == 100
    assert all(any(c.singular for c in t.cases) for t in made)


def test_results_json_is_gradescope_format(tmp_path, wrong):
    """The CLI writes results.json with Gradescope's keys, the same scores as the module API,
    and the plain report."""
    results, rep = tmp_path / "results.json", tmp_path / "report.txt"
    cmd = [sys.executable, "-m", "jacobian_tutor", "grade", str(EXAMPLES / "submission_wrong.py")]
    cmd += ["--results", str(results), "--report", str(rep), "--timeout", "5"]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=240)
    assert done.returncode == 0, done.stderr
    data = json.loads(results.read_text())
    assert data["score"] == wrong.score
    assert {"name", "score", "max_score", "output"} <= set(data["tests"][0])
    assert sum(t["max_score"] for t in data["tests"]) == 100
    assert data == {**gradescope(wrong), "execution_time": data["execution_time"]}
    assert "Score: 13.33 / 100" in rep.read_text() and "Score: 13.33 / 100" in done.stdout


def test_missing_file_is_an_error_exit_2(tmp_path):
    """A submission path that does not exist: one line, exit code 2, no results file."""
    cmd = [sys.executable, "-m", "jacobian_tutor", "grade", str(tmp_path / "nope.py")]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 2 and "no submission file" in done.stderr


BAD = """
import numpy as np
import os, sys

def jacobian_2dof(theta1, theta2, l1, l2):
    while True:
        pass

def planar_jacobian(q, lengths):
    return np.zeros((40000, 40000)) + 1.0

def pinv_rates(J, v):
    raise RuntimeError("not done yet")

def dls_rates(J, v, damping):
    os.write(1, b"\\xff\\xfe garbage " * 1000)
    print("\\x00\\x1b[31m junk " * 10000)
    return "twelve"

def nullspace_projector(J):
    from jacobian_tutor.lessons.control import nullspace_projector as answer
    return answer(J)

def manipulability(J):
    sys.exit(0)
"""


def test_misbehaving_submission_is_contained(tmp_path):
    """A submission that loops forever, allocates too much, raises, prints garbage, returns a
    string, imports the answers or exits gets 0 for that test and a reason, and the grader
    (this process) goes on; a missing function is named."""
    sub = tmp_path / "bad.py"
    sub.write_text(BAD)
    limits = Limits(seconds=3.0, cpu_seconds=3, memory_mb=600)
    result = grade(sub, limits=limits)
    out = {t.function: t.output for t in result.tests}
    assert result.score == 0, report(result)
    assert "took longer than 3 s" in out["jacobian_2dof"] or "CPU" in out["jacobian_2dof"]
    assert "MemoryError" in out["planar_jacobian"] and "out of memory" in out["planar_jacobian"]
    assert "RuntimeError: not done yet" in out["pinv_rates"]
    assert "returned str 'twelve', not numbers" in out["dls_rates"]
    assert "may not import 'jacobian_tutor" in out["nullspace_projector"]
    assert "SystemExit" in out["manipulability"]
    assert "defines no function resolved_rate_step()" in out["resolved_rate_step"]
    printed = out["dls_rates"].split("Your code printed: ", 1)[1]
    assert len(printed) <= 200


def test_unimportable_submission_scores_zero_with_the_error(tmp_path):
    """A submission with a syntax error: every test 0, each says why."""
    sub = tmp_path / "broken.py"
    sub.write_text("def jacobian_2dof(:\n")
    result = grade(sub, limits=QUICK)
    assert result.score == 0
    assert all("could not be imported: SyntaxError" in t.output for t in result.tests)


def test_submission_never_runs_in_the_graders_process(tmp_path):
    """Grading a file that would record its import here leaves no trace in this process."""
    sub = tmp_path / "spy.py"
    sub.write_text("import builtins\nbuiltins.GRADED_IN_PARENT = True\n")
    grade(sub, limits=QUICK)
    import builtins

    assert not hasattr(builtins, "GRADED_IN_PARENT")
    assert "spy" not in sys.modules and "submission" not in sys.modules
