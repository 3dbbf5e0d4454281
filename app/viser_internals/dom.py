"""The JavaScript the page scripts share: find viser's input by its label, and type a value
into it the way React hears it.

viser 1.1.1 renders a text input as a Mantine ``TextInput`` whose ``<label>`` sits in a
``<p>`` two levels below the row (``flex``) that also holds the ``<input>``. Setting
``input.value`` directly is not seen by React; the native value setter plus an ``input``
event is, and viser then sends the value to the server like a typed one.

:data:`INPUT_JS` defines two functions, ``inputFor(label)`` (``[row, input]`` or
``[null, null]``) and ``typeInto(input, text)``; :mod:`app.viser_internals.navigation` and
:mod:`app.classroom.page` splice it into their scripts.
"""

from __future__ import annotations

__all__ = ["INPUT_JS"]

INPUT_JS = """
  const inputFor = (label) => {
    for (const el of document.querySelectorAll("label")) {
      if (el.textContent !== label) continue;
      const flex = el.closest("p") && el.closest("p").parentElement.parentElement;
      const input = flex && flex.querySelector("input");
      if (input) return [flex, input];
    }
    return [null, null];
  };
  const typeInto = (input, text) => {
    const set = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
    set.call(input, text);
    input.dispatchEvent(new Event("input", { bubbles: true }));
  };
"""
