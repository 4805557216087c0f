"""``mypy --strict`` on the package (python/src/foamfiber), as the project standard asks.

Reference: mypy itself, at the version of python/requirements-lock.txt (checked here in the
project's venv: a newer mypy's new opinions are a lock refresh, not a surprise), with the
configuration of python/pyproject.toml
(``[tool.mypy] strict = true``; tqdm and meshio ship no types and are
``ignore_missing_imports``; numpy, foamlib and pyvista ship theirs).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_package_passes_mypy_strict(tmp_path: Path) -> None:
    if importlib.util.find_spec("mypy") is None:
        pytest.skip("mypy is not installed (pip install -e 'python[dev]')")
    if Path(sys.prefix).resolve() == (ROOT / ".venv").resolve():
        lock = (ROOT / "python" / "requirements-lock.txt").read_text()
        locked = re.search(r"^mypy==(\S+)", lock, re.MULTILINE)
        assert locked, "mypy is not pinned in python/requirements-lock.txt"
        assert importlib.metadata.version("mypy") == locked.group(1)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--config-file",
            str(ROOT / "python" / "pyproject.toml"),
            "--cache-dir",
            str(tmp_path / "mypy_cache"),
            "--strict",
            str(ROOT / "python" / "src" / "foamfiber"),
        ],
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
    )
    errors = [ln for ln in proc.stdout.splitlines() if ": error:" in ln]
    assert proc.returncode == 0, "\n".join(errors[:40] or [proc.stdout, proc.stderr])
