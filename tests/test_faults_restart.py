"""Restarts refused when inconsistent, steady solvers detected, injection in 2D cases
(issues 24 and 25; docs/model.md section 10, docs/function-object.md).

The rules under test, and where each expected value comes from (none is taken from
the code under test):

- a steady solver (a SIMPLE loop: simpleFoam registers a ``simpleControl``, whatever
  its ``ddtSchemes``) or a pseudo-time ddt scheme of U (``ddt(U) steadyState``) with
  the ``fiberCloud`` function object is refused at start: the fibres would be stepped
  by the pseudo time step (1 s) through an unconverged flow (issue 25.9);
- a restart from fibre fields split or merged by OpenFOAM's ``reconstructPar`` (ascii
  at ``writePrecision``, 6 digits here) is a warning naming ``reconstructFiberCloud``
  (the state dictionary records the processors it was written by, 2, and the restart
  reads it on 1); after ``reconstructFiberCloud`` (17 digits) there is none (issue
  24.4); a reconstructed time whose processor1 state is missing (a run killed during
  its write: ``reconstructPar`` copies processor0's state dictionary) is refused,
  naming the processor (issue 25.10);
- a restart state that the cloud cannot have written is refused, naming the file and
  the entry, exit 1, nothing written (issue 25.11): two centres swapped (joints 18
  segment lengths apart; the cloud closes its joints to round-off, docs/model.md 7),
  an axis of length 3 (axes are unit vectors to round-off), a status outside FREE 0 /
  STUCK 1, a negative counter, a ``nextId`` not above every fibre id, two fibres with
  one id;
- a restart into a smaller mesh says it is a restart and that the mesh no longer holds
  the fibre (not "Move the placement"); two fibre clouds of one name in icoFoam name
  icoFoam, not fiberIcoFoam; OpenFOAM's ``vtkCloud`` selecting the fibre cloud (which
  it cannot write) is a warning naming the fibre cloud's own VTK output (issue 25,
  issue 24.3);
- injection through a patch of a one-cell-deep 2D case (a pitzDaily-like channel 1 mm
  deep, the stock cavity) runs: the fibres lie in the mid-plane of the case, their
  axes in the plane, the count is floor(rate t) (issue 24.1).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from test_function_object import DUCT_SETS, _duct, _functions
from test_parallel import DECOMPOSE, MPIRUN
from test_parallel_cloud import FV_SOLUTION, RTOL, _compare_sets

from foamfiber._results import read_state, written_times

from cloudcase import copy_tutorial, fiber_set, run, set_control, write_cloud_properties

pytestmark = pytest.mark.solver

STATE = Path("uniform") / "fiberCloudState"
FIELDS = Path("lagrangian") / "fiberCloud"
FIBRES = 'fibres { type fiberCloud; libs ("libfiberCloud.so"); }'


def _folders(case: Path) -> list[str]:
    return sorted(p.name for p in case.iterdir() if not p.name.startswith("log."))


def _refused(app: list[str], case: Path, env: dict[str, str], *messages: str) -> str:
    """Run ``app``: exit 1, every message in the output, no file or folder added."""
    before = _folders(case)
    proc = run(app, case, env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 1, f"exit {proc.returncode}\n{out[-3000:]}"
    for m in messages:
        assert m in out, f"{m!r} not in:\n{out[-3000:]}"
    assert _folders(case) == before
    return out


# --------------------------------------------------------------------------- #
# 25.9: steady solvers
# --------------------------------------------------------------------------- #
@pytest.fixture(scope="module")
def duct(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """The 10x10x10 duct of test_function_object (inlet, outlet; laminar) with its
    injected sets and the function object, 4 steps of 5 ms."""
    case = _duct(tmp_path_factory.mktemp("steady") / "case", foam_env, endTime="0.02")
    write_cloud_properties(case, flow="type interpolated;", sets=DUCT_SETS)
    return case


#: name: (solver, ddtSchemes)
STEADY = {
    "simpleFoam default steadyState": ("simpleFoam", "default steadyState;"),
    "simpleFoam default Euler": ("simpleFoam", "default Euler;"),
    "simpleFoam ddt(U) steadyState": ("simpleFoam", "default none; ddt(U) steadyState;"),
    "pimpleFoam ddt(U) steadyState": ("pimpleFoam", "default Euler; ddt(U) steadyState;"),
    "pimpleFoam bounded steadyState": ("pimpleFoam", "default bounded steadyState;"),
}


@pytest.mark.parametrize("variant", list(STEADY))
def test_steady_solver_is_refused(
    variant: str, duct: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Before: only ``ddtSchemes { default steadyState; }`` was refused; simpleFoam with
    ``default Euler`` (its SIMPLE loop has no ddt term) and ``ddt(U) steadyState`` ran,
    the fibres stepped by dt = 1 s of pseudo time."""
    app, ddt = STEADY[variant]
    case = shutil.copytree(duct, tmp_path / "case")
    if app == "simpleFoam":
        # as a SIMPLE case is set up: under-relaxed, pseudo time steps of 1 s
        with (case / "system" / "fvSolution").open("a") as f:
            f.write("relaxationFactors { equations { U 0.7; } fields { p 0.3; } }\n")
        set_control(case, deltaT="1", endTime="3", writeInterval="3")
    schemes = case / "system" / "fvSchemes"
    text = schemes.read_text()
    assert "ddtSchemes { default Euler; }" in text
    schemes.write_text(text.replace("ddtSchemes { default Euler; }", f"ddtSchemes {{ {ddt} }}"))
    cause = "a SIMPLE loop (simpleControl)" if app == "simpleFoam" else "(ddt(U) steadyState)"
    out = _refused(
        [app],
        case,
        foam_env,
        "Function object fibres (fiberCloud): the solver is steady",
        cause,
        "flow { type interpolated; frozen true; }",
    )
    assert "Time = " not in out


