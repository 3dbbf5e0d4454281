"""The headless λ test of lesson velocity-control (lessons.topics.velocity_control.dls_trial)."""

from __future__ import annotations

import numpy as np

from jacobian_tutor.lessons.topics.velocity_control.dls_trial import (
    TRIAL_DT,
    TRIAL_LIMIT,
    dls_trial,
    trial_feedback,
)


def test_trial_is_deterministic_and_sampled_every_dt() -> None:
    """Two runs with the same λ give the same samples, one every TRIAL_DT seconds."""
    a, b = dls_trial(0.1), dls_trial(0.1)
    np.testing.assert_array_equal(a.rate, b.rate)
    np.testing.assert_array_equal(a.error, b.error)
    assert a.t.shape == a.rate.shape == a.error.shape
    np.testing.assert_allclose(np.diff(a.t), TRIAL_DT)
    assert a.max_rate == a.rate.max() and a.final_error == a.error[-1]


def test_feedback_names_the_failed_criterion() -> None:
    """The verdict says passed, too fast (increase λ) or too slow (decrease λ), with the limits."""
    passed = trial_feedback(dls_trial(0.1), 0.1)
    assert passed.startswith("Passed with λ = 0.1.") and f"limit {TRIAL_LIMIT:g}" in passed
    fast = trial_feedback(dls_trial(0.001), 0.001)
    assert fast.startswith("Failed.") and "Too fast" in fast and "Increase λ" in fast
    slow = trial_feedback(dls_trial(2.0), 2.0)
    assert slow.startswith("Failed.") and "Too slow" in slow and "decrease λ" in slow
