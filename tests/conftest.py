"""Shared test settings: a deterministic hypothesis profile and robot fixtures."""

from __future__ import annotations

import os
import sys

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.dirname(__file__))  # tests/ helpers (jacobian_check, wsclient)

settings.register_profile(
    "tutor", max_examples=60, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
settings.load_profile("tutor")


@pytest.fixture(scope="session")
def panda():
    """The Panda, loaded once per test session."""
    from lessons.robots import load

    return load("panda")
