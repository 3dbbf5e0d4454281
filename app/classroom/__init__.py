"""A class on one server: the access code, the join form, progress, the instructor's view.

- :class:`ClassConfig`: the class code (None: no code asked), the instructor code, the
  progress store, and whether to ask a name at all (a local single-user tutor does not).
- :class:`JoinForm`: shown to a new connection before any lesson is built for it. A wrong
  code gets a message and costs nothing else; the instructor code opens the dashboard.
- :class:`ProgressRecorder`: writes each exercise check to the store as it happens and
  restores a returning student's passes into a new lesson.
- :class:`Dashboard`: the instructor's panel — connected students, their lesson and passed
  exercises, "send everyone to a lesson", and a CSV export.
- :class:`ClassSync`: one per process of a class with a store: every :data:`SYNC_PERIOD`
  seconds, in one transaction, it writes who is connected here (``presence``) and fetches
  the instructor's new commands, which it applies to its own students. With several
  backends behind nginx, the dashboard thus sees, and sends, the whole class.
"""

from jacobian_tutor.app.classroom.config import (
    CODE_ALPHABET,
    LOCAL_STUDENT,
    ClassConfig,
    new_code,
    same_code,
)
from jacobian_tutor.app.classroom.dashboard import DASHBOARD_REFRESH, Dashboard
from jacobian_tutor.app.classroom.join import JoinForm
from jacobian_tutor.app.classroom.member import Member
from jacobian_tutor.app.classroom.recorder import ProgressRecorder
from jacobian_tutor.app.classroom.sync import STALE_AFTER, SYNC_PERIOD, ClassSync

__all__ = [
    "CODE_ALPHABET",
    "DASHBOARD_REFRESH",
    "LOCAL_STUDENT",
    "STALE_AFTER",
    "SYNC_PERIOD",
    "ClassConfig",
    "ClassSync",
    "Dashboard",
    "JoinForm",
    "Member",
    "ProgressRecorder",
    "new_code",
    "same_code",
]
