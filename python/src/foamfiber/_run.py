"""Running OpenFOAM applications on a case, with a live progress bar.

The output goes to ``CASE/log.APP`` (and ``log_to``); ``Time = t`` lines move a
tqdm bar against ``endTime``. The application runs in its own session: an
interrupt reaches Python only, which sends it SIGTERM (fiberIcoFoam finishes
its step and write), drains its output into the log, kills it after
``stop_timeout`` and re-raises. Errors: :class:`OpenFOAMNotFoundError` (no
``blockMesh`` on ``PATH``), :class:`SolverNotBuiltError`, :class:`RunFailedError`.

In parallel (``np`` > 1, docs/parallel.md) an application runs as
``mpirun -np N APP -parallel`` on the decomposed case; :func:`run_case` with
``np`` decomposes (``decomposePar``), runs the solver so, and reconstructs
(``reconstructPar``, then ``reconstructFiberCloud`` for the fibre state).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from foamfiber._case import case_path, read_dictionary

__all__ = [
    "OpenFOAMNotFoundError",
    "RunFailedError",
    "RunResult",
    "SolverNotBuiltError",
    "has_mesh",
    "run_application",
    "run_case",
]

#: Applications built by this project (``./Allwmake``)
PROJECT_APPLICATIONS = ("fiberIcoFoam", "checkFiberCloud")

_TIME_LINE = re.compile(r"^Time = (\S+)\s*$")
_DEBIAN_OPENFOAM = Path("/usr/share/openfoam")


class OpenFOAMNotFoundError(RuntimeError):
    """OpenFOAM is not installed or its environment is not set (``etc/bashrc``)."""


class SolverNotBuiltError(OpenFOAMNotFoundError):
    """The application (for example ``fiberIcoFoam``) is not on ``PATH``."""


class RunFailedError(RuntimeError):
    """An application exited with a non-zero code (``app``, ``returncode``, ``log``, ``log_tail``).

    The message is one line: the first of OpenFOAM's FOAM FATAL ERROR if any.
    """

    def __init__(
        self, message: str, *, app: str, returncode: int, log: Path, log_tail: str
    ) -> None:
        super().__init__(message)
        self.app = app
        self.returncode = returncode
        self.log = log
        self.log_tail = log_tail


@dataclass(frozen=True)
class RunResult:
    """Outcome of one application run: its exit code, ``CASE/log.<app>``, last ``Time =`` [s]."""

    app: str
    returncode: int
    log: Path
    last_time: float | None


def has_mesh(case: str | os.PathLike[str]) -> bool:
    """Return whether a case has a mesh (``constant/polyMesh/faces``)."""
    mesh = Path(case) / "constant" / "polyMesh"
    return (mesh / "faces").is_file() or (mesh / "faces.gz").is_file()


def _environment(env: Mapping[str, str] | None) -> dict[str, str]:
    out = dict(os.environ if env is None else env)
    # Debian's binaries need only WM_PROJECT_DIR (for etc/controlDict)
    if "WM_PROJECT_DIR" not in out and _DEBIAN_OPENFOAM.is_dir():
        out["WM_PROJECT_DIR"] = str(_DEBIAN_OPENFOAM)
    return out


def _find(app: str, env: Mapping[str, str]) -> str:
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


def _fatal_reason(lines: Sequence[str]) -> str | None:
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


def run_application(
    case: str | os.PathLike[str],
    app: str | None = None,
    *,
    args: Sequence[str] = (),
    env: Mapping[str, str] | None = None,
    progress: bool = True,
    check: bool = True,
    validate: bool = True,
    log_to: TextIO | None = None,
    stop_timeout: float = 30.0,
    tail_lines: int = 20,
    np: int = 1,
) -> RunResult:
    """Run one OpenFOAM application on a case.

    Parameters
    ----------
    case
        Case folder.
    app
        The application (``blockMesh``, ``fiberIcoFoam``, ``postProcess``, ...);
        the ``application`` of ``system/controlDict`` when None.
    args
        Further arguments, e.g. ``["-func", "writeCellCentres"]``.
    env
        Environment; ``os.environ`` when None (``WM_PROJECT_DIR`` added if missing).
    progress
        Show a tqdm bar of simulated time on stderr (not with ``log_to``).
    check
        Raise :class:`RunFailedError` on a non-zero exit code.
    validate
        Check the case first (:func:`foamfiber.validate_case`) when ``app`` is
        the controlDict's application.
    log_to
        Also write every line of the log to this stream (e.g. ``sys.stdout``).
    stop_timeout
        Seconds [s] between SIGTERM and SIGKILL on KeyboardInterrupt.
    tail_lines
        Lines of the log kept in ``RunFailedError.log_tail``.
    np
        Number of processors: above 1, ``mpirun -np np APP -parallel`` on the
        decomposed case (``processor*`` folders from ``decomposePar``).

    Returns
    -------
    RunResult
        Exit code, log file, last simulated time.

    Raises
    ------
    CaseNotFoundError, OpenFOAMNotFoundError, SolverNotBuiltError
        If the case, OpenFOAM or the application is not there.
    InvalidParameterError
        If ``validate`` and the case is invalid.
    RunFailedError
        If ``check`` and the application fails.

    """
    from foamfiber._validate import validate_case

    root = case_path(case)
    control = read_dictionary(root / "system" / "controlDict")
    control_app = str(control.get("application", ""))
    name = app or control_app
    if not name:
        raise ValueError(f"{root}: no application given and none in system/controlDict")
    environ = _environment(env)
    exe = _find(name, environ)
    command = _command(exe, root, args, np, environ)
    if validate and Path(name).name == control_app:
        validate_case(root, env=environ)
    log = root / f"log.{Path(name).name}"
    try:
        start, end = float(control.get("startTime", 0)), float(control["endTime"])
        span: tuple[float, float] | None = (start, end)
    except (KeyError, TypeError, ValueError):
        span = None
    bar: Any = None
    last_time: float | None = None
    tail: list[str] = []

    def take(line: str) -> None:
        fh.write(line)
        if log_to is not None:
            log_to.write(line)
            log_to.flush()
        tail.append(line.rstrip("\n"))
        if len(tail) > 400:
            del tail[:200]

    with open(log, "w", encoding="utf-8", errors="replace") as fh:
        proc = subprocess.Popen(
            command,
            env=environ,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
            errors="replace",
            bufsize=1,
            start_new_session=True,  # a terminal's Ctrl-C reaches Python only
        )
        assert proc.stdout is not None
        try:
            for line in proc.stdout:
                take(line)
                m = _TIME_LINE.match(line)
                if m is None:
                    continue
                try:
                    last_time = float(m.group(1))
                except ValueError:
                    continue
                if progress and log_to is None and span is not None and span[1] > span[0]:
                    if bar is None:
                        bar = _bar(Path(name).name, span[1] - span[0])
                    done = min(max(last_time - span[0], 0.0), float(bar.total))
                    if done > bar.n:
                        bar.update(done - bar.n)
        except BaseException:
            _stop(proc, take, stop_timeout)
            raise
        finally:
            returncode = proc.wait()
            if bar is not None:
                bar.close()
    if check and returncode != 0:
        reason = _fatal_reason(tail) or (tail[-1].strip() if tail else "no output")
        raise RunFailedError(
            f"{Path(name).name} failed (exit code {returncode}) on {root}: {reason} (log: {log})",
            app=Path(name).name,
            returncode=returncode,
            log=log,
            log_tail="\n".join(tail[-tail_lines:]),
        )
    return RunResult(app=Path(name).name, returncode=returncode, log=log, last_time=last_time)


def _command(
    exe: str, root: Path, args: Sequence[str], np: int, env: Mapping[str, str]
) -> list[str]:
    """Return the command line of one run: the application, or mpirun of it on ``np``."""
    if np < 1:
        raise ValueError(f"np = {np}: the number of processors must be 1 or more")
    if np == 1:
        return [exe, "-case", str(root), *args]
    mpirun = shutil.which("mpirun", path=env.get("PATH", ""))
    if mpirun is None:
        raise OpenFOAMNotFoundError(
            "mpirun not found on PATH (Open MPI, which Debian's openfoam depends on)"
        )
    decomposed = len(list(root.glob("processor[0-9]*")))
    if decomposed != np:
        raise ValueError(
            f"{root}: {decomposed} processor folders for np = {np}: run decomposePar with "
            f"numberOfSubdomains {np} first (run_case(np=...) does)"
        )
    more = ["--oversubscribe"] if np > (os.cpu_count() or 1) else []
    return [mpirun, *more, "-np", str(np), exe, "-case", str(root), "-parallel", *args]


def _decompose_dict(root: Path, np: int) -> None:
    """Check (or write, when absent) ``system/decomposeParDict`` for ``np`` processors."""
    path = root / "system" / "decomposeParDict"
    if not path.is_file():
        # Slabs along x (simple): Debian's OpenFOAM ships scotch, metis and
        # kahip as stubs only
        path.write_text(
            "FoamFile { version 2.0; format ascii; class dictionary; "
            "object decomposeParDict; }\n"
            f"numberOfSubdomains {np};\nmethod simple;\n"
            f"simpleCoeffs {{ n ({np} 1 1); delta 0.001; }}\n"
        )
        return
    n = read_dictionary(path).get("numberOfSubdomains")
    if n != np:
        raise ValueError(
            f"{path}: numberOfSubdomains {n}, but np = {np}: make them agree "
            "(or remove the file: a simple decomposition in x is written)"
        )


def _bar(desc: str, total: float) -> Any:
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit="s",
        file=sys.stderr,
        mininterval=0.2 if sys.stderr.isatty() else 2.0,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.4g}/{total:.4g} s "
        "[{elapsed}<{remaining}]",
    )


def _stop(proc: subprocess.Popen[str], take: Callable[[str], None], timeout: float) -> None:
    """SIGTERM, drain the output (SIGKILL after ``timeout`` s), reap the process."""
    if proc.poll() is None:
        proc.terminate()
    try:
        rest, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        rest, _ = proc.communicate()
    except BaseException:  # a second interrupt while stopping: do not leave it running
        proc.kill()
        proc.wait()
        raise
    for line in (rest or "").splitlines(keepends=True):
        take(line)


def run_case(
    case: str | os.PathLike[str],
    *,
    env: Mapping[str, str] | None = None,
    progress: bool = True,
    log_to: TextIO | None = None,
    np: int = 1,
) -> list[RunResult]:
    """Run a case from start to end: ``0`` from ``0.orig``, blockMesh, the solver.

    The case is validated and the applications looked up before anything runs;
    ``0`` is restored from ``0.orig`` if missing, ``blockMesh`` runs if there is
    no mesh. With ``np`` > 1: ``decomposePar -force`` (``system/decomposeParDict``
    must have ``numberOfSubdomains np``; a simple decomposition in x is written
    when there is none), the solver under ``mpirun -np np ... -parallel`` and
    ``reconstructPar``, so that the case's time folders hold the results as after
    a serial run (with fibres, ``decomposeFiberCloud`` after ``decomposePar``
    and ``reconstructFiberCloud`` after ``reconstructPar``: the fibre states
    exactly, in the serial order, as a serial run writes them).
    Parameters and errors as :func:`run_application`; returns one
    :class:`RunResult` per application, in order.

    """
    from foamfiber._validate import validate_case

    root = case_path(case)
    environ = _environment(env)
    control_app = str(read_dictionary(root / "system" / "controlDict").get("application", ""))
    if not control_app:
        raise ValueError(f"{root}: system/controlDict has no application")
    if np < 1:
        raise ValueError(f"np = {np}: the number of processors must be 1 or more")
    apps = ([] if has_mesh(root) else ["blockMesh"]) + [control_app]
    # The fibre cloud decomposed and reconstructed exactly (decomposePar and
    # reconstructPar write it at the case's writePrecision, reconstructPar in
    # processor order): decomposeFiberCloud, reconstructFiberCloud
    fibres = (root / "constant" / "fiberCloudProperties").is_file()
    parallel = (
        ["decomposePar", "reconstructPar", "mpirun"]
        + (["decomposeFiberCloud", "reconstructFiberCloud"] if fibres else [])
        if np > 1
        else []
    )
    for a in apps + parallel:
        _find(a, environ)
    validate_case(root, env=environ)
    if np > 1:
        _decompose_dict(root, np)
        # v1912's decomposePar -force removes the processor folders only when
        # run from inside the case (it tests the folder names relative to the
        # working directory): the old decomposition would be mixed with the
        # new one, so the runner removes them
        for old in root.glob("processor[0-9]*"):
            if old.is_dir() and old.name[len("processor") :].isdigit():
                shutil.rmtree(old)
    if not (root / "0").is_dir() and (root / "0.orig").is_dir():
        import foamlib

        foamlib.FoamCase(root).restore_0_dir()

    def one(a: str, *, args: Sequence[str] = (), n: int = 1) -> RunResult:
        return run_application(
            root,
            a,
            args=args,
            env=environ,
            progress=progress and a == control_app,
            validate=False,
            log_to=log_to,
            np=n,
        )

    results = [one(a) for a in apps[:-1]]
    if np == 1:
        return [*results, one(control_app)]
    return [
        *results,
        one("decomposePar", args=["-force"]),
        *([one("decomposeFiberCloud")] if fibres else []),
        one(control_app, n=np),
        one("reconstructPar"),
        *([one("reconstructFiberCloud")] if fibres else []),
    ]
