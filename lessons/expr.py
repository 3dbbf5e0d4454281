"""A safe reader for the math a student types, e.g. ``-l1*sin(θ1) - l2*sin(θ1+θ2)``.

The text is untrusted. It is never given to ``eval``/``exec``/``compile`` or sympy: it is
parsed by :func:`ast.parse` (after cheap textual limits on length and bracket depth) and the
tree is walked with a strict whitelist of numbers, names, ``+ - * / **`` and a few functions
called by bare name. Evaluation uses numpy float64 only, so no giant integers are ever built.

Where an answer is a list of plain numbers (a computed vector), :func:`parse_vector` reads
it without any expression at all.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobian_tutor.lessons.errors import InputError

MAX_LENGTH = 500
MAX_NODES = 200
MAX_DEPTH = 40
MAX_BRACKET_DEPTH = 20
MAX_EXPONENT = 10.0
NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
"""A plain decimal number, e.g. ``-0.25``, ``.5``, ``1e-3`` (no ``inf``, ``nan`` or hex)."""

FUNCTIONS: dict[str, Any] = {
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "sqrt": np.sqrt,
    "abs": np.abs,
    "exp": np.exp,
}
CONSTANTS: dict[str, float] = {"pi": float(np.pi)}
# Student spelling -> canonical variable name (θ and subscripts are normalised to ASCII first).
DEFAULT_VARIABLES: dict[str, str] = {
    **{f"{a}{i}": f"theta{i}" for a in ("theta", "t", "q", "th") for i in (1, 2)},
    **{f"{a}{i}": f"l{i}" for a in ("l", "L") for i in (1, 2)},
}
_BINARY = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply,
           ast.Div: np.true_divide, ast.Pow: np.power}  # fmt: skip
_UNARY = {ast.UAdd: np.positive, ast.USub: np.negative}
_OPERATOR_TEXT = {ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.BitXor: "^",
                  ast.BitAnd: "&", ast.BitOr: "|", ast.LShift: "<<", ast.RShift: ">>",
                  ast.Not: "not", ast.Invert: "~"}  # fmt: skip
_FORBIDDEN = {
    ast.Attribute: "attribute access with '.' is",
    ast.Subscript: "indexing with [ ] is",
    ast.Lambda: "lambda is",
    ast.IfExp: "'if ... else' is",
    ast.Compare: "comparisons are",
    ast.BoolOp: "'and'/'or' are",
    ast.NamedExpr: "':=' is",
    ast.Starred: "'*' unpacking is",
    ast.JoinedStr: "text in quotes is",
    **dict.fromkeys((ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp), "loops are"),
    **dict.fromkeys((ast.List, ast.Tuple, ast.Set, ast.Dict), "lists, tuples and sets are"),
}
_REPLACEMENTS = {"−": "-", "–": "-", "·": "*", "⋅": "*", "×": "*", "∗": "*", "÷": "/",
                 "^": "**", "π": "pi", "θ": "theta", "₁": "1", "₂": "2", "²": "**2",
                 "³": "**3", "\t": " ", "\n": " ", "\r": " "}  # fmt: skip


class ExpressionError(InputError):
    """A typed expression was rejected; the message is plain language for the student."""


@dataclass(frozen=True, eq=False)
class Expression:
    """A validated expression, ready to evaluate.

    Attributes:
        text: The text as the student typed it.
        tree: The validated tree; names are canonical and every number is a float.
        names: Canonical variable names used, e.g. ``{"theta1", "l1"}``.
    """

    text: str
    tree: ast.Expression
    names: frozenset[str]

    def evaluate(self, env: Mapping[str, NDArray[np.float64] | float]) -> NDArray[np.float64]:
        """Evaluates the expression elementwise over numpy arrays (broadcast together).

        Division by zero or a domain error (``sqrt(-1)``) gives ``inf``/``nan``, never raises.

        Args:
            env: A value (float or array) for each name in :attr:`names`.

        Returns:
            A float64 array of the broadcast shape of the values used (0-d if none).

        Raises:
            KeyError: A variable used by the expression has no value in ``env``.
        """
        missing = self.names - env.keys()
        if missing:
            raise KeyError(f"no value given for {sorted(missing)}")
        with np.errstate(all="ignore"):
            return np.asarray(_evaluate(self.tree.body, env), dtype=np.float64)


def parse(text: str, variables: Mapping[str, str] | None = None) -> Expression:
    """Parses and validates a student's expression.

    Args:
        text: Untrusted text, e.g. ``"l2*cos(t1+t2)"``; ``^``, ``·``, ``×``, ``−``, ``π``,
            ``θ1`` and ``θ₁`` are accepted.
        variables: Allowed spellings mapped to canonical names; defaults to
            :data:`DEFAULT_VARIABLES` (θ1, θ2, l1, l2 and aliases). ``pi`` is always allowed.

    Returns:
        The validated :class:`Expression`.

    Raises:
        ExpressionError: With a plain-language reason when the text is not accepted.
    """
    variables = DEFAULT_VARIABLES if variables is None else variables
    if not isinstance(text, str):
        raise ExpressionError(f"the answer must be text, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"the expression is too long ({len(text)} > {MAX_LENGTH} characters)")
    source = text
    for old, new in _REPLACEMENTS.items():
        source = source.replace(old, new)
    source = source.strip()
    if not source:
        raise ExpressionError("the expression is empty")
    for char in source:
        if not (char.isascii() and char.isprintable()):
            raise ExpressionError(f"the character {char!r} is not allowed")
    depth = 0
    for char in source:
        depth += (char in "([{") - (char in ")]}")
        if depth > MAX_BRACKET_DEPTH:
            raise ExpressionError(f"too many nested brackets (at most {MAX_BRACKET_DEPTH})")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as err:
        where = (
            f" near position {err.offset}: '{source[err.offset - 1 :][:20]}'" if err.offset else ""
        )
        raise ExpressionError(
            f"could not read the expression{where} (check the brackets, and write * for "
            "multiplication)"
        ) from None
    except (ValueError, RecursionError, MemoryError):
        raise ExpressionError("could not read the expression") from None
    if sum(1 for _ in ast.walk(tree)) > MAX_NODES:
        raise ExpressionError(f"the expression is too big (more than {MAX_NODES} parts)")
    names: set[str] = set()
    _validate(tree.body, variables, names, 0)
    return Expression(text=text, tree=tree, names=frozenset(names))


def _validate(node: ast.AST, variables: Mapping[str, str], names: set[str], depth: int) -> None:
    """Checks ``node`` against the whitelist, canonicalising names and numbers in place."""
    if depth > MAX_DEPTH:
        raise ExpressionError(f"the expression is nested too deeply (at most {MAX_DEPTH} levels)")
    if isinstance(node, ast.Constant):
        value = node.value
        if type(value) not in (int, float) or not isinstance(value, int | float):
            kind = "text in quotes" if isinstance(value, str | bytes) else repr(value)
            raise ExpressionError(f"{kind} is not allowed; only real numbers")
        try:
            node.value = float(value)
        except OverflowError:
            raise ExpressionError("a number is too large") from None
        if not np.isfinite(node.value):
            raise ExpressionError("a number is too large")
    elif isinstance(node, ast.Name):
        if node.id in FUNCTIONS:
            raise ExpressionError(f"'{node.id}' is a function; write {node.id}(...)")
        if node.id not in CONSTANTS:
            if node.id not in variables:
                allowed = ", ".join([*dict.fromkeys(variables.values()), *CONSTANTS])
                raise ExpressionError(f"unknown name '{node.id}'; use {allowed}")
            node.id = variables[node.id]
            names.add(node.id)
    elif isinstance(node, ast.UnaryOp | ast.BinOp) and type(node.op) in _OPERATOR_TEXT:
        op = _OPERATOR_TEXT[type(node.op)]
        raise ExpressionError(f"the operator '{op}' is not allowed; use + - * / ^")
    elif isinstance(node, ast.UnaryOp):
        _validate(node.operand, variables, names, depth + 1)
    elif isinstance(node, ast.BinOp):
        _validate(node.left, variables, names, depth + 1)
        _validate(node.right, variables, names, depth + 1)
        if isinstance(node.op, ast.Pow) and not any(
            isinstance(n, ast.Name) and n.id not in CONSTANTS for n in ast.walk(node.right)
        ):
            with np.errstate(all="ignore"):
                exponent = float(_evaluate(node.right, {}))
            if not abs(exponent) <= MAX_EXPONENT:
                raise ExpressionError(f"an exponent is too large (at most {MAX_EXPONENT:g})")
    elif isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise ExpressionError(
                "this call is not allowed; call functions by name, e.g. sin(theta1)"
            )
        if node.func.id not in FUNCTIONS:
            known = ", ".join(FUNCTIONS)
            raise ExpressionError(f"unknown function '{node.func.id}'; use {known}")
        if node.keywords:
            raise ExpressionError("keyword arguments (name=value) are not allowed")
        if len(node.args) != 1:
            raise ExpressionError(f"{node.func.id} takes exactly one argument")
        _validate(node.args[0], variables, names, depth + 1)
    else:
        what = _FORBIDDEN.get(type(node), f"this kind of expression ({type(node).__name__}) is")
        raise ExpressionError(f"{what} not allowed")


def _evaluate(node: ast.AST, env: Mapping[str, Any]) -> Any:
    """Evaluates a validated node with numpy (call inside ``np.errstate``)."""
    if isinstance(node, ast.Constant):
        return np.float64(node.value)  # type: ignore[arg-type]  # a float after _validate
    if isinstance(node, ast.Name):
        return CONSTANTS[node.id] if node.id in CONSTANTS else np.asarray(env[node.id], float)
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_evaluate(node.operand, env))
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_evaluate(node.left, env), _evaluate(node.right, env))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        return FUNCTIONS[node.func.id](_evaluate(node.args[0], env))
    raise TypeError(f"unvalidated node {type(node).__name__}")  # unreachable after parse()


def numbers_text(text: object) -> str:
    """Typed numbers as text to split: at most :data:`MAX_LENGTH` characters, the
    typographic minus ``−`` read as ``-``, outer white space removed.

    Raises:
        InputError: ``text`` is not text, or is too long.
    """
    if not isinstance(text, str) or len(text) > MAX_LENGTH:
        raise InputError(f"type the numbers as text (at most {MAX_LENGTH} characters)")
    return text.replace("−", "-").strip()


def parse_vector(text: str, n: int) -> NDArray[np.float64]:
    """Read ``n`` plain numbers separated by commas, semicolons or spaces (brackets allowed).

    Every token must match :data:`NUMBER` in full; nothing is evaluated.

    Returns:
        The numbers, shape ``(n,)``.

    Raises:
        InputError: With a plain-language reason.
    """
    cleaned = numbers_text(text).strip("[]()")
    tokens = [t for t in re.split(r"[,;\s]+", cleaned) if t]
    bad = [t for t in tokens if not NUMBER.fullmatch(t)]
    if bad:
        raise InputError(f"'{bad[0]}' is not a plain number (write e.g. -0.25 or 1e-3)")
    if len(tokens) != n:
        raise InputError(f"expected {n} numbers, got {len(tokens)}")
    v = np.array([float(t) for t in tokens])  # (n,)
    if not np.all(np.isfinite(v)):
        raise InputError("the numbers must be finite")
    return v
