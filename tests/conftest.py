"""Shared fixtures and skip rules for the foamfiber test suite.

Tests that need OpenFOAM or the project's build are marked ``openfoam`` or
``solver``; they skip with the reason when that is absent. ``./Allsetup --test``
sets ``FOAMFIBER_REQUIRE_BUILD=1``, which turns those skips into failures so that
CI can never pass by skipping the solver tests.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
APPBIN = ROOT / "platforms" / "linux64GccDPInt32Opt" / "bin"
DEBIAN_OPENFOAM = Path("/usr/share/openfoam")
SOURCE_TREE = ROOT / "ThirdParty" / "openfoam-OpenFOAM-v1912.200626"


def _runtime_environment() -> dict[str, str]:
    """Return os.environ with etc/bashrc sourced (the one definition of it)."""
    out = subprocess.run(
        ["bash", "-c", f". '{ROOT / 'etc' / 'bashrc'}' && env -0"],
        check=True,
        capture_output=True,
    ).stdout
    env = {}
    for item in out.split(b"\0"):
        if b"=" in item:
            key, _, value = item.partition(b"=")
            env[key.decode()] = value.decode()
    return env


def _require(ok: bool, reason: str) -> None:
    if ok:
        return
    if os.environ.get("FOAMFIBER_REQUIRE_BUILD") == "1":
        pytest.fail(f"{reason} (FOAMFIBER_REQUIRE_BUILD=1: a skip is a failure here)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def foam_env() -> dict[str, str]:
    """Run-time environment of etc/bashrc: Debian's OpenFOAM plus the project's build."""
    return _runtime_environment()


def pytest_runtest_setup(item: pytest.Item) -> None:
    if item.get_closest_marker("openfoam") or item.get_closest_marker("solver"):
        _require(
            shutil.which("blockMesh") is not None and DEBIAN_OPENFOAM.is_dir(),
            "Debian's OpenFOAM v1912 is not installed (run ./Allsetup)",
        )
    if item.get_closest_marker("solver"):
        for app in ("fiberIcoFoam", "checkFiberCloud"):  # the solver and its checker
            _require(
                (APPBIN / app).is_file(),
                f"the project is not built: no {APPBIN / app} (run ./Allwmake)",
            )


@pytest.fixture()
def stock_cavity(tmp_path: Path) -> Path:
    """A copy of OpenFOAM's icoFoam cavity tutorial in a temporary folder."""
    src = SOURCE_TREE / "tutorials" / "incompressible" / "icoFoam" / "cavity" / "cavity"
    _require(src.is_dir(), f"OpenFOAM source tree tutorials missing: {src} (run ./Allsetup)")
    dst = tmp_path / "cavity"
    shutil.copytree(src, dst)
    return dst
