"""Display names from untrusted input, and text made safe where it is shown.

One check at the boundary (:func:`clean_name`): the type and raw length first, before any
processing; then Unicode NFKC, whitespace collapsed; then a small safe character set —
letters, combining marks, digits, spaces and ``.'-`` — starting with a letter or a digit,
every letter from one script (Japanese and Korean names may mix their scripts with Han),
nothing invisible. A name that passes cannot carry markup or a spreadsheet formula, and a
Cyrillic "Аda" cannot pose as a Latin "Ada".

Everything shown is escaped anyway (:func:`markdown_text`, :func:`csv_cell`), so a name
stored before these rules, or text from anywhere else, renders as plain text.
"""

from __future__ import annotations

import unicodedata

MAX_NAME = 40  # characters of a cleaned name
MAX_RAW = 200  # characters accepted before any processing (spaces the form may add)
PUNCTUATION = frozenset(" .'-")
MAX_MARKS = 2  # combining marks on one letter (no towers of accents)
# Letters (category Lo) that render as nothing: Hangul fillers.
BLANK_LETTERS = frozenset("\u115f\u1160\u3164\uffa0")
# Scripts that one person's name may combine.
_COMPATIBLE = ({"CJK", "HIRAGANA", "KATAKANA"}, {"CJK", "HANGUL"})
_LINK_PUNCTUATION = frozenset(".:/@")  # what autolinks (www.x.org, http://, a@b.c) need
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\n")


def _script(ch: str) -> str:
    """The script of a letter, from its Unicode name (``"LATIN SMALL LETTER A"``: LATIN)."""
    name = unicodedata.name(ch, "")
    word = name.split(" ", 1)[0]
    if word.startswith("CJK"):
        return "CJK"
    if word in ("HALFWIDTH", "FULLWIDTH") and " " in name:  # NFKC leaves few; be safe
        return name.split(" ", 2)[1]
    return word


def clean_name(raw: object) -> str:
    """A display name, or ``ValueError`` with a message for the student (never echoing it)."""
    if not isinstance(raw, str):
        raise ValueError("the name must be text")
    if len(raw) > MAX_RAW:
        raise ValueError(f"enter a name of 1 to {MAX_NAME} characters")
    name = " ".join(unicodedata.normalize("NFKC", raw).split())
    if not name or len(name) > MAX_NAME:
        raise ValueError(f"enter a name of 1 to {MAX_NAME} characters")
    scripts: set[str] = set()
    marks = 0  # combining marks in a row (at most MAX_MARKS, and only after a letter)
    for k, ch in enumerate(name):
        category = unicodedata.category(ch)
        if ch in BLANK_LETTERS:
            raise ValueError("the name has an invisible character")
        if category in ("Mn", "Mc"):
            marks += 1
            if marks > MAX_MARKS or not unicodedata.category(name[k - marks]).startswith("L"):
                raise ValueError("too many accents on one letter")
            continue
        marks = 0
        if category.startswith("L"):
            scripts.add(_script(ch))
        elif category == "Nd" or ch in PUNCTUATION:
            pass
        elif category in ("Cf", "Cc", "Zs", "Zl", "Zp", "Co", "Cn", "Cs", "Me"):
            raise ValueError("the name has an invisible character")
        else:
            raise ValueError("use only letters, digits, spaces and . ' - in a name")
    first = unicodedata.category(name[0])
    if not (first.startswith("L") or first == "Nd"):
        raise ValueError("start the name with a letter or a digit")
    if len(scripts) > 1 and not any(scripts <= group for group in _COMPATIBLE):
        raise ValueError("write the name in one alphabet (no mixed scripts)")
    return name


def markdown_text(text: object) -> str:
    """Text shown literally in viser's markdown (which also renders HTML): every character
    but letters, digits, spaces, ``-`` and ``'`` becomes a numeric character reference, so
    no tag, link, image, emphasis or table cell boundary can come from it, and a
    zero-width space before ``. : / @`` keeps viser from turning ``www.x.org`` or
    ``http://…`` into a link; line breaks become spaces."""
    out = []
    for ch in " ".join(str(text).split()):
        if ch in " -'" or ch.isalnum() and unicodedata.category(ch) not in ("Cf", "Co", "Cn"):
            out.append(ch)
        else:
            if ch in _LINK_PUNCTUATION:  # a zero-width space first: no autolink spans it
                out.append("&#8203;")
            out.append(f"&#{ord(ch)};")
    return "".join(out)


def csv_cell(value: object) -> object:
    """A CSV cell a spreadsheet shows as text: a string starting like a formula
    (``= + - @``, tab, CR) gets a leading apostrophe; other values pass unchanged."""
    if isinstance(value, str) and value.startswith(_FORMULA_START):
        return "'" + value
    return value
