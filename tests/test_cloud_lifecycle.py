"""Case life cycle of fiberIcoFoam: start, restart, faults (issue 12, docs/model.md
"Case life cycle: start, restart, faults").

The rules under test, and why each expected value is what it is (none is taken from
the code under test):
- nothing is written into the start time; an edited dictionary rerun from the start
  runs the edit (the placement count is the number of fibres created);
- a restart reads only a complete state: a time folder written by a run without the
  cloud's state dictionary, with a field file missing, truncated or of the wrong
  length is an error naming the folder, and nothing is written;
- a restart whose dictionary changed an entry that defines the state (the placement
  here) is an error naming the entry; another changed entry (d here) is a warning
  and the run uses the new value (the written d is the new one);
- the initial state of ``checkFiberCloud -writeInitialState`` is a complete state:
  a run restarted from it equals the fresh run bit for bit (the same arithmetic);
- a non-finite state stops the run, names the set, the fibre and the likely cause,
  and writes no time folder; the last complete time then restarts;
- SIGINT and SIGTERM stop the run with exit 128 + signal and one line naming the
  last complete time, which restarts;
- an unwritable VTK folder stops the run (non-zero exit, message).
Restart exactness (bit-identical trajectories) is tested in test_cloud.py and
test_cloud_elastic.py.
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state, written_times

from cloudcase import (
    copy_tutorial,
    fiber_set,
    initial_state,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

STATE = Path("uniform") / "fiberCloudState"
FIELDS = Path("lagrangian") / "fiberCloud"


@pytest.fixture()
def shear(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    """The imposedShear tutorial (50 fibres of 7 segments, linear flow), 20 steps."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.02", deltaT="1e-3", writeInterval="0.01")
    run(["blockMesh"], case, foam_env)
    return case


def _set_entry(case: Path, entry: str, value: str, env: dict[str, str]) -> None:
    run(
        ["foamDictionary", "-entry", entry, "-set", value,
         str(case / "constant" / "fiberCloudProperties")],
        case, env,
    )


