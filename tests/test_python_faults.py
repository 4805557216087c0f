"""Faults of the Python runner and case commands (issue 25 items 1-4, issue 24 item 5).

References, by test: the files and folders outside the case (a planted symlink's
target, a home folder, another folder) must be byte for byte as before; the case
is where the user named it (a leading ``~`` is expanded as a shell would, nowhere
else); a rerun after an interrupted parallel run continues from the times that
run computed (their files are kept, the solver's log starts after them); two runs
on one case: the second is refused naming the first, which finishes alone.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff
from foamfiber._case import case_path

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    return ff.new_case("imposedShear", tmp_path / "shear")


# ---------------------------------------------------------------- item 2: temporary files


@pytest.mark.parametrize(
    ("key", "value", "rel"),
    [
        ("controlDict.endTime", 0.3, "system/controlDict"),
        # a dictionary value with an entry removed: the scratch copy of _edit
        ("flow", "{ type linear; G (0 1 0 0 0 0 0 0 0); }", "constant/fiberCloudProperties"),
    ],
)
def test_set_does_not_follow_a_planted_symlink(
    case: Path, tmp_path: Path, key: str, value: object, rel: str
) -> None:
    """``set`` writes no file through a symlink at the old predictable scratch name."""
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    path = case / rel
    planted = path.with_name(f".{path.name}.foamfiber-edit")
    planted.symlink_to(victim)
    mode = path.stat().st_mode
    ff.set_parameters(case, {key: value}, validate=False)
    assert victim.read_text() == "precious\n", "the symlink's target was overwritten"
    assert planted.is_symlink() and os.readlink(planted) == str(victim)
    assert path.stat().st_mode == mode, "the edited file's permissions changed"
    assert ff.get_parameter(case, key) is not None
    # no temporary file left behind besides the planted link
    assert [p for p in case.rglob(".*foamfiber-edit") if p != planted] == []


# ---------------------------------------------------------------- item 3: ~ and overwrite


def test_tilde_is_expanded_only_where_a_shell_expands_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    home, work = tmp_path / "home", tmp_path / "work"
    home.mkdir()
    work.mkdir()
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    made = ff.new_case("imposedShear", "./~")
    assert made == work / "~" and (work / "~" / "system" / "controlDict").is_file()
    assert list(home.iterdir()) == [], "the case was written into the home folder"
    assert case_path("./~") == work / "~"
    # a leading ~ is the home folder, as in a shell
    assert ff.new_case("imposedShear", "~/c") == home / "c"
    assert case_path("~/c") == home / "c"
    # ~user is expanded only at the start: ./~nobody is a folder named ~nobody here
    made = ff.new_case("imposedShear", "./~nobody")
    assert made == work / "~nobody" and (made / "system" / "controlDict").is_file()


def test_overwrite_replaces_only_a_case_made_by_new(case: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    (other / "system").mkdir(parents=True)
    (other / "system" / "controlDict").write_text("my own case\n")
    (other / "results.dat").write_text("a week of computing\n")
    with pytest.raises(FileExistsError, match=r"not made by 'foamfiber new'.*\.foamfiber-case"):
        ff.new_case("imposedShear", other, overwrite=True)
    assert (other / "results.dat").read_text() == "a week of computing\n"
    assert (other / "system" / "controlDict").read_text() == "my own case\n"
    # a case made by new is replaced (its marker says so)
    (case / "junk").write_text("x")
    again = ff.new_case("imposedShear", case, overwrite=True)
    assert again == case and not (case / "junk").exists()
    assert (case / ".foamfiber-case").is_file()
    # a symlink to a case made by new: the link is not followed
    link = tmp_path / "link"
    link.symlink_to(case)
    with pytest.raises(FileExistsError, match="symbolic link"):
        ff.new_case("imposedShear", link, overwrite=True)
    assert (case / "system" / "controlDict").is_file()
    # the source itself, or a folder holding it
    with pytest.raises(FileExistsError, match="source"):
        ff.new_case(case, case, overwrite=True)
    # a case a run is running on (its lock held)
    from foamfiber._run import _case_lock

    with _case_lock(case):
        with pytest.raises(FileExistsError, match="a run is running on this case"):
            ff.new_case("imposedShear", case, overwrite=True)
    assert (case / "system" / "controlDict").is_file()
    inner = ff.new_case("imposedShear", tmp_path / "outer")
    nested = ff.new_case("imposedShear", inner / "nested")
    with pytest.raises(FileExistsError, match="source"):
        ff.new_case(nested, inner, overwrite=True)
    assert (nested / "system" / "controlDict").is_file()


def test_new_cli_refuses_to_overwrite_a_foreign_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from foamfiber._cli import main

    other = tmp_path / "other"
    other.mkdir()
    (other / "keep").write_text("keep\n")
    assert main(["new", "imposedShear", str(other), "--overwrite"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("foamfiber new: ") and "not made by 'foamfiber new'" in err
    assert (other / "keep").read_text() == "keep\n"


# ---------------------------------------------------------------- item 4: one run per case


def _foamfiber(*args: str) -> list[str]:
    return [sys.executable, "-m", "foamfiber._cli", *args]


def _wait_for(cond: Callable[[], bool], proc: subprocess.Popen[str], what: str) -> None:
    deadline = time.monotonic() + 120
    while not cond():
        if proc.poll() is not None:
            pytest.fail(f"{what}: the run ended first (exit {proc.returncode})")
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def _default_sigint() -> None:
    """In a child before exec: SIGINT back to its default disposition (a suite started in
    the background of a non-interactive shell inherits SIGINT ignored, and Python then
    never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _stop(proc: subprocess.Popen[str], sig: int = signal.SIGINT) -> tuple[int, str]:
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("the run did not stop")
    return proc.returncode, err


@pytest.mark.solver
def test_two_runs_on_one_case(case: Path, foam_env: dict[str, str]) -> None:
    """The second ``foamfiber run`` is refused naming the first, which runs on alone."""
    ff.set_parameters(case, {"controlDict.endTime": 100}, validate=False)  # 1e5 steps
    ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    lock = case / ".foamfiber-run.lock"
    log = case / "log.fiberIcoFoam"
    first = subprocess.Popen(
        _foamfiber("run", str(case), "--no-progress"),
        env=foam_env,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_default_sigint,
    )
    try:
        _wait_for(lambda: log.is_file() and log.read_text().count("\nTime = ") >= 3, first, "start")
        second = subprocess.run(
            _foamfiber("run", str(case), "--no-progress"),
            env=foam_env,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert second.returncode == 1, second.stderr
        host = socket.gethostname()
        assert f"another run is running on this case: pid {first.pid} on host {host}" in (
            second.stderr
        ), second.stderr
        assert "running fiberIcoFoam (pid " in second.stderr
        assert second.stderr.count("\n") == 1  # one line
        assert first.poll() is None, "the first run was disturbed"
        text = log.read_text()
        execs = [ln for ln in text.splitlines() if ln.startswith("Exec ") and "fiberIcoFoam" in ln]
        assert len(execs) == 1, "two solvers wrote the log"
    finally:
        code, err = _stop(first)
    assert code == 130 and err.strip() == "foamfiber run: interrupted", err
    assert not lock.exists(), "the lock outlived the interrupted run"
    # the case is free again; an error also removes the lock
    with pytest.raises(ff.RunFailedError):
        ff.run_application(case, "blockMesh", args=["-noSuchOption"], env=foam_env, progress=False)
    assert not lock.exists()


def _dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


@pytest.mark.solver
def test_stale_and_foreign_locks(
    case: Path, foam_env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    lock = case / ".foamfiber-run.lock"
    host = socket.gethostname()
    # the owner is dead: taken over, with a message; removed at the end
    dead = _dead_pid()
    lock.write_text(json.dumps({"pid": dead, "host": host, "command": "foamfiber run"}))
    ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    err = capsys.readouterr().err
    assert f"taking over the stale lock {lock} of pid {dead} on host {host}" in err, err
    assert not lock.exists()
    # the owner's Python is dead but its application still runs: refused
    sleeper = subprocess.Popen(["sleep", "60"])
    try:
        lock.write_text(
            json.dumps(
                {"pid": _dead_pid(), "host": host, "app": "fiberIcoFoam", "app_pid": sleeper.pid}
            )
        )
        with pytest.raises(ff.CaseLockedError, match=f"pid {sleeper.pid} still runs"):
            ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    finally:
        sleeper.kill()
        sleeper.wait()
    assert lock.exists(), "a lock of a live run was removed"
    # another host: cannot be checked, refused naming it
    lock.write_text(json.dumps({"pid": 1, "host": "elsewhere.example"}))
    with pytest.raises(ff.CaseLockedError, match="host elsewhere.example"):
        ff.run_case(case, env=foam_env, progress=False)
    assert not (case / "log.fiberIcoFoam").exists()
    # a symbolic link at the lock's name is not followed
    victim = case.parent / "victim"
    victim.write_text("precious\n")
    lock.unlink()
    lock.symlink_to(victim)
    with pytest.raises(ff.CaseLockedError, match="not a file"):
        ff.run_application(case, "blockMesh", env=foam_env, progress=False)
    assert victim.read_text() == "precious\n" and lock.is_symlink()


# ------------------------------------------------- item 1: a rerun after a stopped parallel run


def _latest(folder: Path) -> list[str]:
    """Return the time folders of a case or processor folder, in time order."""
    names = []
    for p in folder.iterdir():
        try:
            float(p.name)
        except ValueError:
            continue
        names.append(p.name)
    return sorted(names, key=float)


@pytest.mark.solver
def test_rerun_after_a_stopped_parallel_run_continues(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """``foamfiber run --np 2`` stopped by SIGTERM, a cut write, then ``foamfiber run --np 2``.

    The cavity tutorial (20 x 20 cells, fibres) with ``startFrom latestTime``.
    Reference for the computed times: a copy of the stopped case reconstructed by
    hand (reconstructPar, reconstructFiberCloud); the rerun must keep them (the
    same fibre states, bit for bit) and continue after the last complete one. The
    last written time has its fibre state removed on processor 1, as a run killed
    during its write leaves it: it is reported and not continued from.
    """
    from foamfiber._results import read_results

    from cloudcase import coarsen_cavity, copy_tutorial, run, set_control

    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    set_control(case, endTime="1", writeInterval="0.1", startFrom="latestTime")
    first = subprocess.Popen(
        _foamfiber("run", str(case), "--np", "2", "--no-progress"),
        env=foam_env,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    state = case / "processor1" / "0.3" / "uniform" / "fiberCloudState"
    _wait_for(state.is_file, first, "the parallel run did not write 0.3")
    code, err = _stop(first, signal.SIGTERM)
    assert code == 130, err
    assert not (case / ".foamfiber-run.lock").exists(), "the lock outlived SIGTERM"
    assert "wrote " in err and "decomposeParDict (the case had none)" in err, err  # item 5
    assert _latest(case) == ["0"], "the stopped run was reconstructed"
    computed = _latest(case / "processor0")
    assert computed == _latest(case / "processor1") and len(computed) >= 4, computed
    # a write cut short on processor 1 (SIGKILL during the write of the last time)
    cut, kept = computed[-1], computed[1:-1]
    (case / "processor1" / cut / "uniform" / "fiberCloudState").unlink()

    # reference: what the stopped run computed, reconstructed by hand
    ref = tmp_path / "reference"
    shutil.copytree(case, ref)
    times = ",".join(kept)
    run(["reconstructPar", "-time", times], ref, foam_env)
    run(["reconstructFiberCloud", "-time", times], ref, foam_env)
    expected = read_results(ref, times=kept)

    # np = 3 does not match the stopped run's 2 processors: refused, nothing changed
    decompose = case / "system" / "decomposeParDict"
    written = decompose.read_text()
    three = written.replace("numberOfSubdomains 2;", "numberOfSubdomains 3;")
    decompose.write_text(three.replace("n (2 1 1)", "n (3 1 1)"))
    before = sorted(str(p.relative_to(case)) for p in case.rglob("*"))
    with pytest.raises(ValueError, match=r"processor0-1 hold the times .* --np 2 .*--force"):
        ff.run_case(case, env=foam_env, progress=False, np=3)
    assert sorted(str(p.relative_to(case)) for p in case.rglob("*")) == before
    decompose.write_text(written)

    rerun = subprocess.run(
        _foamfiber("run", str(case), "--np", "2", "--no-progress"),
        env=foam_env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert rerun.returncode == 0, rerun.stderr
    assert f"time {cut} is incomplete (no fibre state" in rerun.stderr, rerun.stderr
    assert "not reconstructed in the case" in rerun.stderr and "reconstructing them" in (
        rerun.stderr
    )
    assert "removing the old decomposition processor0-1" in rerun.stderr
    log = (case / "log.fiberIcoFoam").read_text()
    first_step = next(ln for ln in log.splitlines() if ln.startswith("Time = "))
    assert float(first_step.split()[2]) == pytest.approx(float(kept[-1]) + 0.004), first_step
    assert _latest(case)[-1] == "1"
    got = read_results(case, times=kept)
    for s in expected:
        for field in ("fiber_id", "centre", "axis", "velocity", "omega"):
            np.testing.assert_array_equal(
                getattr(got[s.name], field), getattr(s, field), err_msg=f"{s.name} {field}"
            )
    for t in kept:
        assert (case / t / "U").read_bytes() == (ref / t / "U").read_bytes(), t


# ------------------------------------------------------ item 5: decomposeParDict, stub methods


@pytest.mark.solver
def test_a_users_decomposition_is_kept_and_stub_methods_explained(
    stock_cavity: Path, foam_env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    """The case's own decomposeParDict is used as it is; scotch gets the reason and the fix.

    Reference: Debian's OpenFOAM v1912 itself (decomposePar with ``method scotch``
    stops with "Attempted to use <scotch> without the scotchDecomp library loaded").
    """
    path = stock_cavity / "system" / "decomposeParDict"
    header = "FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\n"
    path.write_text(header + "numberOfSubdomains 2;\nmethod scotch;\n")
    with pytest.raises(ff.RunFailedError) as err:
        ff.run_case(stock_cavity, env=foam_env, progress=False, np=2)
    message = str(err.value)
    assert err.value.app == "decomposePar" and "without the scotchDecomp library" in message
    assert "stubs only" in message and "use method hierarchical" in message, message
    mine = header + (
        "numberOfSubdomains 2;\nmethod hierarchical;\n"
        "hierarchicalCoeffs { n (1 2 1); order xyz; }  // my own: slabs along y\n"
    )
    path.write_text(mine)
    capsys.readouterr()
    ff.run_case(stock_cavity, env=foam_env, progress=False, np=2)
    assert path.read_text() == mine
    err_text = capsys.readouterr().err
    assert f"decomposing with the case's {path} (numberOfSubdomains 2, method hierarchical)" in (
        err_text
    ), err_text


def test_old_decomposition_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The plan for processor folders left in a case, on folders made by hand (no solver)."""
    from foamfiber._run import _old_decomposition

    root = tmp_path / "c"
    (root / "0").mkdir(parents=True)

    def write(proc: str, t: str, *files: str) -> None:
        for f in ("U", *files):
            (root / proc / t / f).parent.mkdir(parents=True, exist_ok=True)
            (root / proc / t / f).write_text("x")

    for proc in ("processor0", "processor2"):
        write(proc, "0")
        write(proc, "0.1", "uniform/time", "uniform/fiberCloudState")
    # numbered 0 and 2: not a decomposition for np 2, times not in the case: refused
    with pytest.raises(ValueError, match=r"processor0 processor2 hold the times 0\.1 .*--np is 2"):
        _old_decomposition(root, 2, True, False)
    assert (root / "processor2" / "0.1" / "U").is_file()
    folders, rebuild = _old_decomposition(root, 2, True, True)
    assert rebuild == [] and [f.name for f in folders] == ["processor0", "processor2"]
    assert "--force: removing processor0 processor2 with the times 0.1" in capsys.readouterr().err
    # processor0-1 for np 2: 0.1 is reconstructed first, 0.2 (no state on 1) is dropped
    (root / "processor2").rename(root / "processor1")
    write("processor0", "0.2", "uniform/time", "uniform/fiberCloudState")
    write("processor1", "0.2", "uniform/time")
    folders, rebuild = _old_decomposition(root, 2, True, False)
    assert rebuild == ["0.1"] and [f.name for f in folders] == ["processor0", "processor1"]
    err = capsys.readouterr().err
    assert "time 0.2 is incomplete (no fibre state uniform/fiberCloudState in processor1" in err
    # everything in the case already: nothing to reconstruct
    (root / "0.1").mkdir()
    (root / "0.2").mkdir()
    assert _old_decomposition(root, 2, True, False)[1] == []
