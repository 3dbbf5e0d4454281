"""Saving the 3-D view as a PNG in the student's browser, without a round trip.

viser's ``get_render`` sends the picture back to the server in one websocket message, which
the tutor's inbound frame limit (64 kB, :mod:`~jacobian_tutor.app.viser_internals.guard`)
refuses for any useful size. So the page makes the PNG itself: a small script (viser's
``RunJavascriptMessage``) copies the scene's canvas (the largest one) in the next animation
frame, after the scene has drawn, and downloads it under the given name.
"""

from __future__ import annotations

import json
import re

import viser
from viser import _messages

CAPTURE_JS = """(() => {
  const name = %s;
  const canvases = Array.from(document.querySelectorAll("canvas"));
  const area = (c) => c.width * c.height;
  const canvas = canvases.reduce((a, b) => (area(b) > area(a) ? b : a), canvases[0]);
  if (!canvas) return;
  requestAnimationFrame(() => {
    const copy = document.createElement("canvas");
    copy.width = canvas.width;
    copy.height = canvas.height;
    const ctx = copy.getContext("2d");
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, copy.width, copy.height);
    ctx.drawImage(canvas, 0, 0);
    copy.toBlob((blob) => {
      if (!blob) return;
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = name;
      document.body.appendChild(a);
      a.click();
      setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
    }, "image/png");
  });
})();"""
SAFE_NAME = re.compile(r"^[A-Za-z0-9._-]{1,80}\.png$")


def download_view_png(client: viser.ClientHandle, filename: str) -> None:
    """Have the student's browser save its 3-D view as ``filename`` (a ``.png`` name of
    letters, digits, ``._-``: it is put into the script as a JSON string).

    Raises:
        ValueError: ``filename`` is not such a name.
    """
    if not SAFE_NAME.match(filename):
        raise ValueError(f"not a safe PNG file name: {filename!r}")
    source = CAPTURE_JS % json.dumps(filename)
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=source))
