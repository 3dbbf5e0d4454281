"""The concept check: multiple-choice items asked before the first lesson and after the
last, and the class's normalized learning gain.

The items live in one TOML file an instructor can edit (:data:`DEFAULT_FILE`, documented
in its header); :func:`load_check` reads and validates it and says which item is wrong
and why. Answers are stored as attempts (lesson :data:`PRE` or :data:`POST`, exercise the
item's id, passed = right), so the store needs nothing new. :func:`gains` computes, over
the students who answered both, the class averages (in %) and Hake's normalized gain

.. math:: g = (\\langle post \\rangle - \\langle pre \\rangle) / (100 - \\langle pre \\rangle)
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from jacobian_tutor.app.progress import Tried

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib
from jacobian_tutor.lessons.errors import InputError

DEFAULT_FILE = Path(__file__).with_name("concept_check.toml")
PREFIX = "concept-check/"
PRE, POST = PREFIX + "pre", PREFIX + "post"  # the "lessons" the answers are stored under
LETTERS = "ABCDEF"
_ID = re.compile(r"[a-z0-9][a-z0-9-]{0,39}")
MAX_TEXT = 400  # characters of a question or a choice


class ConceptCheckError(InputError):
    """The concept-check file cannot be used (the message says where and why)."""


@dataclass(frozen=True)
class Item:
    """One multiple-choice item: ``answer`` is the index of the right choice."""

    id: str
    idea: str
    question: str
    choices: tuple[str, ...]
    answer: int


@dataclass(frozen=True)
class ConceptCheck:
    """The items of a concept check, in the file's order."""

    title: str
    items: tuple[Item, ...]
    path: str = ""

    def item(self, item_id: str) -> Item | None:
        return next((i for i in self.items if i.id == item_id), None)


def _text(raw: dict[str, object], key: str, where: str) -> str:
    value = raw.get(key)
    if not isinstance(value, str) or not value.strip():
        raise ConceptCheckError(f"{where}: '{key}' must be a non-empty text")
    if len(value) > MAX_TEXT:
        raise ConceptCheckError(f"{where}: '{key}' is longer than {MAX_TEXT} characters")
    return " ".join(value.split())


def _item(raw: object, number: int, path: str) -> Item:
    where = f"{path}: item {number}"
    if not isinstance(raw, dict):
        raise ConceptCheckError(f"{where}: must be a table ([[item]])")
    unknown = set(raw) - {"id", "idea", "question", "choices", "answer"}
    if unknown:
        raise ConceptCheckError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    item_id = raw.get("id")
    if not isinstance(item_id, str) or not _ID.fullmatch(item_id):
        raise ConceptCheckError(
            f"{where}: 'id' must be 1 to 40 lowercase letters, digits or '-' (got {item_id!r})"
        )
    where = f"{path}: item {number} ({item_id})"
    choices = raw.get("choices")
    if not isinstance(choices, list) or not 2 <= len(choices) <= len(LETTERS):
        raise ConceptCheckError(f"{where}: 'choices' must be a list of 2 to {len(LETTERS)} texts")
    texts = tuple(
        _text({"choice": c}, "choice", f"{where}, choice {k + 1}") for k, c in enumerate(choices)
    )
    if len(set(texts)) != len(texts):
        raise ConceptCheckError(f"{where}: two choices are the same")
    answer = raw.get("answer")
    letters = LETTERS[: len(texts)]
    if not isinstance(answer, str) or answer.strip().upper() not in letters:
        raise ConceptCheckError(
            f"{where}: 'answer' must be one of {', '.join(letters)} (got {answer!r})"
        )
    return Item(
        item_id,
        _text(raw, "idea", where),
        _text(raw, "question", where),
        texts,
        letters.index(answer.strip().upper()),
    )


def load_check(path: str | Path = DEFAULT_FILE) -> ConceptCheck:
    """Read and validate a concept-check file; :class:`ConceptCheckError` says what is wrong."""
    try:
        raw = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConceptCheckError(
            f"--concept-check {path}: cannot read it ({exc.strerror or exc})"
        ) from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConceptCheckError(f"--concept-check {path}: not valid TOML ({exc})") from exc
    items = raw.get("item")
    if not isinstance(items, list) or not items:
        raise ConceptCheckError(f"{path}: no items (each starts with a line [[item]])")
    parsed = tuple(_item(r, k + 1, str(path)) for k, r in enumerate(items))
    seen: set[str] = set()
    for item in parsed:
        if item.id in seen:
            raise ConceptCheckError(f"{path}: the id {item.id!r} is used twice")
        seen.add(item.id)
    title = raw.get("title", "Concept check")
    if not isinstance(title, str) or not title.strip():
        raise ConceptCheckError(f"{path}: 'title' must be a non-empty text")
    return ConceptCheck(" ".join(title.split()), parsed, str(path))


@dataclass(frozen=True)
class ItemGain:
    """One item over the students who answered it before and after (``pre``/``post`` in %)."""

    item: Item
    pre: float
    post: float
    gain: float | None  # (post - pre) / (100 - pre); None when pre is 100


@dataclass(frozen=True)
class Gains:
    """The class's result: averages in % over the ``students`` who answered both times."""

    students: int
    pre: float
    post: float
    gain: float | None
    items: tuple[ItemGain, ...]
    pre_only: int  # students who answered only before (not counted above)


def normalized_gain(pre: float, post: float) -> float | None:
    """Hake's normalized gain of class averages in %: (post - pre) / (100 - pre)."""
    return None if pre >= 100.0 else (post - pre) / (100.0 - pre)


def first_answers(rows: Iterable[Tried], phase: str) -> dict[str, dict[str, bool]]:
    """``{student token: {item id: right}}`` for one phase, the first answer of each item."""
    out: dict[str, dict[str, bool]] = {}
    for r in rows:
        if r.lesson == phase:
            out.setdefault(r.token, {}).setdefault(r.exercise, r.passed)
    return out


def gains(check: ConceptCheck, rows: Iterable[Tried]) -> Gains:
    """The class's pre/post averages, ⟨g⟩ and the per-item table from stored answers;
    a student counts once they answered every item of both phases."""
    rows = list(rows)
    pre, post = first_answers(rows, PRE), first_answers(rows, POST)
    ids = {i.id for i in check.items}
    both = sorted(t for t in pre if t in post and ids <= set(pre[t]) and ids <= set(post[t]))
    n = len(both)

    def share(phase: dict[str, dict[str, bool]], item_ids: Iterable[str]) -> float:
        wanted = list(item_ids)
        if not n or not wanted:
            return 0.0
        right = sum(phase[t][i] for t in both for i in wanted)
        return 100.0 * right / (n * len(wanted))

    items = []
    for item in check.items:
        a, b = share(pre, [item.id]), share(post, [item.id])
        items.append(ItemGain(item, a, b, normalized_gain(a, b) if n else None))
    a, b = share(pre, ids), share(post, ids)
    pre_only = sum(1 for t in pre if t not in both)
    return Gains(n, a, b, normalized_gain(a, b) if n else None, tuple(items), pre_only)
