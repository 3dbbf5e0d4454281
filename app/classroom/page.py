"""The join form's page script: the PIN field masked, and the tab's resume key.

viser 1.1.1's text input has no password mode (``GuiApi.add_text`` takes only ``multiline``,
``disabled``, ``visible``, ``hint``; its client renders a plain Mantine ``TextInput``). So
the page gets one small script (viser's ``RunJavascriptMessage``, sent by
:func:`app.viser_internals.keys.run_script`):
a ``MutationObserver`` finds the input labelled :data:`PIN_LABEL` and makes it
``type="password"`` (dots, no autofill of a saved password), and finds the input labelled
:data:`RESUME_LABEL`, hides its row and, once, types into it the resume key this tab keeps
in ``sessionStorage`` (viser then sends it to the server like any typed value). It watches
the page until the student has joined (the panel re-mounts its inputs while it renders,
so it keeps applying both) and the form is gone.

The key is kept in ``sessionStorage``, not ``localStorage``: it survives a reload of the
tab but not the tab or browser being closed, so on a shared lab computer the next person
does not open the previous student's session. The key is never the PIN; the server stores
only its hash, with an expiry (:mod:`app.progress.places`).
"""

from __future__ import annotations

import json

from jacobian_tutor.app.viser_internals.dom import INPUT_JS
from jacobian_tutor.app.viser_internals.keys import run_script

PIN_LABEL = "PIN (4 to 8 digits)"
RESUME_LABEL = "Resume key"
STORAGE_KEY = "jacobian-tutor-resume"

__all__ = [
    "PIN_LABEL",
    "RESUME_LABEL",
    "STORAGE_KEY",
    "join_script",
    "keep_key_script",
    "run_script",
]

JOIN_JS = """(() => {
  const KEY = %(key)s, PIN = %(pin)s, RESUME = %(resume)s;
%(input_js)s  let sent = false;
  const apply = () => {
    const [, pin] = inputFor(PIN);
    if (pin && pin.type !== "password") {
      pin.type = "password";
      pin.autocomplete = "new-password";
      pin.inputMode = "numeric";
    }
    const [row, resume] = inputFor(RESUME);
    if (row && row.parentElement.style.display !== "none") row.parentElement.style.display = "none";
    if (resume && !sent) {
      sent = true;
      const key = window.sessionStorage.getItem(KEY);
      if (key) {
        typeInto(resume, key);
      }
    }
    if (window.__jacobianTutorJoined && !pin && !resume) observer.disconnect();  // form gone
  };
  const observer = new MutationObserver(apply);
  observer.observe(document.body, { childList: true, subtree: true });
  apply();
})();"""


def join_script() -> str:
    """The script that masks the PIN and offers the tab's resume key."""
    return JOIN_JS % {
        "key": json.dumps(STORAGE_KEY),
        "pin": json.dumps(PIN_LABEL),
        "resume": json.dumps(RESUME_LABEL),
        "input_js": INPUT_JS,
    }


def keep_key_script(key: str | None) -> str:
    """The script that keeps ``key`` in the tab (None: forgets it)."""
    if key is None:
        return f"window.sessionStorage.removeItem({json.dumps(STORAGE_KEY)});"
    return (
        f"window.sessionStorage.setItem({json.dumps(STORAGE_KEY)}, {json.dumps(key)});"
        " window.__jacobianTutorJoined = true;"
    )
