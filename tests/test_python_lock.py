"""The Python environment is the locked one, and the tools' verdicts are the locked tools'.

``python/requirements-lock.txt`` pins every package ``./Allsetup`` installs (exact versions and
hashes, written by ``bin/refresh-python-lock``). These tests check the lock against its inputs
(python/pyproject.toml, python/requirements-lock.in), the running environment against the lock,
and run ruff at the locked version (mypy: tests/test_python_mypy.py).

Reference values: the files themselves (pyproject.toml's requirement names, the lock's pins) and
``importlib.metadata`` of the running interpreter, none of them produced by the code under test.
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "python" / "requirements-lock.txt"
LOCK_IN = ROOT / "python" / "requirements-lock.in"
PYPROJECT = ROOT / "python" / "pyproject.toml"


def _norm(name: str) -> str:
    """PEP 503 normalised distribution name."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _requirement_name(req: str) -> str:
    m = re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", req)
    assert m, req
    return _norm(m.group(1))


def _locked() -> dict[str, tuple[str, int]]:
    """Name -> (version, number of hashes) of every pin in the lock."""
    pins: dict[str, tuple[str, int]] = {}
    current = None
    for line in LOCK.read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)", line)
        if m:
            current = _norm(m.group(1))
            pins[current] = (m.group(2), 0)
        elif current and "--hash=sha256:" in line:
            v, n = pins[current]
            pins[current] = (v, n + 1)
    return pins


def _in_project_venv() -> bool:
    return Path(sys.prefix).resolve() == (ROOT / ".venv").resolve()


def _require_project_venv() -> None:
    if _in_project_venv():
        return
    reason = f"not the project's venv ({sys.prefix}; ./Allsetup makes {ROOT / '.venv'})"
    if os.environ.get("FOAMFIBER_REQUIRE_BUILD") == "1":
        pytest.fail(reason)
    pytest.skip(reason)


def test_lock_pins_every_requirement_with_hashes() -> None:
    project = tomllib.loads(PYPROJECT.read_text())["project"]
    wanted = [*project["dependencies"], *project["optional-dependencies"]["dev"]]
    wanted += [
        ln for ln in LOCK_IN.read_text().splitlines() if ln.strip() and not ln.startswith("#")
    ]
    pins = _locked()
    assert len(pins) >= len(wanted)
    for req in wanted:
        name = _requirement_name(req)
        assert name in pins, f"{req} (from the lock's inputs) is not pinned in {LOCK.name}"
    for name, (version, hashes) in pins.items():
        assert hashes >= 1, f"{name}=={version} has no hash in {LOCK.name}"


def test_environment_is_the_lock() -> None:
    """Every installed distribution is pinned, at its pinned version, and nothing is missing."""
    _require_project_venv()
    pins = _locked()
    installed = {
        _norm(d.metadata["Name"]): d.version
        for d in importlib.metadata.distributions()
        if _norm(d.metadata["Name"]) != "foamfiber"
    }
    extra = sorted(set(installed) - set(pins))
    missing = sorted(set(pins) - set(installed))
    wrong = sorted(f"{n} {installed[n]} (lock: {pins[n][0]})"
                   for n in set(pins) & set(installed) if installed[n] != pins[n][0])
    assert not extra, f"installed but not locked: {extra}"
    assert not missing, f"locked but not installed: {missing}"
    assert not wrong, f"installed at another version than locked: {wrong}"


def test_ruff_clean_at_the_locked_version() -> None:
    _require_project_venv()
    version = subprocess.run(
        [sys.executable, "-m", "ruff", "--version"], capture_output=True, text=True, check=True
    ).stdout.split()[-1]
    assert version == _locked()["ruff"][0]
    proc = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "--no-cache", "python", "tests", "benchmarks",
         "tutorials"],
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
