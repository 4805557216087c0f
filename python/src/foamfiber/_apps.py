"""Finding OpenFOAM and the project's applications, and reading their fatal errors.

The lowest layer of the runner (:mod:`foamfiber._run`) and the checker
(:mod:`foamfiber._validate`): it imports nothing of the package, so that neither
needs the other.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = [
    "PROJECT_APPLICATIONS",
    "OpenFOAMNotFoundError",
    "SolverNotBuiltError",
    "environment",
    "fatal_reason",
    "find_application",
]

#: Applications built by this project (``./Allwmake``)
PROJECT_APPLICATIONS = ("fiberIcoFoam", "checkFiberCloud")

_DEBIAN_OPENFOAM = Path("/usr/share/openfoam")


class OpenFOAMNotFoundError(RuntimeError):
    """OpenFOAM is not installed or its environment is not set (``etc/bashrc``)."""


class SolverNotBuiltError(OpenFOAMNotFoundError):
    """The application (for example ``fiberIcoFoam``) is not on ``PATH``."""


def environment(env: Mapping[str, str] | None) -> dict[str, str]:
    """Return ``env`` (default: this process's) with what Debian's OpenFOAM needs."""
    out = dict(os.environ if env is None else env)
    # Debian's binaries need only WM_PROJECT_DIR (for etc/controlDict)
    if "WM_PROJECT_DIR" not in out and _DEBIAN_OPENFOAM.is_dir():
        out["WM_PROJECT_DIR"] = str(_DEBIAN_OPENFOAM)
    return out


def find_application(app: str, env: Mapping[str, str]) -> str:
    """Path of an application, or the documented error."""
    path = env.get("PATH", "")
    if os.sep in app:
        if os.access(app, os.X_OK):
            return app
        raise SolverNotBuiltError(f"{app}: not an executable file")
    found = shutil.which(app, path=path)
    if found:
        return found
    if shutil.which("blockMesh", path=path) is None:
        raise OpenFOAMNotFoundError(
            f"OpenFOAM not found ('blockMesh' is not on PATH, needed for {app}): install "
            "Debian's openfoam and source foamfiber's etc/bashrc"
        )
    if app in PROJECT_APPLICATIONS:
        raise SolverNotBuiltError(
            f"{app} not found on PATH: the project is not built (run ./Allwmake) or "
            "foamfiber's etc/bashrc is not sourced"
        )
    raise SolverNotBuiltError(f"{app}: no such OpenFOAM application on PATH")


def fatal_reason(lines: Sequence[str]) -> str | None:
    """Return the first line of the message of the last FOAM FATAL (IO) ERROR."""
    for i in range(len(lines) - 1, -1, -1):
        if "FOAM FATAL" not in lines[i]:
            continue
        after = lines[i].split("FOAM FATAL", 1)[1].partition(":")[2].strip()
        if after:
            return after
        for line in lines[i + 1 :]:
            if line.strip():
                return line.strip()
        return None
    return None
