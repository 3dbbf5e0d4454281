"""Page scripts that keep a student's place: a new lesson opens at its top, a reload
returns a local student to the lesson and robot they were in.

viser 1.1.1 has no call to scroll the panel: the panel keeps its scroll position when its
elements change, so "Next lesson" (at the panel's end) and the instructor's "send everyone"
opened the new lesson scrolled to the bottom, its title and "What to do" off-screen.
:func:`top_script` waits until the new lesson's heading is in the page (its markdown is
mounted a few frames after the message arrives) and scrolls the panel to its top.

A reload is a new viser client: nothing of the old page is left on the server. For a local
single-user tutor (no class, no join form) the page keeps the place in ``sessionStorage``
(:func:`keep_place_script`, sent after each switch) and, on the next load, types it into a
hidden text input (:func:`offer_place_script`; viser sends it like any typed value; the
script reads the kept place as soon as it runs, before the first lesson's own keep-place
script, which follows it in the page's message stream, replaces it), as the
class join form offers its resume key (:mod:`app.classroom.page`). ``sessionStorage``
survives a reload of the tab, not the tab being closed. The place is never trusted: the
server checks the lesson and robot against what it offers (:mod:`app.place`).
"""

from __future__ import annotations

import json

from jacobian_tutor.app.viser_internals.dom import INPUT_JS

PLACE_LABEL = "Where you were"
PLACE_KEY = "jacobian-tutor-place"
NO_PLACE = "-"  # what the page types when it kept no place (the input can go)
TOP_WAIT_MS = 30_000  # give up scrolling if the heading never shows (a lesson switch ~10 s)

OFFER_JS = """(() => {
  const KEY = %(key)s, LABEL = %(label)s, NONE = %(none)s;
  if (window.__jacobianTutorPlace) return;
  window.__jacobianTutorPlace = true;
  // Read now: the first lesson's own keep-place script follows this one and would
  // overwrite the kept place before the input is shown (a reload then stayed in lesson 1).
  const kept = window.sessionStorage.getItem(KEY) || NONE;
%(input_js)s  let sent = false;
  const apply = () => {
    const [row, input] = inputFor(LABEL);
    if (row && row.parentElement.style.display !== "none") row.parentElement.style.display = "none";
    if (input && !sent) {
      sent = true;
      typeInto(input, kept);
    }
    if (sent && !input) observer.disconnect();  // the server removed it: done
  };
  const observer = new MutationObserver(apply);
  observer.observe(document.body, { childList: true, subtree: true });
  apply();
})();"""

TOP_JS = """(() => {
  const TITLE = %(title)s, until = Date.now() + %(wait)d;
  const shown = (el) => el.getClientRects().length > 0;
  const scroller = (el) => {
    for (let p = el.parentElement; p; p = p.parentElement) {
      const s = getComputedStyle(p);
      if (/(auto|scroll)/.test(s.overflowY) && p.scrollHeight > p.clientHeight + 1) return p;
    }
    return null;
  };
  const go = () => {
    const h = [...document.querySelectorAll("h2")].find(
      (e) => e.textContent.trim() === TITLE && shown(e));
    if (!h) {
      if (Date.now() < until) setTimeout(go, 100);
      return;
    }
    const box = scroller(h);
    if (box) {
      box.scrollTop = 0;
      const r = h.getBoundingClientRect(), b = box.getBoundingClientRect();
      if (r.top < b.top || r.bottom > b.bottom) box.scrollTop += r.top - b.top;
    }
    window.__jacobianTutorTop = TITLE;
  };
  go();
})();"""


def offer_place_script() -> str:
    """The script that types the tab's kept place (or :data:`NO_PLACE`) into the hidden
    input labelled :data:`PLACE_LABEL`, once."""
    return OFFER_JS % {
        "key": json.dumps(PLACE_KEY),
        "label": json.dumps(PLACE_LABEL),
        "none": json.dumps(NO_PLACE),
        "input_js": INPUT_JS,
    }


def place_text(lesson_id: str, robot: str) -> str:
    """The place as the page keeps it: ``lesson robot`` (ids have no spaces)."""
    return f"{lesson_id} {robot}"


def keep_place_script(lesson_id: str, robot: str) -> str:
    """The script that keeps the place in the tab's ``sessionStorage``."""
    text = json.dumps(place_text(lesson_id, robot))
    return f"window.sessionStorage.setItem({json.dumps(PLACE_KEY)}, {text});"


def top_script(title: str) -> str:
    """The script that scrolls the panel to the top of the lesson titled ``title`` once its
    heading is shown (for at most :data:`TOP_WAIT_MS`)."""
    return TOP_JS % {"title": json.dumps(title.strip()), "wait": TOP_WAIT_MS}
