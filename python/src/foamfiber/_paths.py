"""Case folders: the one definition of what a case path is (no other module of the package).

Imported by :mod:`foamfiber._case`, :mod:`foamfiber._validate` and
:mod:`foamfiber._run` alike, so that none of them imports another for it.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CaseNotFoundError", "case_path", "expand_user"]


class CaseNotFoundError(FileNotFoundError):
    """The folder is not an OpenFOAM case (no ``system/controlDict``)."""


def expand_user(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` with a leading ``~`` or ``~user`` expanded, as a shell does.

    Only a path that starts with ``~`` is expanded: ``./~nobody`` is the folder
    ``~nobody`` here (``Path("./~nobody").expanduser()`` would give nobody's home,
    as ``Path`` drops the ``./`` first).
    """
    text = os.fspath(path)
    return Path(os.path.expanduser(text) if text.startswith("~") else text)


def case_path(case: str | os.PathLike[str]) -> Path:
    """Return the resolved path of a case folder; :class:`CaseNotFoundError` if it is not one."""
    path = expand_user(case).resolve()
    if not path.is_dir():
        raise CaseNotFoundError(f"{path}: no such case folder")
    if not (path / "system" / "controlDict").is_file():
        raise CaseNotFoundError(f"{path}: not an OpenFOAM case (no system/controlDict)")
    return path

