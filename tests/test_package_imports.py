"""The package uses foamlib's public API only (issue 12: ``_case.py`` imported foamlib's
private parser, ``foamlib._files._parsing``).

Reference: the import statements of every module, read with :mod:`ast` (no import of the
package is needed), against foamlib's public names (``foamlib.__all__``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import foamlib
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "src" / "foamfiber"
MODULES = sorted(PACKAGE.rglob("*.py"))


def _foamlib_imports(path: Path) -> list[tuple[int, str, str]]:
    """(line, module, name) of every ``foamlib`` import in a module."""
    found: list[tuple[int, str, str]] = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names if a.name.split(".")[0] == "foamlib"]
            found += [(node.lineno, n, "") for n in names]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "foamlib":
            found += [(node.lineno, node.module or "", a.name) for a in node.names]
    return found


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_only_public_foamlib_names(path: Path) -> None:
    public = set(foamlib.__all__)
    for line, module, name in _foamlib_imports(path):
        assert module == "foamlib", f"{path.name}:{line} imports from a foamlib submodule: {module}"
        assert name == "" or name in public, f"{path.name}:{line}: foamlib.{name} is not public"


def test_the_check_sees_a_private_import(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("from foamlib._files._parsing import Parsed\nimport foamlib\n")
    assert _foamlib_imports(bad) == [(1, "foamlib._files._parsing", "Parsed"), (2, "foamlib", "")]


def _package_imports(path: Path) -> set[str]:
    """The package's modules a module imports, at its top or inside a function."""
    rel = path.relative_to(PACKAGE).with_suffix("")
    here = ["foamfiber", *rel.parts[:-1]]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.ImportFrom):
            base = here[: len(here) - node.level + 1] if node.level else []
            module = ".".join([*base, node.module] if node.module else base)
            if module.split(".")[0] == "foamfiber":
                found.add(module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "foamfiber"}
    return found


def test_no_import_cycles() -> None:
    """No module of the package imports, directly or through others, a module that imports
    it (issue 20: _case -> _validate -> _run -> _validate was broken by function-local
    imports). The package itself (``foamfiber``) and its public re-exports are left out."""
    graph: dict[str, set[str]] = {}
    for path in MODULES:
        name = ".".join(["foamfiber", *path.relative_to(PACKAGE).with_suffix("").parts])
        name = name.removesuffix(".__init__")
        graph[name] = {m for m in _package_imports(path) if m not in ("foamfiber", name)}
    cycles: list[list[str]] = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                cycles.append([*stack[stack.index(v):], v])
            elif v in graph and not state.get(v):
                visit(v)
        stack.pop()
        state[u] = 2

    for u in sorted(graph):
        if not state.get(u):
            visit(u)
    assert not cycles, [" -> ".join(c) for c in cycles]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_every_public_name_in_all(path: Path) -> None:
    """Every module has ``__all__`` and lists in it every public class and function it
    defines (mypy --strict's no-implicit-reexport reads it)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    listed: list[str] | None = None
    public: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            assert isinstance(node.value, ast.List)
            listed = [e.value for e in node.value.elts if isinstance(e, ast.Constant)]
        elif isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_"):
            public.append(node.name)
    assert listed is not None, f"{path.name} has no __all__"
    assert not [n for n in public if n not in listed], f"{path.name}: not in __all__"
