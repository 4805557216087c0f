"""Validation of a case by the C++ cloud itself (``checkFiberCloud``, the rules' one home).

``checkFiberCloud -case CASE`` runs the cloud's constructor (with the placement
when there is a mesh) and prints ``checkFiberCloud: error|warning|ok: ...``
lines. Python checks only what the solver cannot see: a case path OpenFOAM's
argument parser mangles (white space, quotes).
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Mapping, Sequence

from foamfiber._apps import environment, fatal_reason, find_application
from foamfiber._paths import case_path

__all__ = ["CHECKER", "InvalidParameterError", "check", "validate_case"]

#: The checking application (I1 of issue 12)
CHECKER = "checkFiberCloud"
_PREFIX = f"{CHECKER}: "
_BAD_PATH_CHARACTERS = " \t\n\"'"


class InvalidParameterError(ValueError):
    """Case parameters are invalid: ``problems``, one line each naming entry and allowed values."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


def check(
    case: str | os.PathLike[str],
    *,
    env: Mapping[str, str] | None = None,
    args: Sequence[str] = (),
) -> tuple[list[str], list[str], str]:
    """Run ``checkFiberCloud`` on a case and return what it said.

    Parameters
    ----------
    case
        Case folder.
    env
        Environment (see :func:`foamfiber.run_application`).
    args
        Further arguments, e.g. ``["-writeInitialState"]``.

    Returns
    -------
    errors, warnings : list of str
        The messages without their prefix, one line each.
    summary : str
        The ``ok:`` line (empty when there is none).

    Raises
    ------
    InvalidParameterError
        If the case path cannot be passed to OpenFOAM.
    OpenFOAMNotFoundError, SolverNotBuiltError
        If OpenFOAM or the checker is missing.

    """
    root = case_path(case)
    bad = sorted({c for c in str(root) if c in _BAD_PATH_CHARACTERS})
    if bad:
        raise InvalidParameterError(
            [
                f"{root}: the case path contains {' and '.join(map(repr, bad))}, which "
                "OpenFOAM's argument parser drops (it would read another folder); move or "
                "rename the case"
            ]
        )
    environ = environment(env)
    exe = find_application(CHECKER, environ)
    proc = subprocess.run(
        [exe, "-case", str(root), *args],
        env=environ,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        errors="replace",
        check=False,
    )
    errors: list[str] = []
    warnings: list[str] = []
    summary = ""
    for line in proc.stdout.splitlines():
        kind, sep, message = line.removeprefix(_PREFIX).partition(": ")
        if not line.startswith(_PREFIX) or not sep:
            continue
        if kind == "error":
            errors.append(message.strip())
        elif kind == "warning":
            warnings.append(message.strip())
        elif kind == "ok":
            summary = message.strip()
    if proc.returncode != 0 and not errors:
        lines = (proc.stdout + proc.stderr).splitlines()
        reason = fatal_reason(lines) or (lines[-1].strip() if lines else "no output")
        errors.append(f"{CHECKER} failed (exit code {proc.returncode}): {reason}")
    return errors, warnings, summary


def validate_case(
    case: str | os.PathLike[str], *, env: Mapping[str, str] | None = None
) -> list[str]:
    """Check a case as fiberIcoFoam will read it (``checkFiberCloud``).

    Parameters
    ----------
    case
        Case folder.
    env
        Environment (see :func:`foamfiber.run_application`).

    Returns
    -------
    list of str
        The warnings, one line each (the case is valid).

    Raises
    ------
    InvalidParameterError
        Listing the checker's errors (its ``problems``), one line each.
    CaseNotFoundError, OpenFOAMNotFoundError, SolverNotBuiltError
        If the case, OpenFOAM or ``checkFiberCloud`` is missing.

    """
    errors, warnings, _ = check(case, env=env)
    if errors:
        raise InvalidParameterError(errors)
    return warnings
