"""Optional per-segment outputs: ``output { fields (fluidForce fluidTorque); }``.

The cloud's registry of per-segment arrays (``fiberSet::forEachField``) holds
fields allocated only when ``output.fields`` of ``constant/fiberCloudProperties``
selects them: the hydrodynamic force and torque on each segment from the fluid.

- a case selecting both writes ``fluidForce`` and ``fluidTorque`` at every write
  time (one vector per segment, listed in the state dictionary's ``fields``) and
  as point data of the VTK file; the state fields a case writes anyway
  (centre, axis, ...) are byte-identical to those of the same case without the
  selection, and the selection costs memory in the cloud's plan only when made;
- a case that does not select them writes no such file and no such VTK array;
- they are outputs, not read at a restart: a restart from a time that has them
  continues bit for bit; a time folder rewritten without the selection loses
  the stale files (so no state mixes two runs);
- a wrong (or repeated) name is refused, naming ``output.fields`` and the valid
  names, by the solver (non-zero exit, nothing written), by ``checkFiberCloud``
  (the same reading code) and so by ``foamfiber validate``;
- in parallel the migration records carry the outputs: each processor writes
  one per segment it holds, and the reconstructed state one per segment.

The values (the force and torque of the last step) are checked once the core
computes them (helper A of issue 20; the lead connects the two).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_field

from cloudcase import copy_tutorial, expect_clean_failure, run, set_control

pytestmark = pytest.mark.solver

FIELDS = Path("lagrangian") / "fiberCloud"
OUTPUTS = ("fluidForce", "fluidTorque")
ALWAYS = (
    "centre",
    "axis",
    "U",
    "omega",
    "jointForce",
    "setId",
    "fiberId",
    "segmentId",
    "status",
    "d",
    "l",
    "Re",
)


def _shear(tmp: Path, name: str, fields: str | None) -> Path:
    """imposedShear (50 fibres of 7 segments, linear flow), 20 steps, written at
    0.01 and 0.02; ``output.fields`` as given (None: no entry)."""
    case = copy_tutorial("imposedShear", tmp / name)
    set_control(case, endTime="0.02", deltaT="1e-3", writeInterval="0.01")
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    entry = "" if fields is None else f"\n    fields      {fields};"
    new, count = re.subn(
        r"output\s*\{[^}]*\}",
        f"output\n{{\n    vtk         true;\n    log         true;{entry}\n}}",
        text,
        count=1,
    )
    assert count == 1
    props.write_text(new)
    return case


def _state_fields(case: Path, time: str) -> list[str]:
    text = (case / time / "uniform" / "fiberCloudState").read_text()
    m = re.search(r"^fields\s+\d*\s*\(([^)]*)\)", text, re.M)
    assert m, text[:2000]
    return m.group(1).split()


def _vtk_arrays(case: Path, time: str) -> list[str]:
    raw = (case / "VTK" / "fiberCloud" / f"fiberCloud_{time}.vtp").read_bytes()
    head = raw[: raw.index(b"<AppendedData")].decode()
    return re.findall(r'<DataArray type="[^"]+" Name="([^"]+)"', head)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> dict[str, Path]:
    """The same case with both outputs selected and without the entry."""
    tmp = tmp_path_factory.mktemp("outputs")
    cases = {
        "with": _shear(tmp, "with", "(fluidForce fluidTorque)"),
        "without": _shear(tmp, "without", None),
    }
    for case in cases.values():
        run(["blockMesh"], case, foam_env)
        run(["fiberIcoFoam"], case, foam_env)
    return cases


def test_selected_outputs_are_written_in_state_and_vtk(runs: dict[str, Path]) -> None:
    case = runs["with"]
    for time in ("0.01", "0.02"):
        names = _state_fields(case, time)
        assert set(OUTPUTS) <= set(names), names
        centre = read_field(case / time / FIELDS / "centre")
        assert centre.shape == (50 * 7, 3)
        for name in OUTPUTS:
            values = read_field(case / time / FIELDS / name)
            assert values.shape == centre.shape, (name, values.shape)
            assert np.all(np.isfinite(values))
        assert set(OUTPUTS) <= set(_vtk_arrays(case, time))
    # the order of the state's fields: the registry's (the outputs after the
    # vectors written today, before the labels)
    names = _state_fields(case, "0.02")
    assert names[: names.index("fluidForce")] == ["centre", "axis", "U", "omega", "jointForce"]
    assert names[names.index("fluidForce") + 1] == "fluidTorque"


def test_outputs_not_selected_are_not_written(runs: dict[str, Path]) -> None:
    case = runs["without"]
    for time in ("0.01", "0.02"):
        files = {p.name for p in (case / time / FIELDS).iterdir()}
        assert not files & set(OUTPUTS), files
        assert set(ALWAYS) <= files
        assert not set(OUTPUTS) & set(_state_fields(case, time))
        assert not set(OUTPUTS) & set(_vtk_arrays(case, time))


def test_selection_changes_no_other_output(runs: dict[str, Path]) -> None:
    for time in ("0.01", "0.02"):
        for name in (*ALWAYS, "positions"):
            a = (runs["with"] / time / FIELDS / name).read_bytes()
            b = (runs["without"] / time / FIELDS / name).read_bytes()
            assert a == b, (time, name)


def test_selection_is_planned_memory(
    runs: dict[str, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    # the memory plan counts the selected arrays (2 vectors per segment in the
    # state, and their VTK copies): a machine of 1 byte refuses both cases,
    # naming the bytes per segment, which grow by the selection
    per_segment = {}
    for key, case in runs.items():
        env = dict(foam_env, FOAMFIBER_MEM_AVAILABLE="1")
        proc = subprocess.run(
            ["checkFiberCloud", "-case", str(case)],
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0, out[-2000:]
        m = re.search(r"\((\d+) bytes per segment", out)
        assert m, out[-2000:]
        per_segment[key] = int(m.group(1))
    # 2 vectors in the set, 2 in the write's collection, and 2 x 2 copies of
    # 3 doubles on both end points in the VTK data: 2 * (24 + 24 + 48) bytes
    assert per_segment["with"] - per_segment["without"] == 2 * (24 + 24 + 48)


def test_outputs_are_not_read_at_restart(runs: dict[str, Path], foam_env: dict[str, str]) -> None:
    case = runs["with"]
    other = case.parent / "with_restarted"
    shutil.copytree(case, other)
    shutil.rmtree(other / "0.02")
    # a damaged output field does not stop a restart: it is not read
    (other / "0.01" / FIELDS / "fluidForce").write_text("not a field\n")
    set_control(other, startFrom="latestTime")
    run(["fiberIcoFoam"], other, foam_env)
    assert "Restart: read 50 fibres from 0.01" in (other / "log.fiberIcoFoam").read_text()
    for name in (*ALWAYS, *OUTPUTS):
        a = (case / "0.02" / FIELDS / name).read_bytes()
        b = (other / "0.02" / FIELDS / name).read_bytes()
        assert a == b, name


def test_rewrite_without_selection_removes_stale_outputs(
    runs: dict[str, Path], foam_env: dict[str, str]
) -> None:
    case = runs["with"]
    other = case.parent / "with_then_without"
    shutil.copytree(case, other)
    props = other / "constant" / "fiberCloudProperties"
    props.write_text(props.read_text().replace("    fields      (fluidForce fluidTorque);\n", ""))
    assert "fluidForce" not in props.read_text()
    set_control(other, startFrom="startTime", startTime="0.01")
    run(["fiberIcoFoam"], other, foam_env)
    files = {p.name for p in (other / "0.02" / FIELDS).iterdir()}
    assert not files & set(OUTPUTS), files
    assert set(ALWAYS) <= files


@pytest.mark.parametrize("fields", ["(fluidForce wallForce)", "(fluidForce fluidForce)"])
def test_bad_output_field_is_refused_by_solver_and_checker(
    tmp_path: Path, foam_env: dict[str, str], fields: str, capsys: pytest.CaptureFixture[str]
) -> None:
    case = _shear(tmp_path, "bad", fields)
    run(["blockMesh"], case, foam_env)
    bad = "wallForce" if "wallForce" in fields else "fluidForce"
    expect_clean_failure(case, foam_env, f"Entry 'output.fields' = 2{fields}")
    out = (case / "log.fiberIcoFoam").read_text()
    assert f"field '{bad}'" in out
    assert (
        "Valid fields: 7(fluidForce fluidTorque contactForce contacts contactsSelf"
        " contactFibers alphaFibres)" in out
    )
    proc = subprocess.run(
        ["checkFiberCloud", "-case", str(case)],
        env=foam_env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode != 0
    lines = [
        line for line in proc.stdout.splitlines() if line.startswith("checkFiberCloud: error:")
    ]
    assert len(lines) == 1, proc.stdout[-2000:]
    assert "output.fields" in lines[0] and "fluidForce fluidTorque" in lines[0]
    assert "fiberCloudProperties" in lines[0]
    # foamfiber validate asks checkFiberCloud: the same refusal
    from foamfiber._cli import main

    capsys.readouterr()
    assert main(["validate", str(case)]) != 0
    err = capsys.readouterr().err
    assert "output.fields" in err and "fluidForce fluidTorque" in err, err[-2000:]


def test_outputs_migrate_with_their_fibres(tmp_path: Path, foam_env: dict[str, str]) -> None:
    # the parallel shear box of test_parallel_cloud (fibres cross the cut x =
    # 0.05 of 2 processors) with the outputs selected: the migration records
    # carry them (a record of another size is refused), each processor writes
    # one per segment it holds, and reconstructPar/reconstructFiberCloud give
    # one per segment of the cloud
    from test_parallel_cloud import SHEAR_SETS, SIMPLE2, _box, _decompose, _mpirun, _owner_changes

    from cloudcase import write_cloud_properties

    case = _box(tmp_path / "par", foam_env, outlet=False)
    write_cloud_properties(
        case,
        flow="type linear; U0 (-0.5 0.2 0); G (0 10 0 0 0 0 0 0 0);",
        sets=SHEAR_SETS,
        extra="wallInteraction stick;\noutput { fields (fluidForce fluidTorque); }\n",
    )
    # written every 5 steps: fibres seen crossing the cut between two writes
    set_control(case, writeInterval="0.005")
    _decompose(case, foam_env, SIMPLE2)
    _mpirun(case, foam_env, 2)
    held = 0
    for proc in ("processor0", "processor1"):
        folder = case / proc / "0.05" / FIELDS
        centre = read_field(folder / "centre")
        held += len(centre)
        for name in OUTPUTS:
            assert read_field(folder / name).shape == centre.shape, (proc, name)
    assert held == 16 * 7
    run(["reconstructPar"], case, foam_env)
    assert _owner_changes(case) > 0
    run(["reconstructFiberCloud"], case, foam_env)
    for name in OUTPUTS:
        assert read_field(case / "0.05" / FIELDS / name).shape == (16 * 7, 3)
    assert set(OUTPUTS) <= set(_state_fields(case, "0.05"))


@pytest.mark.parametrize("scheme", ["projected", "extrapolated"])
def test_fluid_force_of_settling_fibres_carries_their_weight(
    scheme: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Analytic value: straight fibres settling in a quiescent liquid reach their
    terminal velocity, where the fluid force on every segment carries its weight less
    buoyancy, F_h = -(m - rho_f V) g (the segments of this model do not interact
    hydrodynamically, so every segment of a straight fibre falls alike and the joint
    forces vanish). Water (rho_f 1000, nu 1e-6), cellulose (1380), g = -9.81 y;
    the response time m/A is 1-2 ms, the run 0.1 s (200 steps of 0.5 ms, each
    shrinking the distance to the terminal state by 1.25 or more): within 1e-9 of
    the weight. The torque on each segment is zero to the same
    tolerance. The extrapolated scheme's output is the Richardson mean over the step."""
    case = _shear(tmp_path, "settle", "(fluidForce fluidTorque)")
    set_control(case, endTime="0.1", deltaT="5e-4", writeInterval="0.1")
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    text = re.sub(r"rhoFluid\s+[^;]+;", "rhoFluid 1000;\ng (0 -9.81 0);", text, count=1)
    text = re.sub(r"G\s+\([^)]*\);", "G (0 0 0  0 0 0  0 0 0);", text, count=1)
    text = re.sub(r"forces\s+\([^)]*\);", "forces (viscousDrag strainTorque gravity);", text)
    text = re.sub(r"initialVelocity\s+\w+;", f"initialVelocity zero;\n    scheme {scheme};", text)
    props.write_text(text)
    tp = case / "constant" / "transportProperties"
    tp.write_text(re.sub(r"\nnu\s+[^;]+;", "\nnu 1e-06;", tp.read_text()))
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    force = read_field(case / "0.1" / FIELDS / "fluidForce")
    torque = read_field(case / "0.1" / FIELDS / "fluidTorque")
    set_id = read_field(case / "0.1" / FIELDS / "setId").astype(int)
    d, length, rho_s, rho_f = 50e-6, 1e-3, 1380.0, 1000.0
    volume = np.pi * d**2 / 4 * length
    weight = (rho_s - rho_f) * volume * 9.81
    straight = set_id < 2  # the sets horizontal and vertical (zigzag: 2)
    assert straight.sum() == 34 * 7
    expect = np.array([0.0, weight, 0.0])
    np.testing.assert_allclose(force[straight], np.tile(expect, (straight.sum(), 1)),
                               rtol=0, atol=1e-9 * weight)
    assert np.abs(torque[straight]).max() < 1e-9 * weight * length