def test_transient_pimple_with_euler_still_runs(
    duct: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The control: pimpleFoam with Euler runs the fibres (4 steps, written at 0.02)."""
    case = shutil.copytree(duct, tmp_path / "case")
    set_control(case, writeInterval="4")
    run(["pimpleFoam"], case, foam_env)
    assert written_times(case) == ["0.02"]


# --------------------------------------------------------------------------- #
# restarts: the imposedShear box, 20 steps of 1 ms, written at 0.01 and 0.02
# --------------------------------------------------------------------------- #
@pytest.fixture()
def shear(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    """imposedShear (17 + 17 + 16 fibres of 7 segments of 1 mm, linear flow), run to
    0.01 and set to continue from there to 0.02."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.01", deltaT="1e-3", writeInterval="0.01")
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    set_control(case, startFrom="latestTime", endTime="0.02")
    return case


def _vectors(path: Path) -> tuple[str, np.ndarray, str]:
    """An ascii vector field file: the text before the values, the values, the rest."""
    text = path.read_text()
    m = re.search(r"\n(\d+)\n\(\n", text)
    assert m, path
    n = int(m.group(1))
    body = text[m.end() :]
    rows = body.split("\n")[:n]
    values = np.array([[float(x) for x in r.strip("()").split()] for r in rows])
    rest = "\n".join(body.split("\n")[n:])
    return text[: m.end()], values, rest


def _write_vectors(path: Path, head: str, values: np.ndarray, rest: str) -> None:
    rows = "\n".join("(" + " ".join(repr(float(x)) for x in v) + ")" for v in values)
    path.write_text(head + rows + "\n" + rest)


def _labels(path: Path) -> list[int]:
    """An ascii label field file (a list, or the uniform ``n{v}`` form)."""
    text = path.read_text()
    m = re.search(r"\n(\d+)\{(-?\d+)\}", text)
    if m:
        return [int(m.group(2))] * int(m.group(1))
    m = re.search(r"\n(\d+)\n\(\n(.*?)\n\)", text, flags=re.S)
    assert m, path
    return [int(x) for x in m.group(2).split()]


def _write_labels(path: Path, values: list[int]) -> None:
    text = path.read_text()
    body = f"\n{len(values)}\n(\n" + "\n".join(str(v) for v in values) + "\n)"
    new, n = re.subn(r"\n(\d+)\{(-?\d+)\}", lambda _: body, text, count=1)
    if not n:
        new, n = re.subn(r"\n(\d+)\n\(\n(.*?)\n\)", lambda _: body, text, count=1, flags=re.S)
    assert n == 1, path
    path.write_text(new)


def _swap_centres(d: Path) -> None:
    """Segment 3 of fibre 0 and of fibre 16 of set horizontal (the first values are the
    horizontal set's, in fibre-id order, 7 per fibre)."""
    head, c, rest = _vectors(d / FIELDS / "centre")
    c[[3, 16 * 7 + 3]] = c[[16 * 7 + 3, 3]]
    _write_vectors(d / FIELDS / "centre", head, c, rest)


