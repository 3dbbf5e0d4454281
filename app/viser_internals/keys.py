"""Keys on a slider move the slider, not the 3-D camera.

viser 1.1.1's client turns its camera on the arrow keys (and W/A/S/D/Q/E) with a listener on
``document`` that skips only text-entry targets (INPUT, TEXTAREA, SELECT, contentEditable);
a Mantine slider's bar is a ``div role="slider"``, so ↑/↓/←/→ on a focused slider both
stepped the joint and turned the view, and viser has no option to switch its keyboard camera
off. Each page gets one small script (viser's ``RunJavascriptMessage``, the message it uses to
load plotly.js): a listener on ``document.body`` stops key events from a slider before they
bubble up to ``document``. React's own handlers sit on the app's root element, below
``body``, so the slider has already stepped. Measured in Chromium
(tests/test_browser_keys.py): holding → for 1 s on a slider moved the camera 0.34 m before,
0 after, and the joint still steps 1° per press.
"""

from __future__ import annotations

from typing import Any

import viser
from viser import _messages

SLIDER_KEYS_JS = """(() => {
  if (window.__jacobianTutorSliderKeys) return;
  window.__jacobianTutorSliderKeys = true;
  const stop = (e) => {
    const t = e.target;
    if (t && t.closest && t.closest('[role="slider"]')) e.stopPropagation();
  };
  document.body.addEventListener("keydown", stop);
  document.body.addEventListener("keyup", stop);
})();"""


def run_script(gui: Any, source: str) -> bool:
    """Send ``source`` to run in the page of the connection that owns ``gui`` (a client's
    ``GuiApi``; viser has no public call for it); False if ``gui`` is not a viser GUI (a
    test fake). Used by :mod:`app.classroom.page` (the join form's script)."""
    websock = getattr(gui, "_websock_interface", None)
    queue = getattr(websock, "queue_message", None)
    if queue is None:
        return False
    queue(_messages.RunJavascriptMessage(source=source))
    return True


def keep_slider_keys_off_the_camera(client: viser.ClientHandle) -> None:
    """Send the page the listener that keeps a slider's keys from turning the camera."""
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=SLIDER_KEYS_JS))
