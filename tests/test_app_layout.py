"""The app's layout: no import circle, and viser's private API only in app/viser_internals/."""

from __future__ import annotations

import ast
from pathlib import Path

import jacobian_tutor.app

APP = Path(jacobian_tutor.app.__file__).resolve().parent
PACKAGE = "jacobian_tutor.app"
INTERNALS = APP / "viser_internals"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(APP).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([PACKAGE, *parts])


def app_files() -> list[Path]:
    return sorted(APP.rglob("*.py"))


def imports_of(path: Path) -> set[str]:
    """The app modules ``path`` imports, anywhere in it (a function-level import counts:
    it closes a circle as surely, only later), ``TYPE_CHECKING`` blocks left out."""
    tree = ast.parse(path.read_text())
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped |= {id(n) for b in node.body for n in ast.walk(b)}
    names = {module_name(p) for p in app_files()}
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found |= {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in found if m in names and m != module_name(path)}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected group of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_circle():
    assert cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]


def test_app_has_no_import_circle():
    """Module-level and function-level imports between app modules form no circle (a
    package's ``__init__`` importing its own submodules is left out: that is no circle)."""
    graph = {}
    for path in app_files():
        name = module_name(path)
        graph[name] = {
            m for m in imports_of(path) if not (path.name == "__init__.py" and m.startswith(name))
        }
    assert cycles(graph) == []


def private_uses(path: Path) -> list[str]:
    """``x._name`` on anything but ``self`` / ``cls``, ``getattr(x, "_name")``, and imports
    of viser's private modules or names."""
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            own = isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")
            if not own and not node.attr.startswith("__"):
                found.append(ast.unparse(node))
        elif isinstance(node, ast.Call) and ast.unparse(node.func) in ("getattr", "setattr"):
            args = node.args
            if len(args) > 1 and isinstance(args[1], ast.Constant):
                if str(args[1].value).startswith("_"):
                    found.append(ast.unparse(node))
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("viser"):
            if "._" in f".{node.module}" or any(a.name.startswith("_") for a in node.names):
                found.append(ast.unparse(node))
        elif isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.startswith("viser.")]
    return found


def test_viser_private_api_only_in_viser_internals():
    """Outside app/viser_internals/ the app uses viser's public API only."""
    outside = {
        str(p.relative_to(APP)): uses
        for p in app_files()
        if INTERNALS not in p.parents and (uses := private_uses(p))
    }
    assert outside == {}
    inside = [p for p in INTERNALS.glob("*.py") if private_uses(p)]
    assert len(inside) >= 5  # the check sees them where they are (wire, guard, serve, …)


def test_one_patch_of_websockets_serve():
    """Only app/viser_internals/serve.py replaces a ``serve`` (websockets' or viser's)."""
    patching = []
    for path in app_files():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Assign | ast.AnnAssign):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                text = " ".join(ast.unparse(t) for t in targets)
                if "websockets" in text or text.endswith(".serve"):
                    patching.append(str(path.relative_to(APP)))
    assert patching == ["viser_internals/serve.py"]