def _long_axis(d: Path) -> None:
    head, z, rest = _vectors(d / FIELDS / "axis")
    z[2] *= 3
    _write_vectors(d / FIELDS / "axis", head, z, rest)


def _status(d: Path) -> None:
    s = _labels(d / FIELDS / "status")
    s[:7] = [7] * 7
    _write_labels(d / FIELDS / "status", s)


def _state_entry(d: Path, entry: str, value: str) -> None:
    """Set ``entry`` of set horizontal in the state dictionary."""
    path = d / STATE
    text = path.read_text()
    new, n = re.subn(
        rf"(\nhorizontal\s*\{{[^}}]*?\n\s*{entry}\s+)-?\d+;", rf"\g<1>{value};", text, count=1
    )
    assert n == 1, text[:3000]
    path.write_text(new)


def _duplicate_id(d: Path) -> None:
    """Fibre 16 of set horizontal gets id 15 (fibres 15 and 16 share it)."""
    ids = _labels(d / FIELDS / "fiberId")
    assert ids[16 * 7 : 17 * 7] == [16] * 7
    ids[16 * 7 : 17 * 7] = [15] * 7
    _write_labels(d / FIELDS / "fiberId", ids)


#: name: (damage to the written time 0.01, texts expected)
INCONSISTENT = {
    "centres swapped": (
        _swap_centres,
        [
            "0.01/lagrangian/fiberCloud/centre",
            "fibre 0",
            "joint 2",
            "segment lengths",
            "tolerance 0.01",
        ],
    ),
    "axis of length 3": (
        _long_axis,
        [
            "0.01/lagrangian/fiberCloud/axis",
            "fibre 0",
            "segment 2",
            "length 3",
            "not a unit vector",
        ],
    ),
    "status 7": (
        _status,
        ["0.01/lagrangian/fiberCloud/status", "fibre 0", "status 7", "0 (free) or 1 (stuck)"],
    ),
    "nRemoved -1": (
        lambda d: _state_entry(d, "nRemoved", "-1"),
        ["0.01/uniform/fiberCloudState", "horizontal.nRemoved", "= -1", "must be >= 0"],
    ),
    "nEscaped -2": (
        lambda d: _state_entry(d, "nEscaped", "-2"),
        ["0.01/uniform/fiberCloudState", "horizontal.nEscaped", "= -2", "must be >= 0"],
    ),
    "nextId below an id": (
        lambda d: _state_entry(d, "nextId", "3"),
        [
            "0.01/uniform/fiberCloudState",
            "horizontal.nextId",
            "= 3",
            "must be > 16, the largest fibre id",
        ],
    ),
    "two fibres with one id": (
        _duplicate_id,
        ["0.01/lagrangian/fiberCloud/fiberId", "fibre id 15", "2 fibres"],
    ),
}


@pytest.mark.parametrize("damage", list(INCONSISTENT))
def test_inconsistent_restart_state_is_refused(
    damage: str, shear: Path, foam_env: dict[str, str]
) -> None:
    """Before: every one of these restarted (exit 0), except the duplicated id, which
    stopped as 'segment 0 out of order'; a nextId below an id made the next restart's
    injected or written ids collide."""
    spoil, messages = INCONSISTENT[damage]
    spoil(shear / "0.01")
    _refused(["fiberIcoFoam"], shear, foam_env, "Restart from 0.01", *messages)
    # the checker reads the state as the solver does: the same refusal
    _refused(["checkFiberCloud"], shear, foam_env, *messages)


def test_consistent_restart_still_runs(shear: Path, foam_env: dict[str, str]) -> None:
    """The control: the undamaged state restarts (50 fibres) without a warning."""
    out = run(["fiberIcoFoam"], shear, foam_env).stdout
    assert "Restart: read 50 fibres" in out
    assert "reconstructFiberCloud" not in out
    assert written_times(shear) == ["0.01", "0.02"]


