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
