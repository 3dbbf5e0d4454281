"""Typed numbers land whole: a number box's value reaches the lesson when the student commits it.

viser 1.1.1's number boxes (the box beside each slider, Mantine's ``NumberInput``) send every
keystroke as a value: typing "0.5" into a box whose minimum is 0.05 sent 0 first ("Input
rejected"), and retyping λ from 0.01 to 0.1 passed through λ = 0. Typing "-0.2" over a
selected value gave 0.2: the box sends "-0" as the number -0, viser stores it, and the box,
re-rendered from the stored -0, shows "0", so the minus is gone before the "0.2" follows
(the upstream report is in the helper's note for issue 23).

Each page gets one script (viser's ``RunJavascriptMessage``, as :mod:`keys` does): a
capture listener on ``window`` keeps a number box's ``input`` events from React (whose
listeners sit on the app's root, below ``window``), so the box shows what the student types
and nothing is sent; the text is committed, as one ``input`` event React does see, on Enter,
when the box loses focus, or after a pause of ``PAUSE_MS``. A committed number outside the
slider's range (its ``aria-valuemin`` / ``aria-valuemax``) is clamped first, with a note
under the box saying so; text that is not a number yet ("-", "1e") is never committed.
"""

from __future__ import annotations

import viser
from viser import _messages

PAUSE_MS = 900  # a typing pause this long commits the box

NUMBER_TYPING_JS = """(() => {
  if (window.__jacobianTutorNumbers) return;
  window.__jacobianTutorNumbers = true;
  const PAUSE = __PAUSE_MS__;
  const timers = new Map();
  let passing = false;
  const setValue = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
  const isBox = (t) => t instanceof HTMLInputElement && !!t.closest(".mantine-NumberInput-root");
  const range = (t) => {
    const row = t.closest(".mantine-Flex-root");
    const s = row && row.querySelector('[role="slider"]');
    if (!s) return null;
    const lo = parseFloat(s.getAttribute("aria-valuemin"));
    const hi = parseFloat(s.getAttribute("aria-valuemax"));
    return Number.isFinite(lo) && Number.isFinite(hi) ? [lo, hi] : null;
  };
  const note = (t, text) => {
    const r = t.getBoundingClientRect();
    const d = document.createElement("div");
    d.dataset.jtNote = "clamped";
    d.textContent = text;
    Object.assign(d.style, {position: "fixed", left: r.left - 120 + "px", top: r.bottom + 2 + "px",
      zIndex: 1000, font: "12px sans-serif", background: "#fff3bf", color: "#5c3c00",
      padding: "2px 6px", borderRadius: "4px", pointerEvents: "none"});
    document.body.appendChild(d);
    setTimeout(() => d.remove(), 8000);
  };
  const commit = (t) => {
    clearTimeout(timers.get(t));
    timers.delete(t);
    if (t.dataset.jtHeld !== "1") return;
    const text = t.value.trim().replace(",", ".");
    if (!/^-?(\\d+\\.?\\d*|\\.\\d+)$/.test(text)) return;  // not a number yet: keep holding
    t.dataset.jtHeld = "";
    let v = parseFloat(text);
    const lim = range(t);
    if (lim && (v < lim[0] || v > lim[1])) {
      const c = Math.min(Math.max(v, lim[0]), lim[1]);
      note(t, text + " is outside [" + lim[0] + ", " + lim[1] + "]: set to " + c);
      v = c;
      setValue.call(t, String(c));
    } else if (text !== t.value) {
      setValue.call(t, text);
    }
    passing = true;
    try { t.dispatchEvent(new Event("input", {bubbles: true})); } finally { passing = false; }
  };
  window.addEventListener("input", (e) => {
    const t = e.target;
    if (passing || !isBox(t)) return;
    e.stopImmediatePropagation();  // React never sees the half-typed number
    t.dataset.jtHeld = "1";
    clearTimeout(timers.get(t));
    timers.set(t, setTimeout(() => commit(t), PAUSE));
  }, true);
  window.addEventListener("keydown", (e) => {
    if (e.key === "Enter" && isBox(e.target)) commit(e.target);
  }, true);
  window.addEventListener("blur", (e) => { if (isBox(e.target)) commit(e.target); }, true);
})();""".replace("__PAUSE_MS__", str(PAUSE_MS))


def hold_typed_numbers(client: viser.ClientHandle) -> None:
    """Send the page the script that commits a number box's text whole (Enter, blur, pause)."""
    client._websock_connection.queue_message(
        _messages.RunJavascriptMessage(source=NUMBER_TYPING_JS)
    )