# --------------------------------------------------------------------------- #
# 24.4 / 25.10: restarts from reconstructPar's output
# --------------------------------------------------------------------------- #
def _parallel_to_first_write(case: Path, env: dict[str, str]) -> None:
    """The shear case (ascii, 6 digits) decomposed at np 2 and run to 0.01 in parallel;
    then set to continue from 0.01 in serial."""
    set_control(case, startFrom="startTime", endTime="0.01", writePrecision="6")
    shutil.rmtree(case / "0.01")
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], case, env)
    run([*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel"], case, env)
    assert (case / "processor1" / "0.01" / STATE).is_file()
    set_control(case, startFrom="latestTime", endTime="0.02")


def test_restart_from_reconstruct_par_warns(shear: Path, foam_env: dict[str, str]) -> None:
    """reconstructPar writes the fibre fields at writePrecision (6 digits) in processor
    order: the restart warns, naming reconstructFiberCloud; after reconstructFiberCloud
    (17 digits, serial order) it does not. Before: no word either way."""
    _parallel_to_first_write(shear, foam_env)
    run(["reconstructPar", "-latestTime"], shear, foam_env)
    probe = shutil.copytree(shear, shear.parent / "probe")
    out = run(["fiberIcoFoam"], probe, foam_env).stdout
    assert "Restart: read 50 fibres" in out
    flat = " ".join(out.split())
    assert "written by 2 processors" in flat, out[-3000:]
    assert "reconstructFiberCloud" in flat, out[-3000:]
    assert "not continue the trajectory bit for bit" in flat, out[-3000:]

    run(["reconstructFiberCloud", "-latestTime"], shear, foam_env)
    out = run(["fiberIcoFoam"], shear, foam_env).stdout
    assert "Restart: read 50 fibres" in out
    assert "reconstructFiberCloud" not in out


def test_restart_from_incomplete_processor_pieces_is_refused(
    shear: Path, foam_env: dict[str, str]
) -> None:
    """processor1's state dictionary of 0.01 missing (a rank killed during its write):
    reconstructPar copies processor0's into 0.01, and the serial restart read it
    without a word (before). Now refused, naming processor1's missing file."""
    _parallel_to_first_write(shear, foam_env)
    (shear / "processor1" / "0.01" / STATE).unlink()
    run(["reconstructPar", "-latestTime"], shear, foam_env)
    assert (shear / "0.01" / STATE).is_file()
    _refused(
        ["fiberIcoFoam"],
        shear,
        foam_env,
        "Restart from 0.01",
        "processor1/0.01/uniform/fiberCloudState",
        "written by 2 processors",
        "incomplete",
    )


# --------------------------------------------------------------------------- #
# messages
# --------------------------------------------------------------------------- #
def test_restart_into_a_smaller_mesh_says_so(shear: Path, foam_env: dict[str, str]) -> None:
    """The mesh scaled to half its size (the same cells, so the flow fields read): the
    fibres of the state lie outside it. Before: 'Move the placement (min/max/points)
    inside the domain', which a restart does not use."""
    run(["transformPoints", "-scale", "(0.5 0.5 0.5)"], shear, foam_env)
    out = _refused(
        ["fiberIcoFoam"],
        shear,
        foam_env,
        "Restart from 0.01: fibre set horizontal, fibre",
        "the mesh no longer contains it",
    )
    assert "Move the placement" not in out


def test_two_fibre_clouds_in_icofoam_name_icofoam(
    stock_cavity: Path, foam_env: dict[str, str]
) -> None:
    """Two fiberCloud function objects of one cloud in icoFoam. Before: 'fiberIcoFoam
    carries its own cloud' (the solver is icoFoam)."""
    case = stock_cavity
    run(["blockMesh"], case, foam_env)
    write_cloud_properties(
        case,
        flow="type interpolated;",
        sets=fiber_set(
            "a",
            "shape straight; direction (1 0 0);",
            "            type points; points ((0.05 0.05 0.005));",
        ),
    )
    _functions(case, FIBRES, FIBRES.replace("fibres {", "fibres2 {"))
    out = _refused(
        ["icoFoam"],
        case,
        foam_env,
        "this solver (icoFoam) already carries a fibre cloud named fiberCloud",
    )
    assert "fiberIcoFoam carries its own cloud" not in out


VTK_CLOUD = (
    'vtk { type vtkCloud; libs ("liblagrangianFunctionObjects.so"); clouds (fiberCloud); '
    "writeControl writeTime; }"
)


def test_vtk_cloud_on_the_fibre_cloud_warns(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """vtkCloud writes OpenFOAM's particle clouds only; on the fibre cloud it wrote
    nothing without a word (before). Now a warning in the solver and in the checker,
    naming the function object and the cloud's own VTK series."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.002", deltaT="1e-3", writeInterval="0.002")
    run(["blockMesh"], case, foam_env)
    _functions(case, VTK_CLOUD)
    for app in ("checkFiberCloud", "fiberIcoFoam"):
        out = " ".join(run([app], case, foam_env).stdout.split())
        assert "function object vtk (type vtkCloud)" in out, (app, out[-3000:])
        assert "VTK/fiberCloud/fiberCloud.vtp.series" in out, (app, out[-3000:])


# --------------------------------------------------------------------------- #
# 24.1: injection in one-cell-deep 2D cases
# --------------------------------------------------------------------------- #
def _header(cls: str, obj: str) -> str:
    return f"FoamFile {{ version 2.0; format ascii; class {cls}; object {obj}; }}\n"


#: a pitzDaily-like 2D channel: 0.1 m x 0.02 m, 1 mm deep (z from -0.5 to 0.5 mm, as
#: pitzDaily), 40 x 8 x 1 cells; inlet x = 0 (type patch), outlet x = 0.1
CHANNEL = {
    "system/blockMeshDict": _header("dictionary", "blockMeshDict")
    + """
vertices
(
    (0 0 -0.0005) (0.1 0 -0.0005) (0.1 0.02 -0.0005) (0 0.02 -0.0005)
    (0 0 0.0005) (0.1 0 0.0005) (0.1 0.02 0.0005) (0 0.02 0.0005)
);
blocks (hex (0 1 2 3 4 5 6 7) (40 8 1) simpleGrading (1 1 1));
boundary
(
    inlet { type patch; faces ((0 4 7 3)); }
    outlet { type patch; faces ((2 6 5 1)); }
    walls { type wall; faces ((3 7 6 2) (1 5 4 0)); }
    frontAndBack { type empty; faces ((0 3 2 1) (4 5 6 7)); }
);
""",
    "0/U": _header("volVectorField", "U")
    + """
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0.5 0 0);
boundaryField
{
    inlet { type fixedValue; value uniform (0.5 0 0); }
    outlet { type zeroGradient; }
    walls { type noSlip; }
    frontAndBack { type empty; }
}
""",
    "0/p": _header("volScalarField", "p")
    + """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    inlet { type zeroGradient; }
    outlet { type fixedValue; value uniform 0; }
    walls { type zeroGradient; }
    frontAndBack { type empty; }
}
""",
    "system/controlDict": _header("dictionary", "controlDict")
    + """
application fiberIcoFoam;
startFrom startTime; startTime 0; stopAt endTime; endTime 0.04; deltaT 2e-3;
writeControl timeStep; writeInterval 10; purgeWrite 0;
writeFormat ascii; writePrecision 10; writeCompression off;
timeFormat general; timePrecision 6; runTimeModifiable false;
""",
    "system/fvSchemes": _header("dictionary", "fvSchemes")
    + """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""",
    "system/fvSolution": _header("dictionary", "fvSolution")
    + """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }
    pFinal { $p; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; }
