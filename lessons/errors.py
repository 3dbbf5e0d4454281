"""Named errors of the tutor's backends, from one place."""

from __future__ import annotations


class TutorError(Exception):
    """Base class of every error the tutor raises on purpose."""


class SingularJacobianError(TutorError, ValueError):
    """The Jacobian is singular (or too close to it) for the requested operation.

    Raised instead of returning huge or NaN joint rates. ``sigma_min`` is the smallest
    singular value found and ``direction`` the task-space direction that is lost (the left
    singular vector of ``sigma_min``), when known.
    """

    def __init__(self, message: str, sigma_min: float = 0.0, direction=None) -> None:
        super().__init__(message)
        self.sigma_min = sigma_min
        self.direction = direction


class InputError(TutorError, ValueError):
    """An input from a person (a control value, a typed answer) was rejected.

    The message is meant to be shown to that person as it is.
    """