def _fails(case: Path, env: dict[str, str], *messages: str) -> str:
    """Run fiberIcoFoam, expect a non-zero exit, the messages and no new folder."""
    def folders() -> list[str]:
        return sorted(p.name for p in case.iterdir() if not p.name.startswith("log."))

    before = folders()
    proc = run(["fiberIcoFoam"], case, env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    for m in messages:
        assert m in out, f"{m!r} not in:\n{out[-3000:]}"
    assert folders() == before
    return out


# --------------------------------------------------------------------------- #
# start
# --------------------------------------------------------------------------- #
def test_edit_then_rerun_runs_the_edit(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The issue's row: new, run, set count=3, run runs 3 horizontal fibres, not 17."""
    foamfiber = shutil.which("foamfiber", path=foam_env["PATH"])
    assert foamfiber

    def cli(*args: str) -> None:
        proc = subprocess.run(
            [foamfiber, *args], cwd=tmp_path, env=foam_env, capture_output=True, text=True,
            check=False,
        )
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]

    cli("new", "imposedShear", "s")
    case = tmp_path / "s"
    cli("run", "s")
    assert not (case / "0" / "lagrangian").exists()
    assert not (case / "0" / "uniform").exists()
    last = written_times(case)[-1]
    assert read_state(case, last)["horizontal"].n_fibers == 17
    cli("set", "s", "fiberSets.horizontal.placement.count=3")
    cli("run", "s")
    assert read_state(case, written_times(case)[-1])["horizontal"].n_fibers == 3


def test_initial_state_of_the_checker_restarts_exactly(
    shear: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """checkFiberCloud -writeInitialState writes a complete state: started from it, the
    run equals the run from the dictionary bit for bit."""
    restarted = tmp_path / "restarted"
    shutil.copytree(shear, restarted)
    run(["fiberIcoFoam"], shear, foam_env)
    initial_state(restarted, foam_env)
    state0 = restarted / "postProcessing" / "fiberCloud" / "initialState" / "0"
    for part in ("lagrangian", "uniform"):
        shutil.copytree(state0 / part, restarted / "0" / part)
    run(["fiberIcoFoam"], restarted, foam_env)
    assert "Restart: read 50 fibres from 0/lagrangian/fiberCloud" in (
        restarted / "log.fiberIcoFoam"
    ).read_text()
    for field in ("centre", "axis", "U", "omega"):
        a = (shear / "0.02" / FIELDS / field).read_text()
        b = (restarted / "0.02" / FIELDS / field).read_text()
        assert a == b, field


# --------------------------------------------------------------------------- #
# restart: only a complete state, and the dictionary against it
# --------------------------------------------------------------------------- #
def _first_half(case: Path, env: dict[str, str]) -> None:
    """Run to 0.01 and set the case to continue from the latest time to 0.02."""
    set_control(case, endTime="0.01")
    run(["fiberIcoFoam"], case, env)
    set_control(case, startFrom="latestTime", endTime="0.02")


def test_restart_with_a_changed_dictionary(shear: Path, foam_env: dict[str, str]) -> None:
    _first_half(shear, foam_env)
    # a state-defining entry: error, naming the entry, the values and the fix
    _set_entry(shear, "fiberSets/horizontal/placement/count", "3", foam_env)
    _fails(
        shear, foam_env,
        "Restart from 0.01: the fibre sets of",
        "fiberSets.horizontal.placement.count: was 17, now 3",
        "start the edited case from the initial conditions",
    )
    # another entry: a warning naming it, and the run uses the new value
    _set_entry(shear, "fiberSets/horizontal/placement/count", "17", foam_env)
    _set_entry(shear, "fiberDefaults/d", "4e-05", foam_env)
    run(["fiberIcoFoam"], shear, foam_env)
    log = (shear / "log.fiberIcoFoam").read_text()
    assert "fiberSets.horizontal.d: was 5e-05, now 4e-05; the run uses the new value" in log
    assert "Restart: read 50 fibres" in log
    assert np.all(read_state(shear, "0.02")["horizontal"].d == 4e-5)
    assert np.all(read_state(shear, "0.01")["horizontal"].d == 5e-5)


def test_run_folder_without_cloud_state_is_an_error(
    shear: Path, foam_env: dict[str, str]
) -> None:
    """Before: the fibres were silently re-created at their initial positions."""
    _first_half(shear, foam_env)
    shutil.rmtree(shear / "0.01" / "lagrangian")
    (shear / "0.01" / STATE).unlink()
    _fails(
        shear, foam_env,
        "Start time 0.01: the folder",
        "was written by a run but has no complete state of the fibre cloud fiberCloud",
        "Remove the folder",
    )


DAMAGE = {
    "state dictionary missing": (lambda d: (d / STATE).unlink(), "uniform/fiberCloudState)"),
    "field file missing": (
        lambda d: (d / FIELDS / "omega").unlink(), "no field file"
    ),
    "field file truncated": (
        lambda d: (d / FIELDS / "axis").write_text((d / FIELDS / "axis").read_text()[:3000]),
        "axis\" cannot be read",
    ),
    "field of the wrong length": (
        lambda d: (d / FIELDS / "status").write_text(
            (d / FIELDS / "status").read_text().replace("350{0}", "349{0}")
        ),
        "status\" has 349 values, the state",
    ),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_half_written_state_is_an_error(
    damage: str, shear: Path, foam_env: dict[str, str]
) -> None:
    _first_half(shear, foam_env)
    spoil, message = DAMAGE[damage]
    spoil(shear / "0.01")
    _fails(shear, foam_env, "Start time 0.01", message, "rm -r")


# --------------------------------------------------------------------------- #
# faults
# --------------------------------------------------------------------------- #
def _spoil_first_velocity(path: Path) -> None:
    """Set the velocity of the first segment in an ascii vector field file to 1e200 m/s
    (the list on one line, as OpenFOAM writes short lists, or one vector a line)."""
    text, n = re.subn(r"\(\s*\([^()]*\)", "((1e200 0 0)", path.read_text(), count=1)
    assert n == 1
    path.write_text(text)


def test_non_finite_state_stops_without_writing(
    shear: Path, foam_env: dict[str, str]
) -> None:
    """A NaN in a step: FatalError naming the fibre and the cause, nothing written.

    The NaN is provoked through real input: a state whose first segment moves at
    1e200 m/s, so that the squared cross-flow speed of the dynamic drag overflows
    to Inf and the joint solve returns NaN. Before: the last good fibre state was
    written into a new folder without U, p, phi, which did not restart.
    """
    _first_half(shear, foam_env)
    velocity = shear / "0.01" / FIELDS / "U"
    good = velocity.read_text()
    _spoil_first_velocity(velocity)
    out = _fails(
        shear, foam_env,
        "Fibre set horizontal, fibre 0: the fibre step gave a non-finite state",
        "time 0.011, sub-step 1 of 1 (dt = 0.001 s)",
        "Likely cause: dt = 0.001 s is",
        "the smallest translational response time of set horizontal (tau = m/A =",
        "Nothing was written for this time",
    )
    assert "0.011" not in [p.name for p in shear.iterdir()], out[-2000:]
    # the last complete time restarts
    velocity.write_text(good)
    run(["fiberIcoFoam"], shear, foam_env)
    assert written_times(shear)[-1] == "0.02"


def test_non_finite_state_with_explicit_moments_names_their_limit(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The cause names 2/omega_max of explicit elastic moments (docs/model.md 9.9,
    6.14e-7 s for 50 um x 1 mm cellulose segments at E = 10 GPa), here 163x below dt.

    The run blows up at its first sub-step (a segment at 545 m/s in a shear flow of
    at most 0.1 m/s): since issue 25 that non-physical state stops the run itself
    with the same cause (before, the run went on and only a spoilt velocity in its
    state gave the non-finite stop tested here)."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="1e-3", deltaT="1e-3", writeInterval="1e-3")
    write_cloud_properties(
        case, flow="type linear; G (0 1 0 0 0 0 0 0 0);",
        time_step="type fixed; deltaT 1e-4;",
        sets=fiber_set(
            "flexible",
            "shape zigzag; direction (1 0 0); angle 60;"
            " forces (viscousDrag dynamicDrag elasticJoints);"
            " elasticJoints { E 1e10; moments explicit; }",
            "type points; points ((0.05 0.05 0.05));",
        ),
    )
    run(["blockMesh"], case, foam_env)
    _fails(
        case, foam_env,
        "Fibre set flexible, fibre 0: the fibre step gave a non-physical state: segment",
        "sub-step 1 of 10 (dt = 0.0001 s)",
        "dt is 162.8 x the stability limit of explicit elastic moments 2/omega_max = 6.144e-07 s",
        "use elasticJoints { moments implicit; }",
    )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_stops_cleanly_and_restarts(
    sig: signal.Signals, shear: Path, foam_env: dict[str, str]
) -> None:
    """Before: SIGINT killed the run (during a write it left a half folder)."""
    set_control(shear, endTime="1000", writeInterval="0.005")
    log = shear / "log.fiberIcoFoam"
    with log.open("w") as out:
        proc = subprocess.Popen(
            ["fiberIcoFoam", "-case", str(shear)], env=foam_env, stdout=out,
            stderr=subprocess.STDOUT,
        )
        try:
            deadline = time.monotonic() + 60
            while not (shear / "0.05" / STATE).is_file():
                assert time.monotonic() < deadline and proc.poll() is None, log.read_text()
                time.sleep(0.05)
            proc.send_signal(sig)
            returncode = proc.wait(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    text = log.read_text()
    assert returncode == 128 + sig, text[-2000:]
    m = re.search(
        rf"fiberIcoFoam: stopped by {sig.name} at time (\S+); last complete time (\S+)\n",
        text,
    )
    assert m, text[-2000:]
    stopped, last = m.group(1), m.group(2)
    times = written_times(shear)
    assert times[-1] == last and float(last) <= float(stopped)
    # every written time is complete; the last one restarts
    for t in times:
        read_state(shear, t)
    end = f"{float(last) + 0.005:g}"
    set_control(shear, startFrom="latestTime", endTime=end)
    run(["fiberIcoFoam"], shear, foam_env)
    assert written_times(shear)[-1] == end


UNWRITABLE = {
    # a file in place of the VTK folder; the state of 0.01 is complete before
    "VTK/fiberCloud": ["0.01"],
    # a folder in place of a field file: the state of 0.01 stays incomplete
    "0.01/lagrangian/fiberCloud/omega": [],
}


@pytest.mark.parametrize("path", sorted(UNWRITABLE))
def test_unwritable_output_is_an_error(path: str, shear: Path, foam_env: dict[str, str]) -> None:
    """Before: the VTK output was skipped silently and a field file that could not be
    written was left out, exit 0. A file in place of a folder (or a folder in place of
    a file) makes it unwritable also for root (the tests may run as root)."""
    if path.startswith("VTK"):
        (shear / path).parent.mkdir(parents=True)
        (shear / path).write_text("not a folder\n")
    else:
        (shear / path).mkdir(parents=True)
    proc = run(["fiberIcoFoam"], shear, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert f"Cannot write \"{shear / path}" in out, out[-2000:]
    assert written_times(shear) == UNWRITABLE[path]


# --------------------------------------------------------------------------- #
# VTK
# --------------------------------------------------------------------------- #
def test_vtk_is_one_polyline_per_fibre(shear: Path, foam_env: dict[str, str]) -> None:
    """VTK/fiberCloud (I5) read by pyvista: one polyline of 2N points per fibre, the
    lagrangian names as point data, fiberId/setId/status as cell data; tubes of it.

    References: the segment end points r -+ l/2 z of the lagrangian state, the joint
    constraint (the end of segment i meets the start of segment i + 1), the series
    file lists the written times."""
    import json

    import pyvista as pv

    run(["fiberIcoFoam"], shear, foam_env)
    vtk = shear / "VTK" / "fiberCloud"
    series = json.loads((vtk / "fiberCloud.vtp.series").read_text())
    assert [(f["name"], f["time"]) for f in series["files"]] == [
        ("fiberCloud_0.01.vtp", 0.01), ("fiberCloud_0.02.vtp", 0.02)
    ]
    mesh = pv.read(vtk / "fiberCloud_0.02.vtp")
    state = read_state(shear, "0.02")
    n_fibres = sum(s.n_fibers for s in state.values())
    assert mesh.n_cells == n_fibres == 50 and mesh.n_points == 2 * 7 * n_fibres
    assert set(mesh.point_data) == {
        "centre", "axis", "U", "omega", "jointForce", "d", "l", "Re", "segmentId"
    }
    assert set(mesh.cell_data) == {"fiberId", "setId", "status"}
    lines = mesh.lines.reshape(n_fibres, 1 + 14)
    assert np.all(lines[:, 0] == 14)
    assert np.array_equal(lines[:, 1:].ravel(), np.arange(mesh.n_points))

    points = np.asarray(mesh.points).reshape(n_fibres, 7, 2, 3)
    centre = np.concatenate([s.centre for s in state.values()])
    axis = np.concatenate([s.axis for s in state.values()])
    half = 0.5e-3 * axis
    np.testing.assert_allclose(points[:, :, 0], centre - half, rtol=0, atol=1e-16)
    np.testing.assert_allclose(points[:, :, 1], centre + half, rtol=0, atol=1e-16)
    assert np.abs(points[:, 1:, 0] - points[:, :-1, 1]).max() < 1e-12 * 1e-3
    # both end points of a segment carry its value; fibre ids per cell
    U = np.asarray(mesh.point_data["U"]).reshape(n_fibres, 7, 2, 3)
    velocity = np.concatenate([s.velocity for s in state.values()])
    assert np.array_equal(U[:, :, 0], velocity)   # binary Float64: the same numbers
    assert np.array_equal(U[:, :, 0], U[:, :, 1])
    ids = np.concatenate([s.fiber_id for s in state.values()])
    assert np.array_equal(mesh.cell_data["fiberId"], ids)
    assert np.array_equal(mesh.cell_data["setId"], np.repeat([0, 1, 2], [17, 17, 16]))

    tubes = mesh.tube(radius=25e-6, n_sides=8)
    assert tubes.n_points > 0 and tubes.n_cells >= n_fibres


def test_sigkill_leaves_a_complete_state_or_a_refused_folder(
    shear: Path, foam_env: dict[str, str]
) -> None:
    """SIGKILL at arbitrary moments of a run that writes every step: the next start
    from the latest time either restarts (that state is complete) or refuses the
    folder by name (the cloud, or OpenFOAM when the flow fields were being written);
    removing it, the run restarts from the time before. Never a partial read or
    silently re-created fibres."""
    set_control(shear, endTime="1000", writeInterval="1e-3")
    for delay in (0.3, 0.45, 0.6):
        log = shear / "log.fiberIcoFoam"
        with log.open("w") as out:
            proc = subprocess.Popen(
                ["fiberIcoFoam", "-case", str(shear)], env=foam_env, stdout=out,
                stderr=subprocess.STDOUT,
            )
            time.sleep(delay)
            proc.kill()
            proc.wait()
        folders = sorted(
            (p for p in shear.iterdir() if re.fullmatch(r"[0-9.e+-]+", p.name) and p.name != "0"),
            key=lambda p: float(p.name),
        )
        assert folders, log.read_text()[-2000:]
        latest = folders[-1]
        set_control(shear, startFrom="latestTime", endTime=f"{float(latest.name) + 2e-3:g}")
        proc2 = run(["fiberIcoFoam"], shear, foam_env, check=False)
        out2 = proc2.stdout + proc2.stderr
        if proc2.returncode != 0:
            # refused by the cloud, or by OpenFOAM when the kill came while the
            # flow fields were written (e.g. cannot find file ".../<latest>/p")
            assert (
                f"Start time {latest.name}: the folder" in out2 and "Remove the folder" in out2
            ) or f'"{latest}/' in out2, out2[-2000:]
            shutil.rmtree(latest)
            run(["fiberIcoFoam"], shear, foam_env)
        assert "Restart: read 50 fibres" in (shear / "log.fiberIcoFoam").read_text()
        set_control(shear, startFrom="startTime", endTime="1000")
        for p in shear.iterdir():
            if p.is_dir() and re.fullmatch(r"[0-9.e+-]+", p.name) and p.name != "0":
                shutil.rmtree(p)