""",
    "constant/transportProperties": _header("dictionary", "transportProperties")
    + "nu [0 2 -1 0 0 0 0] 1e-4;\n",
}


def _injected(segments: int, patch: str, rate: float) -> str:
    text = fiber_set(
        "injected",
        f"segments {segments}; shape straight; direction (1 0 0);\n"
        f"        injection {{ type patch; patch {patch}; rate {rate}; orientation random; }}",
        "",
    )
    return re.sub(r"\n\s*placement\s*\{\s*\}", "", text)


def _check_in_plane(case: Path, time: str, mid_z: float, count: int, segments: int) -> None:
    s = read_state(case, time)["injected"]
    assert s.n_fibers + s.n_removed + s.n_escaped == count
    assert s.n_fibers > 0
    assert s.centre.shape == (s.n_fibers, segments, 3)
    np.testing.assert_allclose(s.centre[..., 2], mid_z, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.axis[..., 2], 0, rtol=0, atol=1e-12)
    # random in the plane: not all along one direction
    angles = np.arctan2(s.axis[:, 0, 1], s.axis[:, 0, 0])
    assert np.ptp(np.mod(angles, np.pi)) > 0.5


def test_injection_in_a_2d_channel(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """3 segments of 1 mm (bounding radius 1.5 mm) through the inlet of a channel 1 mm
    deep. Before: checkFiberCloud said ok, then fiberIcoFoam stopped at the first
    injection ('no point of the patch found at the fibre's bounding radius 0.0015 m
    from its edges in 10000 draws')."""
    case = tmp_path / "channel"
    for name, text in CHANNEL.items():
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text(text)
    run(["blockMesh"], case, foam_env)
    write_cloud_properties(case, flow="type interpolated;", sets=_injected(3, "inlet", 500))
    run(["checkFiberCloud"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    assert written_times(case) == ["0.02", "0.04"]
    _check_in_plane(case, "0.04", 0.0, math.floor(500 * 0.04 + 1e-9), 3)
    s = read_state(case, "0.04")["injected"]
    # inside the channel, and in the plane at least the bounding radius from the
    # inlet's ends (y = 0, 0.02) when injected
    assert np.all((s.centre[..., 1] > 0) & (s.centre[..., 1] < 0.02))


def test_injection_in_the_stock_cavity(stock_cavity: Path, foam_env: dict[str, str]) -> None:
    """The stock cavity (0.1 m, 10 mm deep), the lid made a patch (type patch): 10
    segments of 1 mm (bounding radius 5 mm, half the depth) injected through it, 100
    per second for 0.1 s. Before: stopped at the first injection."""
    case = stock_cavity
    bm = case / "system" / "blockMeshDict"
    text = bm.read_text()
    new = re.sub(r"(movingWall\s*\{\s*type\s+)wall;", r"\g<1>patch;", text)
    assert new != text
    bm.write_text(new)
    set_control(case, endTime="0.1")
    run(["blockMesh"], case, foam_env)
    write_cloud_properties(
        case,
        flow="type interpolated;",
        sets=_injected(10, "movingWall", 100),
        extra="wallInteraction rebound;",
    )
    run(["checkFiberCloud"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    assert written_times(case) == ["0.1"]
    _check_in_plane(case, "0.1", 0.005, math.floor(100 * 0.1 + 1e-9), 10)


EXAMPLES = Path("/usr/share/doc/openfoam-examples/examples")


def test_injection_in_the_stock_pitzdaily(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The stock pitzDaily of pimpleFoam (RAS, 1 mm deep) with the function object: 3
    segments of 1 mm injected through its inlet, 5000 per second for 20 steps of 0.1 ms.
    Before: stopped at the first injection."""
    src = EXAMPLES / "incompressible" / "pimpleFoam" / "RAS" / "pitzDaily"
    if not src.is_dir():
        reason = f"{src}: Debian's openfoam-examples is not installed (./Allsetup installs it)"
        if os.environ.get("FOAMFIBER_REQUIRE_BUILD") == "1":
            pytest.fail(reason)
        pytest.skip(reason)
    case = shutil.copytree(src, tmp_path / "pitzDaily")
    set_control(
        case, endTime="0.002", writeInterval="0.002", adjustTimeStep="no", startFrom="startTime"
    )
    run(["blockMesh"], case, foam_env)
    write_cloud_properties(case, flow="type interpolated;", sets=_injected(3, "inlet", 5000))
    _functions(case, FIBRES)
    run(["checkFiberCloud"], case, foam_env)
    run(["pimpleFoam"], case, foam_env)
    assert written_times(case) == ["0.002"]
    _check_in_plane(case, "0.002", 0.0, math.floor(5000 * 0.002 + 1e-9), 3)


def _channel(root: Path, env: dict[str, str]) -> Path:
    case = root / "channel"
    for name, text in CHANNEL.items():
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text(text)
    run(["blockMesh"], case, env)
    return case


#: name: (the injected set's entries, texts expected from checkFiberCloud)
INJECTION_REFUSALS = {
    "patch too narrow": (
        "segments 30; shape straight; direction (1 0 0);\n"
        "        injection { type patch; patch inlet; rate 500; }",
        [
            "fiberSets.injected.injection.patch' = inlet",
            "bounding radius 0.015 m",
            "too narrow for these fibres",
        ],
    ),
    "shape out of the plane": (
        "shape zigzag; direction (1 0 0); normal (0 1 0); angle 90;\n"
        "        injection { type patch; patch inlet; rate 500; }",
        ["Fibre set injected: injection into a 2D case", "empty direction z", "does not lie in it"],
    ),
    "fixed across the plane": (
        "shape straight; direction (0 0 1);\n"
        "        injection { type patch; patch inlet; rate 500; orientation fixed; }",
        ["injection into a 2D case", "orientation fixed"],
    ),
    "empty patch": (
        "shape straight; direction (1 0 0);\n"
        "        injection { type patch; patch frontAndBack; rate 500; }",
        ["patch' = frontAndBack: an empty patch"],
    ),
}


@pytest.mark.parametrize("refusal", list(INJECTION_REFUSALS))
def test_injection_refused_at_check_time(
    refusal: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """What cannot be injected is refused when the injector is built, so checkFiberCloud
    says so (exit 1), and the solver writes nothing. Before: checkFiberCloud said ok for
    all four, and fiberIcoFoam stopped at the first injection ('no point of the patch
    found ... in 10000 draws' for the first three: the 1 mm depth counted as the patch's
    width; 'segment 1 of injected fibre 0 is outside the mesh' through the empty patch)."""
    body, messages = INJECTION_REFUSALS[refusal]
    case = _channel(tmp_path, foam_env)
    text = fiber_set("injected", body, "")
    write_cloud_properties(
        case, flow="type interpolated;", sets=re.sub(r"\n\s*placement\s*\{\s*\}", "", text)
    )
    _refused(["checkFiberCloud"], case, foam_env, *messages)
    _refused(["fiberIcoFoam"], case, foam_env, *messages)
    # foamfiber validate asks checkFiberCloud: the same refusal
    foamfiber = shutil.which("foamfiber", path=foam_env["PATH"])
    assert foamfiber
    proc = subprocess.run(
        [foamfiber, "validate", str(case)], env=foam_env, capture_output=True, text=True
    )
    out = " ".join((proc.stdout + proc.stderr).split())
    assert proc.returncode == 1, out[-2000:]
    assert messages[-1] in out, out[-2000:]


def test_injection_in_a_2d_channel_in_parallel(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The channel's injection at np 2 (cut at y = 0.01, across the inlet, so that each
    processor holds half of the patch's faces): fibre k is the same fibre in
    any decomposition (the mid-plane from the global bounds, the patch gathered on every
    processor), so the reconstructed states equal the serial run's (binary output,
    linear solvers to 1e-13: the flows agree to round-off; RTOL of
    test_parallel_cloud)."""
    serial = _channel(tmp_path / "serial", foam_env)
    (serial / "system" / "fvSolution").write_text(FV_SOLUTION)
    set_control(serial, writeFormat="binary", writePrecision="17")
    write_cloud_properties(serial, flow="type interpolated;", sets=_injected(3, "inlet", 500))
    par = shutil.copytree(serial, tmp_path / "par")
    run(["fiberIcoFoam"], serial, foam_env)
    (par / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=1, ny=2)
    )
    run(["decomposePar"], par, foam_env)
    run([*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel"], par, foam_env)
    run(["reconstructPar"], par, foam_env)
    assert written_times(par) == written_times(serial) == ["0.02", "0.04"]
    for t in ("0.02", "0.04"):
        worst = _compare_sets(read_state(serial, t), read_state(par, t), f"np 2 t={t}")
        assert worst <= RTOL
    assert read_state(par, "0.04")["injected"].n_fibers == 20
    # both processors hold fibres (segments in both parts)
    for proc in ("processor0", "processor1"):
        assert (par / proc / "0.04" / FIELDS / "centre").is_file(), proc


def test_parallel_restart_from_decompose_par_warns(shear: Path, foam_env: dict[str, str]) -> None:
    """The serial state of 0.01 (ascii, 10 digits) split by decomposePar alone: the
    parallel restart warns, naming decomposeFiberCloud (written by 1 processor, read by
    2); after decomposeFiberCloud it does not. Before: no word."""
    (shear / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-latestTime"], shear, foam_env)
    cmd = [*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel"]
    probe = shutil.copytree(shear, shear.parent / "probe")
    out = " ".join(run(cmd, probe, foam_env).stdout.split())
    assert "Restart: read 50 fibres" in out
    assert "written by 1 processor and is read by 2" in out, out[-3000:]
    assert "split by decomposePar" in out, out[-3000:]
    assert "decomposeFiberCloud -time 0.01" in out, out[-3000:]

    run(["decomposeFiberCloud", "-latestTime"], shear, foam_env)
    out = run(cmd, shear, foam_env).stdout
    assert "Restart: read 50 fibres" in out
    assert "decomposeFiberCloud" not in out
