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

One run at a time per case: every run holds the case's lock file
``CASE/.foamfiber-run.lock`` (created exclusively, with the owner's pid, host and
application; removed on return, on an error and on an interrupt). A second run is
refused with :class:`CaseLockedError` naming the owner; a lock whose owner and
application are no longer running (on this host) is taken over with a message.
"""

from __future__ import annotations

import contextlib
import datetime
import fcntl
import json
import os
import re
import shutil
import socket
import subprocess
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from foamfiber._apps import (
    OpenFOAMNotFoundError,
    SolverNotBuiltError,
)
from foamfiber._apps import environment as _environment
from foamfiber._apps import fatal_reason as _fatal_reason
from foamfiber._apps import find_application as _find
from foamfiber._case import RUN_LOCK, case_path, read_dictionary
from foamfiber._validate import validate_case

__all__ = [
    "CaseLockedError",
    "OpenFOAMNotFoundError",
    "RunFailedError",
    "RunResult",
    "SolverNotBuiltError",
    "has_mesh",
    "run_application",
    "run_case",
]

_TIME_LINE = re.compile(r"^Time = (\S+)\s*$")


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


class CaseLockedError(RuntimeError):
    """Another run holds the case (its lock ``CASE/.foamfiber-run.lock``; ``lock``, ``owner``)."""

    def __init__(self, message: str, *, lock: Path, owner: str) -> None:
        super().__init__(message)
        self.lock = lock
        self.owner = owner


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


def _say(text: str) -> None:
    """Tell the user what the runner does to the case (stderr, one line)."""
    print(f"foamfiber run: {text}", file=sys.stderr, flush=True)


#: Locks held by this process: lock path -> open descriptor (run_case holds the
#: lock while run_application runs each application inside it)
_HELD: dict[Path, int] = {}


def _alive(pid: int) -> bool:
    """Return whether a process ``pid`` exists on this host."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by another user
        return True
    return True


def _owner_of(fd: int) -> dict[str, Any]:
    """Return the owner recorded in an open lock file ({} when empty or unreadable)."""
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 65536).decode("utf-8", "replace")
    try:
        owner = json.loads(text)
    except ValueError:
        return {"text": text.strip()} if text.strip() else {}
    return owner if isinstance(owner, dict) else {"text": text.strip()}


def _describe(owner: Mapping[str, Any]) -> str:
    if "pid" not in owner:
        return f"owner unknown ({owner.get('text', 'empty lock file')!r})"
    out = f"pid {owner['pid']} on host {owner.get('host', '?')}"
    if owner.get("command"):
        out += f" ({owner['command']}, since {owner.get('started', '?')})"
    if owner.get("app"):
        out += f", running {owner['app']} (pid {owner.get('app_pid', '?')})"
    return out


def _record(fd: int, owner: Mapping[str, Any]) -> None:
    data = (json.dumps(dict(owner), sort_keys=True) + "\n").encode()
    os.ftruncate(fd, 0)
    os.pwrite(fd, data, 0)


