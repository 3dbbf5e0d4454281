"""A student's concept-check form: every item with its choices, one answer each, "Submit".

Shown before the first lesson (:data:`~app.classroom.concept.PRE`) and, once the instructor
starts it, after the last (:data:`~app.classroom.concept.POST`). The answers are stored as
attempts through the store's writer (one per item: passed = right); the student is not told
which were right before the final check, then only their score.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from jacobian_tutor.app.classroom.concept import LETTERS, POST, PRE, ConceptCheck
from jacobian_tutor.app.names import markdown_text as text
from jacobian_tutor.app.progress import Attempt, StoreBase, Student

NO_ANSWER = "–"
TITLES = {PRE: "Concept check (before the lessons)", POST: "Concept check (after the lessons)"}
INTROS = {
    PRE: "Before you start: answer these questions as well as you can. It is not graded; "
    "your instructor sees only the class's results. The lesson is below.",
    POST: "The same questions as at the start: answer them again, as well as you can now.",
}


def answered(store: StoreBase, student: Student, phase: str) -> bool:
    """Whether this student has answered this phase of the check already."""
    return any(r.lesson == phase for r in store.history(student.class_code, student.token))


class CheckForm:
    """The concept check in one student's panel (a folder above the lesson).

    Args:
        gui: The student's own GUI (``client.gui``).
        check: The items.
        phase: :data:`PRE` or :data:`POST`.
        store: Where the answers go.
        student: Who answers.
        notify: Shows the student a note (title, body, colour).
    """

    def __init__(
        self,
        gui: Any,
        check: ConceptCheck,
        phase: str,
        store: StoreBase,
        student: Student,
        notify: Callable[[str, str, str], None] | None = None,
    ) -> None:
        self.check, self.phase, self.store, self.student = check, phase, store, student
        self.notify = notify
        self.done = False
        self._folder = gui.add_folder(TITLES[phase], order=-2.0)
        self.gui_answers = []
        with self._folder:
            gui.add_markdown(f"**{text(check.title)}**. {text(INTROS[phase])}")
            for k, item in enumerate(check.items, 1):
                options = "  \n".join(
                    f"{LETTERS[j]}. {text(c)}" for j, c in enumerate(item.choices)
                )
                gui.add_markdown(f"**{k}.** {text(item.question)}  \n{options}")
                letters = (NO_ANSWER, *LETTERS[: len(item.choices)])
                self.gui_answers.append(
                    gui.add_dropdown(f"Answer {k}", letters, initial_value=NO_ANSWER)
                )
            self.gui_submit = gui.add_button("Submit my answers")
            self.gui_status = gui.add_markdown("")

        @self.gui_submit.on_click
        def _(_: Any) -> None:
            self.submit()

    def submit(self) -> bool:
        """Store the answers if every item has one (else say how many are missing)."""
        if self.done:
            return False
        picks = [g.value for g in self.gui_answers]
        missing = [str(k) for k, p in enumerate(picks, 1) if p not in LETTERS]
        if missing:
            self.gui_status.content = f"✗ Answer every question (missing: {', '.join(missing)})."
            return False
        now = time.time()
        right = 0
        for item, pick in zip(self.check.items, picks, strict=True):
            ok = LETTERS.index(pick) == item.answer
            right += ok
            self.store.submit(Attempt(self.student.token, self.phase, item.id, ok, now))
        self.done = True
        self._folder.remove()
        if self.notify is not None:
            body = "Your answers are saved."
            if self.phase == POST:
                body += f" You had {right} of {len(self.check.items)} right."
            self.notify("Concept check done", body, "green")
        return True

    def remove(self) -> None:
        self.done = True
        self._folder.remove()
