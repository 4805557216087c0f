"""Running OpenFOAM from Python and the command line, and the CLI's error paths.

References: the documented messages and exit codes of ``foamfiber``
(python/README.md, foamfiber._cli): 0 ok, 1 failure with a one-line reason
``foamfiber <command>: <reason>`` on stderr (a failed run adds the end of its
log), 2 usage; for failed runs the first line of OpenFOAM's FOAM FATAL ERROR.
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import foamfiber as ff
from foamfiber._cli import main

ROOT = Path(__file__).resolve().parents[1]
APPBIN = ROOT / "platforms" / "linux64GccDPInt32Opt" / "bin"
SUBCOMMANDS = (
    "new",
    "set",
    "get",
    "validate",
    "run",
    "info",
    "export",
    "plot",
    "pictures",
    "imposed-flow",
    "imposed",
    "reference",
)


def _default_sigint() -> None:
    """In a child before exec: SIGINT back to its default disposition."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    c = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(c, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01})
    return c


def _use_env(monkeypatch: pytest.MonkeyPatch, env: dict[str, str], **changes: str) -> None:
    for k, v in {**env, **changes}.items():
        monkeypatch.setenv(k, v)


def _stderr_lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


@pytest.mark.solver
def test_run_from_python_with_progress_and_log(
    case: Path,
    foam_env: dict[str, str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    mesh = ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    assert mesh.returncode == 0 and mesh.log == case / "log.blockMesh"
    assert ff.has_mesh(case)
    solver = ff.run_application(case, env=foam_env)  # the controlDict application
    assert solver.app == "fiberIcoFoam" and solver.last_time == pytest.approx(0.02)
    log = (case / "log.fiberIcoFoam").read_text()
    assert "Time = 0.02" in log and log.rstrip().endswith("End")
    assert "t = 0.02/0.02 s" in capsys.readouterr().err  # the tqdm bar
    # any utility, with arguments
    pp = ff.run_application(
        case,
        "postProcess",
        args=["-func", "writeCellCentres", "-time", "0"],
        env=foam_env,
        progress=False,
    )
    assert pp.returncode == 0 and (case / "0" / "C").is_file()
    # the command line tees the log to stdout with --log (no progress bar then)
    _use_env(monkeypatch, foam_env)
    assert main(["run", str(case), "--log"]) == 0
    out = capsys.readouterr()
    assert out.out == (case / "log.fiberIcoFoam").read_text() and "t = 0.02/0.02" not in out.err


@pytest.mark.openfoam
def test_failing_run_broken_control_dict(
    case: Path,
    foam_env: dict[str, str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    ff.set_parameters(case, {"controlDict.writeControl": "bogus"}, validate=False)
    # before anything runs: the checker names the value, the allowed values and the file
    with pytest.raises(ff.InvalidParameterError, match="bogus.*adjustableRunTime.*controlDict"):
        ff.run_case(case, env=foam_env)
    assert not (case / "log.blockMesh").exists()
    # an application run without validation: OpenFOAM's own error, the log kept
    with pytest.raises(ff.RunFailedError) as err:
        ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    msg = str(err.value)
    assert msg.startswith(f"blockMesh failed (exit code 1) on {case}: bogus is not in enumeration")
    assert err.value.returncode == 1 and "FOAM FATAL" in err.value.log_tail
    assert (case / "log.blockMesh").is_file()
    # the command line: one line, then the end of the log; exit code 1
    _use_env(monkeypatch, foam_env)
    assert main(["run", str(case), "--app", "blockMesh", "--no-progress"]) == 1
    lines = _stderr_lines(capsys)
    assert lines[0].startswith("foamfiber run: blockMesh failed (exit code 1) on ")
    assert lines[1] == f"--- end of {case / 'log.blockMesh'} ---"
    assert any("FOAM FATAL" in ln for ln in lines[2:])
    assert main(["run", str(case), "--no-progress"]) == 1
    (line,) = _stderr_lines(capsys)  # one line per problem, here one
    assert line.startswith("foamfiber run: bogus is not in enumeration"), line
    assert "system/controlDict" in line


@pytest.mark.solver
def test_failing_solver_run_cli(
    case: Path,
    foam_env: dict[str, str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a fibre outside the mesh: valid parameters, the solver stops
    ff.set_parameters(case, {"fiberSets.horizontal.placement.min": "(0.2 0.015 0.05)"})
    _use_env(monkeypatch, foam_env)
    assert main(["run", str(case), "--no-progress"]) == 1
    lines = _stderr_lines(capsys)
    assert lines[0].startswith(
        f"foamfiber run: fiberIcoFoam failed (exit code 1) on {case}: Fibre set horizontal, "
        "fibre 0: segment 0 starts outside the mesh, at ("
    ), lines[0]
    assert lines[0].endswith(f"(log: {case / 'log.fiberIcoFoam'})")
    assert lines[1] == f"--- end of {case / 'log.fiberIcoFoam'} ---"
    assert any("FOAM FATAL IO ERROR" in ln for ln in lines)


@pytest.mark.openfoam
def test_solver_not_built(
    case: Path,
    foam_env: dict[str, str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    path = os.pathsep.join(p for p in foam_env["PATH"].split(os.pathsep) if Path(p) != APPBIN)
    _use_env(monkeypatch, foam_env, PATH=path)
    assert main(["run", str(case)]) == 1
    assert _stderr_lines(capsys) == [
        "foamfiber run: fiberIcoFoam not found on PATH: the project is not built "
        "(run ./Allwmake) or foamfiber's etc/bashrc is not sourced"
    ]
    # nothing ran: the missing solver is found before blockMesh
    assert not ff.has_mesh(case) and not list(case.glob("log.*"))
    with pytest.raises(ff.SolverNotBuiltError):
        ff.run_application(case, "fiberIcoFoam")


def test_openfoam_missing(
    case: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    assert main(["run", str(case)]) == 1
    assert _stderr_lines(capsys) == [
        "foamfiber run: OpenFOAM not found ('blockMesh' is not on PATH, needed for blockMesh): "
        "install Debian's openfoam and source foamfiber's etc/bashrc"
    ]
    with pytest.raises(ff.OpenFOAMNotFoundError):
        ff.run_application(case, "blockMesh")


def test_missing_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nothing"
    for cmd in (["run"], ["info"], ["set"], ["reference"], ["validate"]):
        argv = [*cmd, str(missing)] + (["flow.G=(0 1 0 0 0 0 0 0 0)"] if cmd == ["set"] else [])
        assert main(argv) == 1, cmd
        assert _stderr_lines(capsys) == [f"foamfiber {cmd[0]}: {missing}: no such case folder"]


def test_invalid_parameter_cli(case: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = (case / "constant" / "fiberCloudProperties").read_bytes()
    assert main(["set", str(case), "fiberSets.horizontal.d=-1"]) == 1
    line, hint = _stderr_lines(capsys)
    assert hint.startswith("foamfiber set: nothing changed: the edited case is refused")
    assert line.startswith("foamfiber set: ") and "'d' of fibre set horizontal" in line, line
    assert "-1: must be > 0" in line and "fiberCloudProperties" in line
    assert main(["set", str(case), "nonsense.key=1"]) == 1
    assert "unknown first component 'nonsense'" in capsys.readouterr().err
    assert (case / "constant" / "fiberCloudProperties").read_bytes() == before
    # written anyway (--no-validate): validate and run refuse it, nothing runs
    assert main(["set", str(case), "fiberSets.horizontal.d=-1", "--no-validate"]) == 0
    assert main(["validate", str(case)]) == 1
    assert main(["run", str(case)]) == 1
    assert _stderr_lines(capsys)[-1].startswith("foamfiber run: Entry 'd' of fibre set horizontal")
    assert not list(case.glob("log.*"))


def test_usage_errors_exit_2(case: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (
        [],
        ["frobnicate"],
        ["run"],
        ["set", str(case), "flow.G"],
        ["run", str(case), "--args", "-x"],
        ["export", str(case), "--format", "xyz"],
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2, argv
        assert "error" in capsys.readouterr().err


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_help_on_every_subcommand(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: foamfiber {command}")


def test_installed_entry_point(tmp_path: Path) -> None:
    exe = ROOT / ".venv" / "bin" / "foamfiber"
    if not exe.is_file():
        pytest.skip(f"no {exe}")
    ok = subprocess.run([exe, "--version"], capture_output=True, text=True, check=False)
    assert ok.returncode == 0 and ok.stdout.strip() == f"foamfiber {ff.__version__}"
    bad = subprocess.run(
        [exe, "info", str(tmp_path / "x")], capture_output=True, text=True, check=False
    )
    assert bad.returncode == 1
    assert bad.stderr == f"foamfiber info: {tmp_path / 'x'}: no such case folder\n"
    usage = subprocess.run([exe], capture_output=True, text=True, check=False)
    assert usage.returncode == 2


def _processes_on(case: Path) -> list[int]:
    """Pids of the processes whose command line names the case folder."""
    found = []
    for p in Path("/proc").iterdir():
        try:
            cmd = (p / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if p.name.isdigit() and str(case).encode() in cmd and int(p.name) != os.getpid():
            found.append(int(p.name))
    return found


class _InterruptAt(io.StringIO):
    """A log stream that raises KeyboardInterrupt at the n-th ``Time =`` line."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.left = n

    def write(self, s: str) -> int:
        super().write(s)
        if s.startswith("Time = "):
            self.left -= 1
            if self.left == 0:
                raise KeyboardInterrupt
        return len(s)


@pytest.mark.solver
def test_interrupt_terminates_the_solver_and_tees_the_log(
    case: Path, foam_env: dict[str, str]
) -> None:
    # long enough never to end by itself (1e5 steps)
    ff.set_parameters(case, {"controlDict.endTime": 100}, validate=False)
    ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    stream = _InterruptAt(3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        ff.run_application(case, env=foam_env, log_to=stream, validate=False, stop_timeout=20)
    assert time.monotonic() - start < 60
    assert _processes_on(case) == [], "the solver outlived the interrupt"
    log = (case / "log.fiberIcoFoam").read_text()
    # the stream got the whole log, drained after SIGTERM: the solver's last words too
    assert stream.getvalue() == log
    assert sum(ln.startswith("Time = ") for ln in log.splitlines()) >= 3
    assert "fiberIcoFoam: stopped by SIGTERM at time" in log, log[-500:]  # I4 of issue 12


@pytest.mark.solver
@pytest.mark.parametrize("how", ["SIGINT to the API", "SIGTERM to the CLI"])
def test_signal_to_python_running_the_solver(
    how: str, case: Path, foam_env: dict[str, str]
) -> None:
    """Jupyter's "interrupt kernel" (SIGINT to Python only, not to the solver), and a
    batch system's SIGTERM to ``foamfiber run``."""
    ff.set_parameters(case, {"controlDict.endTime": 100}, validate=False)
    ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    code = f"import foamfiber as ff\nff.run_application({str(case)!r}, validate=False)\n"
    argv = (
        [sys.executable, "-c", code]
        if how.endswith("API")
        else [sys.executable, "-m", "foamfiber._cli", "run", str(case), "--no-progress"]
    )
    # SIGINT at its default in the child: a suite started in the background of a
    # non-interactive shell inherits SIGINT ignored, and Python then never raises
    # KeyboardInterrupt (the test would hang instead of testing the interrupt)
    proc = subprocess.Popen(
        argv, env=foam_env, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint
    )
    log = case / "log.fiberIcoFoam"
    deadline = time.monotonic() + 120
    while not (log.is_file() and log.read_text().count("\nTime = ") >= 3):
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
        assert time.monotonic() < deadline, "the solver did not start"
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT if how.startswith("SIGINT") else signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        for pid in _processes_on(case):
            os.kill(pid, signal.SIGKILL)
        pytest.fail("the Python process hung after SIGINT")
    if how.endswith("API"):
        assert proc.returncode != 0 and "KeyboardInterrupt" in err, err
    else:
        assert proc.returncode == 130 and err.strip() == "foamfiber run: interrupted", err
    assert _processes_on(case) == [], "the solver outlived the interrupt"
    assert "fiberIcoFoam: stopped by SIGTERM at time" in log.read_text()