def _acquire(root: Path) -> int:
    """Create (exclusively) and lock ``root/RUN_LOCK``; its open descriptor.

    The lock file names its owner; an ``flock`` on it, held while the run lasts
    and released by the kernel when the owner dies, decides between contenders.
    """
    path = root / RUN_LOCK
    me: dict[str, Any] = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join(sys.argv) or sys.executable,
    }
    flags = os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC
    for _ in range(100):
        try:
            fd = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            try:
                fd = os.open(path, flags)
            except FileNotFoundError:  # removed by its owner meanwhile
                continue
            except OSError as exc:  # a symbolic link (ELOOP) or not a file
                raise CaseLockedError(
                    f"{path}: the case's lock is not a file ({exc.strerror}): remove it",
                    lock=path,
                    owner="",
                ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _describe(_owner_of(fd))
            os.close(fd)
            raise CaseLockedError(
                f"{root}: another run is running on this case: {owner} (lock {path}); "
                "wait for it to end or stop it",
                lock=path,
                owner=owner,
            ) from None
        try:  # still the file at the path (not one its owner removed meanwhile)?
            same = os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            continue
        old = _owner_of(fd)
        if old:
            try:
                _take_over(path, old, me["host"])
            except BaseException:
                os.close(fd)
                raise
        _record(fd, me)
        return fd
    raise CaseLockedError(f"{path}: cannot be created and locked", lock=path, owner="")


def _take_over(path: Path, old: Mapping[str, Any], host: str) -> None:
    """Check that the owner of a left-over lock is gone (else CaseLockedError), and say so."""
    who = _describe(old)
    pids = [p for p in (old.get("pid"), old.get("app_pid")) if isinstance(p, int)]
    if old.get("host") != host:
        raise CaseLockedError(
            f"{path}: the case is locked by {who}, another host: whether that run still "
            "runs cannot be checked from here; if it has ended, remove the lock file",
            lock=path,
            owner=who,
        )
    running = [p for p in pids if _alive(p)]
    if running:
        raise CaseLockedError(
            f"{path}: the case is locked by {who}; pid {running[0]} still runs (an "
            "application of a run whose Python was killed?): stop it, or remove the lock "
            "file if it is not a foamfiber run",
            lock=path,
            owner=who,
        )
    _say(f"taking over the stale lock {path} of {who}: that run no longer runs")


@contextlib.contextmanager
def _case_lock(root: Path) -> Iterator[int]:
    """Hold the case's run lock (re-entrant in this process); remove it at the end."""
    path = root / RUN_LOCK
    if path in _HELD:
        yield _HELD[path]
        return
    fd = _acquire(root)
    _HELD[path] = fd
    try:
        yield fd
    finally:
        del _HELD[path]
        try:
            if os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino:
                path.unlink()
        except FileNotFoundError:
            pass
        finally:
            os.close(fd)


def _note_application(fd: int, app: str | None, pid: int | None) -> None:
    """Record the running application in the lock (a killed runner leaves it running)."""
    owner = _owner_of(fd)
    owner.update(app=app, app_pid=pid)
    _record(fd, owner)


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
    CaseLockedError
        If another run holds the case (its lock file names it).
    InvalidParameterError
        If ``validate`` and the case is invalid.
    RunFailedError
        If ``check`` and the application fails.

    """
    root = case_path(case)
    with _case_lock(root) as lock:
        return _run_application(
            root,
            app,
            lock,
            args=args,
            env=env,
            progress=progress,
            check=check,
            validate=validate,
            log_to=log_to,
            stop_timeout=stop_timeout,
            tail_lines=tail_lines,
            np=np,
        )


def _run_application(
    root: Path,
    app: str | None,
    lock: int,
    *,
    args: Sequence[str],
    env: Mapping[str, str] | None,
    progress: bool,
    check: bool,
    validate: bool,
    log_to: TextIO | None,
    stop_timeout: float,
    tail_lines: int,
    np: int,
) -> RunResult:
    """:func:`run_application` on a resolved case whose lock is held (``lock``)."""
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
        _note_application(lock, Path(name).name, proc.pid)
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
            _note_application(lock, None, None)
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


#: Decomposition methods that Debian's OpenFOAM v1912 ships as stubs only
#: (libscotchDecomp.so is the dummy library: decomposePar stops with "Attempted
#: to use <scotch> without the scotchDecomp library loaded")
STUB_METHODS = ("scotch", "ptscotch", "metis", "kahip")

_STUB_HINT = (
    "Debian's OpenFOAM v1912 ships scotch, metis and kahip as stubs only (installing "
    "libscotch does not help: the plugin itself is the stub): use method hierarchical "
    "(hierarchicalCoeffs { n (NX NY NZ); order xyz; }, NX*NY*NZ = numberOfSubdomains) "
    "or simple in system/decomposeParDict"
)


def _check_decompose_dict(root: Path, np: int) -> bool:
    """Return whether the case has ``system/decomposeParDict``; ValueError if not for ``np``."""
    path = root / "system" / "decomposeParDict"
    if not path.is_file():
        return False
    mine = read_dictionary(path)
    n, method = mine.get("numberOfSubdomains"), mine.get("method")
    if n != np:
        raise ValueError(
            f"{path}: numberOfSubdomains {n}, but np = {np}: the case's own dictionary is "
            f"not changed (its {method} coefficients are for {n}): run with --np {n}, or "
            f"set numberOfSubdomains and the coefficients to {np} (or remove the file: a "
            "simple decomposition in x is written)"
        )
    _say(f"decomposing with the case's {path} (numberOfSubdomains {np}, method {method})")
    return True


def _write_decompose_dict(root: Path, np: int) -> None:
    """Write ``system/decomposeParDict`` (simple, slabs along x) for ``np``, saying so."""
    path = root / "system" / "decomposeParDict"
    coeffs = f"simpleCoeffs {{ n ({np} 1 1); delta 0.001; }}"
    with open(path, "x", encoding="utf-8") as fh:
        fh.write(
            "FoamFile { version 2.0; format ascii; class dictionary; "
            "object decomposeParDict; }\n"
            f"numberOfSubdomains {np};\nmethod simple;\n{coeffs}\n"
        )
    _say(
        f"wrote {path} (the case had none): numberOfSubdomains {np}; method simple; "
        f"{coeffs} ({np} slabs along x); for another split edit it and run again: "
        f"{_STUB_HINT}"
    )


def _processor_folders(root: Path) -> list[Path]:
    """Return the ``processorN`` folders of a case, by N."""
    found = [
        (int(p.name[len("processor") :]), p)
        for p in root.glob("processor[0-9]*")
        if p.is_dir() and p.name[len("processor") :].isdigit()
    ]
    return [p for _, p in sorted(found)]


def _time_folders(folder: Path) -> dict[str, float]:
    """Return the time folders of a case or processor folder: name -> time [s]."""
    out: dict[str, float] = {}
    for p in folder.iterdir():
        try:
            t = float(p.name)
        except ValueError:
            continue
        if p.is_dir():
            out[p.name] = t
    return out


def _time_files(folder: Path) -> set[str]:
    """Return the files of a time folder and its ``uniform/*State`` dictionaries."""
    here = {p.name for p in folder.iterdir() if p.is_file()}
    uniform = folder / "uniform"
    states = {p.name for p in uniform.glob("*State")} if uniform.is_dir() else set()
    return here | {f"uniform/{s}" for s in states}


def _decomposed_times(folders: Sequence[Path], fibres: bool) -> dict[str, str]:
    """Return every time of the processor folders: name -> "" if complete, else why not.

    A time is complete when every processor folder has it with the same files
    and the same ``uniform/*State`` dictionaries, and, in a case with fibres, a
    time written by a run (``uniform/time``) has the fibre state
    ``uniform/fiberCloudState`` (written last) on every processor.
    """
    per = [_time_folders(f) for f in folders]
    names = {n: t for times in per for n, t in times.items()}
    out: dict[str, str] = {}
    for name in sorted(names, key=names.__getitem__):
        missing = [f.name for f, times in zip(folders, per, strict=True) if name not in times]
        if missing:
            out[name] = f"not in {', '.join(missing)}"
            continue
        dirs = [f / name for f in folders]
        if fibres and any((d / "uniform" / "time").is_file() for d in dirs):
            no_state = [
                d.parent.name for d in dirs if not (d / "uniform" / "fiberCloudState").is_file()
            ]
            if no_state:
                out[name] = f"no fibre state uniform/fiberCloudState in {', '.join(no_state)}"
                continue
        first = _time_files(dirs[0])
        other = [d.parent.name for d in dirs[1:] if _time_files(d) != first]
        if other:
            out[name] = f"other files in {', '.join(other)} than in {folders[0].name}"
            continue
        out[name] = ""
    return out


def _span(folders: Sequence[Path]) -> str:
    """Return ``processor0-N`` for the folders processor0 to processorN, else their names."""
    numbers = [int(f.name[len("processor") :]) for f in folders]
    if len(folders) > 1 and numbers == list(range(len(folders))):
        return f"processor0-{len(folders) - 1}"
    return " ".join(f.name for f in folders)


def _old_decomposition(
    root: Path, np: int, fibres: bool, force: bool
) -> tuple[list[Path], list[str]]:
    """Plan what to do with a decomposition already in the case, before anything runs.

    Returns the processor folders to remove and the times of theirs to
    reconstruct first (complete times that the case itself lacks: a parallel
    run stopped before ``reconstructPar``). Raises ValueError, changing nothing,
    when such times are in a decomposition for another number of processors
    (unless ``force``, which discards them).
    """
    folders = _processor_folders(root)
    if not folders:
        return [], []
    in_case = set(_time_folders(root).values())
    times = _decomposed_times(folders, fibres)
    new = [n for n, why in times.items() if not why and float(n) not in in_case]
    cut = {n: why for n, why in times.items() if why and float(n) not in in_case}
    span = _span(folders)
    numbers = [int(f.name[len("processor") :]) for f in folders]
    matches = numbers == list(range(np))
    if (new or cut) and force:
        _say(
            f"--force: removing {span} with the times {' '.join(new + list(cut))} "
            "that are not in the case (they are lost)"
        )
        return folders, []
    if new and not matches:
        raise ValueError(
            f"{root}: {span} hold the times {' '.join(new)} that are not reconstructed in "
            f"the case (a run on {len(folders)} processors stopped before reconstructPar), "
            f"but --np is {np}: continue them with --np {len(folders)} (they are "
            "reconstructed first), or reconstruct them yourself (foamfiber run CASE --app "
            "reconstructPar"
            + (", then --app reconstructFiberCloud" if fibres else "")
            + "), or discard them with --force; nothing changed"
        )
    for n, why in cut.items():
        _say(
            f"{span}: time {n} is incomplete ({why}: a run stopped during its write); "
            "it cannot be reconstructed and is removed with the old decomposition"
        )
    return folders, new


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
    force: bool = False,
) -> list[RunResult]:
    """Run a case from start to end: ``0`` from ``0.orig``, blockMesh, the solver.

    The case is validated and the applications looked up before anything runs;
    ``0`` is restored from ``0.orig`` if missing, ``blockMesh`` runs if there is
    no mesh. The case is locked for the whole run (see the module documentation).

    With ``np`` > 1: ``decomposePar -force`` of the start time, the solver under
    ``mpirun -np np ... -parallel`` and ``reconstructPar``, so that the case's
    time folders hold the results as after a serial run (with fibres,
    ``decomposeFiberCloud`` after ``decomposePar`` and ``reconstructFiberCloud``
    after ``reconstructPar``: the fibre states exactly, in the serial order, as
    a serial run writes them). ``system/decomposeParDict`` is the case's own when
    its ``numberOfSubdomains`` is ``np`` (another number is refused); when there
    is none a simple one in x is written, and said on stderr. Debian's OpenFOAM
    v1912 has the ``scotch``, ``metis`` and ``kahip`` methods as stubs only
    (decomposePar stops: "Attempted to use <scotch> without the scotchDecomp
    library loaded"): use ``hierarchical`` or ``simple``.

    A decomposition left in the case (``processor*``) is never removed silently:
    its complete times that the case lacks (a parallel run stopped before
    ``reconstructPar``: interrupted, killed, failed) are reconstructed first, so
    that ``startFrom latestTime`` continues from them; a time cut during its
    write is reported and dropped; then the old folders are removed, saying so.
    Times not reconstructed in a decomposition for another number of processors
    are refused (ValueError, nothing changed) unless ``force``, which removes
    them (they are lost; said on stderr).

    Parameters and errors as :func:`run_application` (and ``force`` above);
    returns one :class:`RunResult` per application, in order.

    """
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
    with _case_lock(root):
        return _run_case(root, environ, apps, control_app, fibres, progress, log_to, np, force)


def _run_case(
    root: Path,
    environ: dict[str, str],
    apps: list[str],
    control_app: str,
    fibres: bool,
    progress: bool,
    log_to: TextIO | None,
    np: int,
    force: bool,
) -> list[RunResult]:
    """:func:`run_case` on a checked case whose lock is held."""
    old: list[Path] = []
    rebuild: list[str] = []
    if np > 1:
        own = _check_decompose_dict(root, np)
        old, rebuild = _old_decomposition(root, np, fibres, force)
        if not own:
            _write_decompose_dict(root, np)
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
    if rebuild:
        _say(
            f"{_span(old)} hold the times {' '.join(rebuild)} that are not reconstructed "
            "in the case (a parallel run stopped before reconstructPar): reconstructing "
            "them first"
        )
        selected = ["-time", ",".join(rebuild)]
        results.append(one("reconstructPar", args=selected))
        if fibres:
            results.append(one("reconstructFiberCloud", args=selected))
    if old:
        # v1912's decomposePar -force removes the processor folders only when
        # run from inside the case (it tests the folder names relative to the
        # working directory): the old decomposition would be mixed with the
        # new one, so the runner removes them, every time of theirs now in
        # the case (or reported above)
        _say(f"removing the old decomposition {_span(old)} (its times are in the case)")
        for folder in old:
            shutil.rmtree(folder)
    try:
        results.append(one("decomposePar", args=["-force"]))
    except RunFailedError as exc:
        if "stub library" not in exc.log_tail:
            raise
        raise RunFailedError(
            f"{exc} {_STUB_HINT}",
            app=exc.app,
            returncode=exc.returncode,
            log=exc.log,
            log_tail=exc.log_tail,
        ) from None
    return [
        *results,
        *([one("decomposeFiberCloud")] if fibres else []),
        one(control_app, n=np),
        one("reconstructPar"),
        *([one("reconstructFiberCloud")] if fibres else []),
    ]
