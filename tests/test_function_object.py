"""The fibre cloud as a function object in OpenFOAM's own solvers, and continuous
injection (issue 15).

``functions { fibres { type fiberCloud; libs ("libfiberCloud.so"); } }`` in
Debian's ``icoFoam``, ``pimpleFoam`` and ``simpleFoam``; fibre sets with
``injection { type patch; ... }``. Small cases (the cavity tutorial at 20x20, a
10x10x10 box with an inlet and an outlet, the imposedShear box), a few seconds
each. The reference of every test is in its docstring:

- fiberIcoFoam on the same case (the same model in a solver whose loop runs the
  cloud itself): icoFoam + function object must write the same files, byte for byte;
- the numpy reference (``foamfiber.run_reference``) in a linear flow;
- analytic counts (floor(rate (t - start)), conservation of the fibre count),
  the geometry of ``fiberInjector.H`` (orientation, centre at the bounding
  radius from the patch plane) and the mass of cylindrical segments;
- the serial run, for the parallel runs (decomposition independence);
- the solver's refusals: a non-zero exit and the message, no time written.
"""

from __future__ import annotations

import filecmp
import math
import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from test_parallel import DECOMPOSE, MPIRUN
from test_parallel_cloud import FV_SOLUTION, _compare_sets
from test_parallel_cloud import _same_files as _same_as_serial

from foamfiber import merged_set, read_dictionary
from foamfiber._refcase import run_reference
from foamfiber._results import FiberSetState, read_state, written_times

from cloudcase import (
    coarsen_cavity,
    copy_tutorial,
    fiber_set,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

#: the function object, as a user adds it to system/controlDict
FIBRES = 'fibres { type fiberCloud; libs ("libfiberCloud.so"); }'

#: OpenFOAM's cloudInfo on the fibre cloud (after the fibres: it reports the
#: cloud of the step just evolved)
CLOUD_INFO = (
    'info { type cloudInfo; libs ("liblagrangianFunctionObjects.so"); clouds (fiberCloud); }'
)

#: the cloud's dictionary
PROPS = "constant/fiberCloudProperties"

#: a parallel run of these cases takes a few seconds; one still going after this
#: hangs (a deadlock) and is stopped
TIMEOUT = float(os.environ.get("FOAMFIBER_TEST_MPI_TIMEOUT", "90"))


# --------------------------------------------------------------------------- #
# cases
# --------------------------------------------------------------------------- #
def _header(cls: str, obj: str) -> str:
    return f"FoamFile {{ version 2.0; format ascii; class {cls}; object {obj}; }}\n"


#: the box 0.1 m x 0.1 m x 0.1 m (10 x 10 x 10 cells), inlet x = 0, outlet x = 0.1
DUCT_MESH = _header("dictionary", "blockMeshDict") + """
scale 0.1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1));
blocks (hex (0 1 2 3 4 5 6 7) (10 10 10) simpleGrading (1 1 1));
boundary
(
    inlet { type patch; faces ((0 4 7 3)); }
    outlet { type patch; faces ((2 6 5 1)); }
    walls { type wall; faces ((3 7 6 2) (1 5 4 0) (0 3 2 1) (4 5 6 7)); }
);
"""

DUCT_FILES = {
    "0/U": _header("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0.5 0 0);
boundaryField
{
    inlet { type fixedValue; value uniform (0.5 0 0); }
    outlet { type zeroGradient; }
    walls { type noSlip; }
}
""",
    "0/p": _header("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    inlet { type zeroGradient; }
    outlet { type fixedValue; value uniform 0; }
    walls { type zeroGradient; }
}
""",
    "system/controlDict": _header("dictionary", "controlDict") + f"""
application pimpleFoam;
startFrom startTime;
startTime 0;
stopAt endTime;
endTime 0.3;
deltaT 5e-3;
writeControl timeStep;
writeInterval 20;
purgeWrite 0;
writeFormat binary;
writePrecision 17;
writeCompression off;
timeFormat general;
timePrecision 6;
runTimeModifiable false;
functions {{ {FIBRES} }}
""",
    "system/fvSchemes": _header("dictionary", "fvSchemes") + """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    default none;
    div(phi,U) Gauss upwind;
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""",
    "system/fvSolution": _header("dictionary", "fvSolution") + """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-12; relTol 0; }
    pFinal { $p; }
    "U|UFinal" { solver PBiCGStab; preconditioner DILU; tolerance 1e-12; relTol 0; }
}
PIMPLE { nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 0; }
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; }
SIMPLE { nNonOrthogonalCorrectors 0; consistent yes; }
""",
    "constant/transportProperties": _header("dictionary", "transportProperties")
    + "transportModel Newtonian;\nnu 1.5e-05;\n",
    "constant/turbulenceProperties": _header("dictionary", "turbulenceProperties")
    + "simulationType laminar;\n",
}


def _duct(case: Path, env: dict[str, str], **control: str) -> Path:
    """The box with an inlet (x = 0, 0.5 m/s) and an outlet (x = 0.1) for pimpleFoam
    (laminar, nu 1.5e-5) with the function object; its mesh. 0.3 s in steps of 5 ms,
    binary output every 20 steps (0.1, 0.2, 0.3); ``control``: controlDict entries
    set before blockMesh (so that the mesh is written as decomposePar writes it)."""
    (case / "system").mkdir(parents=True)
    (case / "system" / "blockMeshDict").write_text(DUCT_MESH)
    for name, text in DUCT_FILES.items():
        (case / name).parent.mkdir(parents=True, exist_ok=True)
        (case / name).write_text(text)
    set_control(case, **control)
    run(["blockMesh"], case, env)
    return case


def _functions(case: Path, *entries: str) -> None:
    """Replace (or add) the ``functions`` of ``system/controlDict``."""
    path = case / "system" / "controlDict"
    text = re.sub(r"\nfunctions\s*\{.*\}\s*$", "\n", path.read_text(), flags=re.S)
    path.write_text(text + "\nfunctions { " + " ".join(entries) + " }\n")


def _injection(patch: str, rate: float, start: float, end: float | None = None,
               orientation: str = "random", seed: int = 1) -> str:
    stop = "" if end is None else f" end {end};"
    return (f"injection {{ type patch; patch {patch}; rate {rate}; start {start};{stop}"
            f" orientation {orientation}; seed {seed}; }}")


def _injected_set(name: str, body: str, injection: str, placement: str | None = None) -> str:
    """A ``fiberSets`` entry with ``injection`` (and an initial ``placement``, or none)."""
    if placement is not None:
        return fiber_set(name, f"{body}\n        {injection}", placement)
    text = fiber_set(name, f"{body}\n        {injection}", "")
    return re.sub(r"\n\s*placement\s*\{\s*\}", "", text)


def _mpirun(app: str, case: Path, env: dict[str, str], n: int) -> str:
    """``mpirun -np n app -parallel``; its output (log kept); stopped after TIMEOUT."""
    cmd = [*MPIRUN, "-np", str(n), app, "-parallel", "-case", str(case)]
    proc = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True,
    )
    try:
        out, _ = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGTERM)
        out, _ = proc.communicate()
        raise AssertionError(f"{' '.join(cmd)}: no end after {TIMEOUT:g} s:\n{out[-3000:]}"
                             ) from None
    (case / f"log.{app}").write_text(out)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed ({proc.returncode}):\n{out[-4000:]}"
    assert f"nProcs : {n}" in out
    return out


def _decompose(case: Path, env: dict[str, str], n: int, nx: int, ny: int) -> None:
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=n, method="simple", nx=nx, ny=ny)
    )
    run(["decomposePar", "-force"], case, env)


# --------------------------------------------------------------------------- #
# comparing and reading
# --------------------------------------------------------------------------- #
def _fibre_files(case: Path, time: str) -> list[str]:
    """The fibre files of a written time, relative to the time folder."""
    folder = case / time
    files = sorted(str(p.relative_to(folder)) for p in (folder / "lagrangian").rglob("*")
                   if p.is_file())
    return [*files, "uniform/fiberCloudState"]


def _same_files(a: Path, b: Path, times: list[str], names: list[str], label: str) -> None:
    """Assert the files ``names`` (and every fibre file) of ``times`` byte-identical."""
    for t in times:
        want = _fibre_files(a, t)
        assert _fibre_files(b, t) == want, f"{label} t={t}: other fibre files"
        for name in [*want, *names]:
            assert filecmp.cmp(a / t / name, b / t / name, shallow=False), (
                f"{label} t={t}: {name} differs"
            )


def _per_set_lines(log: str) -> list[tuple[float, dict[str, tuple[int, ...]]]]:
    """The ``fiberCloud: per set:`` lines of a log with the time of the step before
    each: (t, {set: (fibres, injected now, injected in all, escaped, removed)})."""
    out: list[tuple[float, dict[str, tuple[int, ...]]]] = []
    t = math.nan
    item = re.compile(
        r"(\w+) \(fibres (\d+), injected (\d+) now, (\d+) in all, escaped (\d+), "
        r"removed (\d+)\)"
    )
    for line in log.splitlines():
        if line.startswith("Time = "):
            t = float(line.split()[-1])
        elif line.startswith("fiberCloud: per set:"):
            sets = {m[0]: tuple(int(x) for x in m[1:]) for m in item.findall(line)}
            out.append((t, sets))
    return out


def _set_entries(case: Path, name: str) -> dict[str, object]:
    props = read_dictionary(case / "constant" / "fiberCloudProperties")
    entries, _ = merged_set(props, name)
    return dict(entries)


# --------------------------------------------------------------------------- #
# 1. icoFoam + function object == fiberIcoFoam, byte for byte
# --------------------------------------------------------------------------- #
def _restart(case: Path, dst: Path, time: str, app: str, env: dict[str, str]) -> Path:
    """A copy of a finished run without the times after ``time``, run on from it."""
    copy = shutil.copytree(case, dst)
    for t in written_times(case):
        if float(t) > float(time):
            shutil.rmtree(copy / t)
    set_control(copy, startFrom="latestTime")
    log = run([app], copy, env).stdout
    assert "Restart: read" in log, log[-2000:]
    return copy


def test_icofoam_equals_fibericofoam(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Debian's icoFoam with the function object writes the fibre files and U of
    fiberIcoFoam byte for byte at every write time of the cavity tutorial (20x20,
    0.4 s), and again after a restart of both from 0.2.

    Reference: fiberIcoFoam (its loop evolves the cloud after the flow solution of
    each step; the function object runs at the start of the next step).
    """
    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.4", writeInterval="0.1")
    run(["blockMesh"], case, foam_env)
    fo = shutil.copytree(case, tmp_path / "fo")
    _functions(fo, FIBRES)
    run(["fiberIcoFoam"], case, foam_env)
    log = run(["icoFoam"], fo, foam_env).stdout
    assert "constructing the fibre cloud fiberCloud" in log
    times = written_times(case)
    assert times == written_times(fo) == ["0.1", "0.2", "0.3", "0.4"]
    _same_files(case, fo, times, ["U", "p", "phi"], "icoFoam + FO vs fiberIcoFoam")
    # the fibres moved (not a comparison of initial states)
    a, b = read_state(case, "0.1"), read_state(case, "0.4")
    assert max(float(np.abs(b[s].centre - a[s].centre).max()) for s in a) > 1e-4
    # restart both from 0.2
    r_ico = _restart(case, tmp_path / "restart_fiberIcoFoam", "0.2", "fiberIcoFoam", foam_env)
    r_fo = _restart(fo, tmp_path / "restart_fo", "0.2", "icoFoam", foam_env)
    _same_files(r_ico, r_fo, ["0.3", "0.4"], ["U", "p", "phi"], "restarted from 0.2")


def test_two_clouds_by_name(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Two function objects in one icoFoam run, the clouds fiberCloud and fibres2
    (entry cloud: constant/fibres2Properties, the same dictionary), on the cavity:
    each writes its own lagrangian/<cloud> and state, equal to fiberIcoFoam's
    fibres (the two clouds do not disturb each other, nor the flow).

    Reference: fiberIcoFoam on the same case (one cloud).
    """
    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.2", writeInterval="0.1")
    run(["blockMesh"], case, foam_env)
    fo = shutil.copytree(case, tmp_path / "fo")
    shutil.copy(fo / PROPS, fo / "constant" / "fibres2Properties")
    _functions(fo, FIBRES, 'two { type fiberCloud; libs ("libfiberCloud.so"); cloud fibres2;'
               ' U U; }')
    run(["fiberIcoFoam"], case, foam_env)
    run(["icoFoam"], fo, foam_env)
    for t in ("0.1", "0.2"):
        assert (fo / t / "uniform" / "fibres2State").is_file(), sorted((fo / t).rglob("*"))
        want = read_state(case, t)
        for cloud in ("fiberCloud", "fibres2"):
            got = read_state(fo, t, cloud)
            assert _compare_sets(want, got, f"t={t}, cloud {cloud}") == 0.0
        assert filecmp.cmp(case / t / "U", fo / t / "U", shallow=False)


# --------------------------------------------------------------------------- #
# 2. pimpleFoam + function object: numpy reference; injection and conservation
# --------------------------------------------------------------------------- #
def test_pimplefoam_linear_flow_equals_reference(tmp_path: Path, foam_env: dict[str, str]
                                                 ) -> None:
    """pimpleFoam (laminar) + function object on the box, the fibres in the imposed
    flow u = (10 (y - 0.05) - 0.1, 0.05, 0) [m/s] (flow type linear; the solved U
    is not the fibres'), 0.1 s in steps of 1 ms, three sets (straight, zigzag,
    sub-stepped): the fibres equal the numpy reference to 1e-9 relative at every
    write time.

    Reference: ``foamfiber.run_reference`` (the numpy model of docs/model.md from
    the solver's initial state, with its own time loop).
    """
    case = _duct(tmp_path / "duct", foam_env)
    set_control(case, endTime="0.1", deltaT="1e-3", writeInterval="25")
    write_cloud_properties(
        case,
        flow="type linear; U0 (-0.6 0.05 0); G (0 10 0  0 0 0  0 0 0);",
        sets=fiber_set("straight", "shape straight; direction (1 0 0);",
                       "type box; count 6; min (0.03 0.03 0.04); max (0.07 0.07 0.06); seed 1;")
        + fiber_set("zigzag", "shape zigzag; direction (0 1 0); normal (1 0 1); angle 100;",
                    "type box; count 5; min (0.03 0.03 0.04); max (0.07 0.07 0.06); seed 2;")
        + fiber_set("thin", "segments 5; d 20e-6; l 0.5e-3; shape straight; direction (1 1 1);",
                    "type box; count 4; min (0.03 0.03 0.04); max (0.07 0.07 0.06); seed 3;"),
        time_step="type responseTime; factor 0.5;",
        extra="wallInteraction stick;",
    )
    log = run(["pimpleFoam"], case, foam_env).stdout
    assert "constructing the fibre cloud" in log
    solver = read_state(case, "0.1")
    reference = run_reference(case, env=foam_env)
    assert reference.time_names == tuple(written_times(case)) == ("0.025", "0.05", "0.075",
                                                                  "0.1")
    worst = 0.0
    for ti, t in enumerate(reference.time_names):
        got = read_state(case, t)
        for series in reference:
            s = got[series.name]
            np.testing.assert_array_equal(s.fiber_id, series.fiber_id)
            assert series.present[ti].all(), f"{series.name}: fibres left the box at {t}"
            scale = float(np.abs(s.centre).max())
            err = float(np.abs(series.centre[ti] - s.centre).max()) / scale
            err_z = float(np.abs(series.axis[ti] - s.axis).max())
            assert err < 1e-9 and err_z < 1e-9, (
                f"t={t}, set {series.name}: centres differ by {err:.3g} relative, "
                f"axes by {err_z:.3g}"
            )
            worst = max(worst, err, err_z)
    print(f"pimpleFoam + FO vs numpy reference: largest difference {worst:.3g}")
    moved = max(float(np.abs(solver[n].centre - reference[n].centre[0]).max())
                for n in solver)
    assert moved > 1e-3, "the fibres hardly moved: not a comparison of trajectories"


#: an initial set and two injected sets (one with an end) of the duct
DUCT_SETS = (
    fiber_set("initial", "shape straight; direction (0 1 0);",
              "type box; count 5; min (0.02 0.03 0.03); max (0.04 0.07 0.07); seed 3;")
    + _injected_set(
        "zigzag",
        "segments 5; d 30e-6; l 0.6e-3; shape zigzag; direction (1 0 0); normal (0 0 1);"
        " angle 120;",
        _injection("inlet", 150, 0.013, 0.25, "random", 7),
    )
    + _injected_set(
        "straight", "segments 4; d 40e-6; l 1e-3; rho 1000; shape straight; direction (0 0 1);",
        _injection("inlet", 90, 0.05, None, "normal", 3),
        "type points; points ((0.03 0.05 0.05));",
    )
)


@pytest.fixture(scope="module")
def duct_injection(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]
                   ) -> tuple[Path, str]:
    """pimpleFoam + function object + cloudInfo on the duct: the solved flow
    (interpolated), fibres injected at the inlet, leaving at the outlet, removed
    at the walls; the case and its log."""
    case = _duct(tmp_path_factory.mktemp("duct") / "case", foam_env)
    write_cloud_properties(case, flow="type interpolated;", sets=DUCT_SETS,
                           time_step="type responseTime; factor 0.5;",
                           extra="wallInteraction remove;")
    _functions(case, FIBRES, CLOUD_INFO)
    return case, run(["pimpleFoam"], case, foam_env).stdout


def _initial_count(case: Path, name: str) -> int:
    entries = _set_entries(case, name)
    placement = entries.get("placement")
    if not isinstance(placement, dict):
        return 0
    if placement["type"] == "points":
        return len(np.asarray(placement["points"]).reshape(-1, 3))
    return int(placement["count"])


def _analytic_count(case: Path, name: str, t: float) -> int:
    """floor(rate (min(t, end) - start)) fibres injected by ``t`` (0 before start)."""
    inj = _set_entries(case, name).get("injection")
    if not isinstance(inj, dict):
        return 0
    start, rate = float(inj.get("start", 0.0)), float(inj["rate"])
    end = float(inj.get("end", math.inf))
    return max(0, math.floor(rate * (min(t, end) - start) + 1e-9))


def test_pimplefoam_injection_conserves_fibres(duct_injection: tuple[Path, str]) -> None:
    """Injection through the inlet of the duct (pimpleFoam + function object): at
    every write time and set, initial + injected = in the domain + escaped +
    removed, the injected count floor(rate (min(t, end) - start)), the ids of the
    injected fibres those after the initial ones; the log's per-step injected
    counts add up to the same at every step; fibres escaped through the outlet.

    Reference: analytic (the counts of the dictionary's rate, start and end; the
    state dictionaries' fibres and counters nEscaped, nRemoved).
    """
    case, log = duct_injection
    times = written_times(case)
    assert times == ["0.1", "0.2", "0.3"]
    for t in times:
        state = read_state(case, t)
        for name, s in state.items():
            n0, n_inj = _initial_count(case, name), _analytic_count(case, name, float(t))
            assert s.n_fibers + s.n_escaped + s.n_removed == n0 + n_inj, (
                f"t={t}, set {name}: {s.n_fibers} in the domain + {s.n_escaped} escaped + "
                f"{s.n_removed} removed != {n0} initial + {n_inj} injected"
            )
            assert set(s.fiber_id.tolist()) <= set(range(n0 + n_inj)), (t, name, s.fiber_id)
    end = read_state(case, times[-1])
    assert sum(s.n_escaped for s in end.values()) > 0
    assert end["zigzag"].n_escaped > 0 and end["initial"].n_escaped > 0
    # the end of injection: zigzag stops at 0.25 s (35 fibres), straight goes on
    assert _analytic_count(case, "zigzag", 0.3) == 35
    lines = _per_set_lines(log)
    assert len(lines) >= 60, len(lines)
    total: dict[str, int] = {}
    for t, sets in lines:
        for name, (fibres, now, in_all, escaped, removed) in sets.items():
            total[name] = total.get(name, 0) + now
            want = _analytic_count(case, name, t)
            assert total[name] == want == in_all, (
                f"t={t}, set {name}: injected {total[name]} over the steps, log says "
                f"{in_all} in all, floor(rate (t - start)) = {want}"
            )
            assert fibres + escaped + removed == _initial_count(case, name) + want, (t, name)
    assert total == {"initial": 0, "zigzag": 35, "straight": math.floor(90 * 0.25 + 1e-9)}


# --------------------------------------------------------------------------- #
# 4. cloudInfo on the fibre cloud
# --------------------------------------------------------------------------- #
def _fibre_mass(case: Path, name: str) -> float:
    """Mass of one fibre of a set [kg]: sum over segments of rho pi d^2 l / 4, from the
    dictionary (d, l, rho one value or one per segment)."""
    e = _set_entries(case, name)
    n = int(str(e["segments"]))

    def per_segment(key: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(e[key], dtype=float), (n,))

    d, length, rho = per_segment("d"), per_segment("l"), per_segment("rho")
    return float(np.sum(rho * np.pi * d**2 * length / 4))


def test_cloud_info_counts_and_mass(duct_injection: tuple[Path, str]) -> None:
    """OpenFOAM's cloudInfo on the fibre cloud (the duct with injection, three sets
    of other d, l, rho): at every write time the number of parcels is the number of
    fibres of the state, the mass in the system sum over sets of N_fibres times
    sum over segments of rho pi d^2 l / 4, and the diameters those of the segments
    (fiberCloudKinematicView.H: Dmax the largest d, D10 the mean d, D32 = sum d^3 /
    sum d^2); at every step the parcels printed equal the log's fibre count.

    Reference: the written states' fibre counts and the dictionary's d, l, rho.
    """
    case, log = duct_injection
    dat = sorted(case.glob("postProcessing/info/*/*.dat"))
    assert dat, sorted(str(p) for p in case.rglob("postProcessing/*"))
    rows = np.loadtxt(dat[0], comments="#", ndmin=2)
    by_time = {round(float(r[0]), 9): r for r in rows}
    printed = re.findall(r"number of parcels : (\d+)\n\s*mass in system\s*: (\S+)", log)
    counts = [int(n) for n in re.findall(r"fiberCloud: fibres (\d+) \(", log)]
    assert len(printed) == len(counts) >= 60
    assert [int(p[0]) for p in printed] == counts
    assert len(rows) == len(counts)
    for t in written_times(case):
        state = read_state(case, t)
        row = by_time[round(float(t), 9)]
        n = sum(s.n_fibers for s in state.values())
        mass = sum(s.n_fibers * _fibre_mass(case, name) for name, s in state.items())
        d = np.concatenate([np.tile(s.d, s.n_fibers) for s in state.values()])
        assert int(row[1]) == n, f"t={t}: cloudInfo {int(row[1])} parcels, {n} fibres"
        assert row[2] == pytest.approx(mass, rel=1e-12), f"t={t}: mass {row[2]} vs {mass}"
        np.testing.assert_allclose(
            row[3:6], [d.max(), d.mean(), np.sum(d**3) / np.sum(d**2)], rtol=1e-12,
            err_msg=f"t={t}: Dmax, D10, D32",
        )
    assert max(int(p[0]) for p in printed) > 20


# --------------------------------------------------------------------------- #
# 3. injection: geometry, reproducibility, restart, serial == np 2
# --------------------------------------------------------------------------- #
#: two windows of the imposedShear box's boundary, 2 cm from every edge (farther
#: than any fibre's bounding radius), made one patch by topoSet and createPatch:
#: on x = 0 (inward normal +x) and on y = 0.1 (inward normal -y)
TOPO_SET = _header("dictionary", "topoSetDict") + """
actions
(
    { name window; type faceSet; action new; source boxToFace;
      sourceInfo { box (-0.001 0.02 0.02) (0.001 0.08 0.08); } }
    { name window; type faceSet; action add; source boxToFace;
      sourceInfo { box (0.02 0.099 0.02) (0.08 0.101 0.08); } }
);
"""
CREATE_PATCH = _header("dictionary", "createPatchDict") + """
pointSync false;
patches ( { name window; patchInfo { type wall; } constructFrom set; set window; } );
"""

#: the windows' planes n . x = o (n the inward normal) and extents (axis, lo, hi)
WINDOWS = [
    (np.array([1.0, 0.0, 0.0]), 0.0, ((1, 0.02, 0.08), (2, 0.02, 0.08))),
    (np.array([0.0, -1.0, 0.0]), -0.1, ((0, 0.02, 0.08), (2, 0.02, 0.08))),
]


def _ends(s: FiberSetState) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points of the fibres (F, 3) from the segment centres and axes."""
    half = 0.5 * s.length[None, :, None] * s.axis
    return s.centre[:, 0] - half[:, 0], s.centre[:, -1] + half[:, -1]


def _bounding_radius(s: FiberSetState, c: np.ndarray) -> np.ndarray:
    """Radius of the sphere about the centre of mass that holds each fibre, as
    fiberSet::shapeRadius bounds it: max over segments of |r_i - c| + l_i / 2 (F,)
    (the smallest such sphere for a straight fibre, larger for a zigzag)."""
    dist = np.linalg.norm(s.centre - c[:, None], axis=2) + 0.5 * s.length[None, :]
    return np.asarray(dist.max(axis=1))


def _centre_of_mass(s: FiberSetState) -> np.ndarray:
    m = s.d**2 * s.length  # uniform density within a set
    return np.asarray(np.einsum("n,fnk->fk", m / m.sum(), s.centre))


def test_injection_geometry_at_rest(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Fibres injected into fluid at rest (flow linear, u = 0: they never move)
    through a patch of two windows of the imposedShear box (x = 0 and y = 0.1):
    every fibre's centre of mass lies at its bounding radius from the plane of a
    window, over that window; orientation normal puts the end-to-end direction
    along the window's inward normal, fixed keeps the shape's direction (every
    segment axis), random varies; both windows get fibres; the count is
    floor(rate t) and the ids 0, 1, ...

    Reference: fiberInjector.H's geometry (c = p + R_f n, R_f the radius of the
    sphere about the centre of mass that holds the fibre, max |r_i - c| + l_i / 2,
    computed here from the written segments) and the windows' planes.
    """
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.05", deltaT="5e-3", writeInterval="0.025",
                writeFormat="binary", writePrecision="17")
    (case / "system" / "topoSetDict").write_text(TOPO_SET)
    (case / "system" / "createPatchDict").write_text(CREATE_PATCH)
    for field in ("U", "p"):
        path = case / "0" / field
        path.write_text(path.read_text().replace("    walls\n", '    "walls|window"\n'))
    write_cloud_properties(
        case, flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        sets=_injected_set("normal", "shape straight; direction (1 0 0);",
                           _injection("window", 800, 0, None, "normal", 1))
        + _injected_set("zigzagNormal",
                        "segments 6; shape zigzag; direction (1 0 0); normal (0 0 1); angle 70;",
                        _injection("window", 800, 0, None, "normal", 2))
        + _injected_set("fixed", "shape straight; direction (1 1 0);",
                        _injection("window", 800, 0, None, "fixed", 3))
        + _injected_set("random",
                        "segments 5; shape zigzag; direction (0 1 0); normal (1 0 0); angle 120;",
                        _injection("window", 800, 0, None, "random", 4)),
        extra="wallInteraction stick;",
    )
    run(["blockMesh"], case, foam_env)
    run(["topoSet"], case, foam_env)
    run(["createPatch", "-overwrite"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    state = read_state(case, "0.05")
    direction = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    for name, s in state.items():
        assert s.n_fibers == math.floor(800 * 0.05 + 1e-9) == 40, (name, s.n_fibers)
        np.testing.assert_array_equal(s.fiber_id, np.arange(40))
        c = _centre_of_mass(s)
        radius = _bounding_radius(s, c)
        start, end = _ends(s)
        e = (end - start) / np.linalg.norm(end - start, axis=1)[:, None]
        used = [0, 0]
        for f in range(s.n_fibers):
            where = [w for w, (n, o, extent) in enumerate(WINDOWS)
                     if abs(n @ c[f] - o - radius[f]) < 1e-12
                     and all(lo < c[f][ax] < hi for ax, lo, hi in extent)]
            assert len(where) == 1, (
                f"{name} fibre {f}: centre {c[f]} not at its bounding radius "
                f"{radius[f]:.17g} from one window (distances "
                f"{[float(n @ c[f] - o) for n, o, _ in WINDOWS]})"
            )
            w = where[0]
            used[w] += 1
            if name.endswith("Normal") or name == "normal":
                assert abs(e[f] @ WINDOWS[w][0] - 1) < 1e-12, (
                    f"{name} fibre {f}: end-to-end direction {e[f]}, inward normal "
                    f"{WINDOWS[w][0]}"
                )
            if name == "fixed":
                np.testing.assert_allclose(s.axis[f], np.broadcast_to(direction, (7, 3)),
                                           atol=1e-14, err_msg=f"fixed fibre {f}")
        assert min(used) > 5, f"{name}: fibres per window {used}"
        if name == "random":  # random orientations: the end-to-end directions vary
            assert np.ptp(e, axis=0).min() > 0.5, e
    # the straight fibre's bounding radius is half its length (7 segments of 1 mm)
    s = state["normal"]
    np.testing.assert_allclose(_bounding_radius(s, _centre_of_mass(s)), 3.5e-3, rtol=1e-13)
    # at rest: the fibres of 0.025 are where they were injected (to round-off: the
    # steps renormalise the axes)
    early = read_state(case, "0.025")["random"]
    np.testing.assert_allclose(state["random"].centre[: early.n_fibers], early.centre,
                               rtol=0, atol=1e-15)


#: the duct's inlet fibres in a linear flow: u = (0.5, 0.08 + 2 (z - 0.05), 0)
LINEAR_INJECTION = dict(
    flow="type linear; U0 (0.5 -0.02 0); G (0 0 0  0 0 2  0 0 0);",
    sets=_injected_set(
        "zigzag",
        "segments 5; d 30e-6; l 0.6e-3; shape zigzag; direction (1 0 0); normal (0 0 1);"
        " angle 120;",
        _injection("inlet", 150, 0.013, 0.25, "random", 7),
    )
    + _injected_set(
        "straight", "segments 4; d 40e-6; shape straight; direction (0 0 1);",
        _injection("inlet", 100, 0.0, None, "normal", 3),
        "type box; count 4; min (0.02 0.03 0.03); max (0.04 0.07 0.07); seed 3;",
    ),
    time_step="type responseTime; factor 0.5;",
    extra="wallInteraction remove;",
)


@pytest.fixture(scope="module")
def linear_injection(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]
                     ) -> tuple[Path, Path]:
    """The duct (pimpleFoam + function object), fibres injected at the inlet in a
    linear flow, ascii output at 6 digits; the case (not run) and a serial run."""
    root = tmp_path_factory.mktemp("linear")
    # the mesh at the precision of the processor meshes: decomposePar writes the
    # points at writePrecision, and the injected fibres depend on the patch's
    # points to the last bit (the triangles are ordered by exact comparisons)
    template = _duct(root / "template", foam_env, writeFormat="ascii", writePrecision="6")
    write_cloud_properties(template, **LINEAR_INJECTION)
    serial = shutil.copytree(template, root / "serial")
    run(["pimpleFoam"], serial, foam_env)
    return template, serial


def _all_fibre_files_equal(a: Path, b: Path, label: str) -> None:
    times = written_times(a)
    assert times == written_times(b) == ["0.1", "0.2", "0.3"], label
    _same_files(a, b, times, [], label)


def test_injection_reproducible_and_restart(
    linear_injection: tuple[Path, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The same case twice gives byte-identical fibre files; a restart from 0.1 (the
    fibre state is written at 17 digits whatever writePrecision) continues the same
    injected fibres: the fibre files of 0.2 and 0.3 byte for byte those of the
    uninterrupted run, and the log's per-set counts of every step after 0.1 the
    same. Fibres escape through the outlet and are injected after the restart.

    Reference: the uninterrupted serial run of the same case.
    """
    template, serial = linear_injection
    again = shutil.copytree(template, tmp_path / "again")
    run(["pimpleFoam"], again, foam_env)
    _all_fibre_files_equal(serial, again, "two runs")
    end = read_state(serial, "0.3")
    assert end["zigzag"].n_escaped > 0 and end["straight"].n_escaped > 0
    restart = shutil.copytree(serial, tmp_path / "restart")
    for t in ("0.2", "0.3"):
        shutil.rmtree(restart / t)
    set_control(restart, startFrom="latestTime")
    log = run(["pimpleFoam"], restart, foam_env).stdout
    assert "Restart: read" in log
    _same_files(serial, restart, ["0.2", "0.3"], [], "restart from 0.1")
    after = [line for line in _per_set_lines((serial / "log.pimpleFoam").read_text())
             if line[0] > 0.1 + 1e-9]
    assert _per_set_lines(log) == after
    # fibres injected after the restart: ids beyond those of 0.1
    first = read_state(serial, "0.1")
    later = sum(int((s.fiber_id > first[n].fiber_id.max(initial=-1)).sum())
                for n, s in read_state(serial, "0.2").items())
    assert later > 5, later


def test_injection_serial_equals_np2(
    linear_injection: tuple[Path, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """``mpirun -np 2 pimpleFoam -parallel`` (decomposePar simple (1 2 1): the inlet
    split between the processors), ``reconstructPar`` and ``reconstructFiberCloud``
    give the serial run's fibre files byte for byte (a linear flow: the same
    doubles), with injection; the log's per-set counts of every step are the serial.

    Reference: the serial run of the same case.
    """
    template, serial = linear_injection
    case = shutil.copytree(template, tmp_path / "par")
    _decompose(case, foam_env, 2, 1, 2)
    log = _mpirun("pimpleFoam", case, foam_env, 2)
    run(["reconstructPar"], case, foam_env)
    run(["reconstructFiberCloud"], case, foam_env)
    times = written_times(serial)
    assert times == written_times(case) == ["0.1", "0.2", "0.3"]
    for t in times:  # byte for byte
        _same_as_serial(serial, case, t, "serial vs np 2")
    serial_log = (serial / "log.pimpleFoam").read_text()
    assert _per_set_lines(log) == _per_set_lines(serial_log)
    # both processors had fibres: the decomposition mattered
    for p in ("processor0", "processor1"):
        assert any((case / p / t / "lagrangian" / "fiberCloud" / "fiberId").is_file()
                   for t in ("0.1", "0.2", "0.3")), p


def test_random_injection_through_a_duct_inlet(tmp_path: Path, foam_env: dict[str, str]
                                               ) -> None:
    """Random orientation through the duct's inlet (bordered by walls on its four
    edges), 1000 zigzag fibres in 0.05 s: the run ends, every fibre injected is
    counted (in the domain + escaped + removed = floor(rate t)) and lies inside.
    (Found by this test: fibres drawn within R_f of the inlet's edge crossed the
    side walls and stopped the run; points are now drawn at least R_f from the
    patch's perimeter.)

    Reference: the issue's use case (fibres entering a duct through its inlet at
    random orientations) and the analytic count.
    """
    case = _duct(tmp_path / "duct", foam_env)
    set_control(case, endTime="0.05", writeInterval="10")
    write_cloud_properties(
        case, flow="type interpolated;", time_step="type responseTime; factor 0.5;",
        sets=_injected_set(
            "zigzag", "segments 5; d 30e-6; l 0.6e-3; shape zigzag; direction (1 0 0);"
            " normal (0 0 1); angle 120;",
            _injection("inlet", 20000, 0.0, None, "random", 7),
        ),
        extra="wallInteraction remove;",
    )
    proc = run(["pimpleFoam"], case, foam_env, check=False)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-1500:]
    s = read_state(case, "0.05")["zigzag"]
    assert s.n_fibers + s.n_escaped + s.n_removed == 1000
    assert ((s.centre > 0) & (s.centre < 0.1)).all()


# --------------------------------------------------------------------------- #
# 6. the function object in parallel (icoFoam, solved cavity flow)
# --------------------------------------------------------------------------- #
def test_icofoam_fo_parallel_equals_serial(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """``mpirun -np 2 icoFoam -parallel`` with the function object on the cavity
    (20x20, a developed flow in 0/, solvers converged to 1e-13 so that the serial
    and parallel flows agree to round-off), fibres placed across the cut x = 0.05
    and injected through the moving wall: the reconstructed fibres equal the serial
    icoFoam + function object run to 1e-12 relative (each field to its largest
    value), with the same ids, status and counters at every write time. Over 0.2 s
    (40 steps): the serial and parallel flows differ by about 2e-13 relative (the
    linear solvers' tolerance), and the fibres near the moving lid amplify that
    (measured: 1e-12 at 0.4 s, 3e-12 at 0.6 s: flow round-off, not the cloud).

    Reference: the serial run of the same case.
    """
    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    (case / "system" / "fvSolution").write_text(FV_SOLUTION)
    set_control(case, endTime="3", deltaT="0.02", writeInterval="150", writeControl="timeStep",
                writeFormat="binary", writePrecision="17")
    run(["blockMesh"], case, foam_env)
    (case / "constant" / "fiberCloudProperties").unlink()
    run(["icoFoam"], case, foam_env)  # the flow alone: developed by 3 s
    for field in ("U", "p"):
        shutil.copy(case / "3" / field, case / "0" / field)
    shutil.rmtree(case / "3")
    set_control(case, endTime="0.2", deltaT="5e-3", writeInterval="20")
    write_cloud_properties(
        case, flow="type interpolated;", time_step="type flow;", extra="wallInteraction rebound;",
        sets=fiber_set("across", "shape straight; direction (1 0 0);",
                       "type points; points ((0.05 0.06 0.005) (0.048 0.08 0.005)"
                       " (0.052 0.03 0.005));")
        + _injected_set("lid", "shape zigzag; direction (1 0 0); normal (0 0 1); angle 90;",
                        _injection("movingWall", 60, 0.0, None, "normal", 5)),
    )
    _functions(case, FIBRES)
    serial = shutil.copytree(case, tmp_path / "serial")
    serial_log = run(["icoFoam"], serial, foam_env).stdout
    par = shutil.copytree(case, tmp_path / "par")
    _decompose(par, foam_env, 2, 2, 1)
    log = _mpirun("icoFoam", par, foam_env, 2)
    run(["reconstructPar"], par, foam_env)
    times = written_times(serial)
    assert times == written_times(par) == ["0.1", "0.2"]
    import foamlib

    flow = max(
        float(np.abs(np.asarray(foamlib.FoamFieldFile(par / t / "U").internal_field)
                     - (u := np.asarray(foamlib.FoamFieldFile(serial / t / "U").internal_field))
                     ).max() / np.abs(u).max())
        for t in times
    )
    worst = 0.0
    for t in times:
        worst = max(worst, _compare_sets(read_state(serial, t), read_state(par, t), f"t={t}"))
    print(f"icoFoam + FO np 2 vs serial: largest relative difference {worst:.3g} "
          f"(the flows' U: {flow:.3g})")
    assert _per_set_lines(log) == _per_set_lines(serial_log)
    end = read_state(serial, "0.2")
    lid = end["lid"]
    assert lid.n_fibers + lid.n_escaped + lid.n_removed == math.floor(60 * 0.2 + 1e-9) == 12
    # some fibre lies across the cut x = 0.05 at some written time
    cut = 0
    for t in times:
        for s in read_state(serial, t).values():
            x = s.centre[..., 0]
            cut += int(np.sum((x.min(axis=1) < 0.05) & (x.max(axis=1) > 0.05)))
    assert cut > 0


# --------------------------------------------------------------------------- #
# 5. refusals
# --------------------------------------------------------------------------- #
@pytest.fixture(scope="module")
def duct_template(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """The duct with its mesh and an injected set (nothing run)."""
    case = _duct(tmp_path_factory.mktemp("refusal") / "case", foam_env)
    write_cloud_properties(case, flow="type interpolated;", sets=DUCT_SETS)
    return case


#: name: (solver, file, text replaced, by, texts expected in the output)
REFUSALS: dict[str, tuple[str, str, str, str, list[str]]] = {
    "steady solver": ("simpleFoam", "system/fvSchemes", "default Euler;", "default steadyState;",
                      ["the solver is steady (a SIMPLE loop (simpleControl)"]),
    "unknown patch": ("pimpleFoam", PROPS, "patch inlet; rate 150", "patch inflow; rate 150",
                      ["injection.patch' = inflow is not a patch of the mesh; patches: "
                       "3(inlet outlet walls)"]),
    "rate 0": ("pimpleFoam", PROPS, "rate 150", "rate 0",
               ["Entry 'rate' in injection = 0: must be > 0"]),
    "end before start": ("pimpleFoam", PROPS, "start 0.013; end 0.25", "start 0.2; end 0.1",
                         ["injection.end' = 0.1", "must be after start = 0.2"]),
    "orientation sideways": ("pimpleFoam", PROPS, "orientation random; seed 7",
                             "orientation sideways; seed 7",
                             ["unknown value 'sideways'", "Valid values: 3(random fixed normal)"]),
    "shape file": ("pimpleFoam", PROPS, "shape zigzag;", 'shape file; file "shape.dat";',
                   ["injection needs shape straight or zigzag"]),
    "frozen flow": ("pimpleFoam", PROPS, "type interpolated;", "type interpolated; frozen true;",
                    ["flow { frozen true; }", "cannot be frozen here"]),
    "in fiberIcoFoam": ("fiberIcoFoam", PROPS, "fiberSets", "fiberSets",
                        ["already runs in this solver", "move the fibres twice"]),
    "every second step": ("pimpleFoam", "system/controlDict", "type fiberCloud;",
                          "type fiberCloud; executeInterval 2;",
                          ["executeInterval 2", "must move every time step"]),
    "no such U": ("pimpleFoam", "system/controlDict", "type fiberCloud;",
                  "type fiberCloud; U Uwrong;",
                  ["the solver has no velocity field Uwrong (entry U)"]),
    "non-Newtonian": ("pimpleFoam", "constant/transportProperties", "transportModel Newtonian;",
                      "transportModel CrossPowerLaw;\nCrossPowerLawCoeffs { nu0 [0 2 -1 0 0 0 0]"
                      " 1e-4; nuInf [0 2 -1 0 0 0 0] 1e-5; m [0 0 1 0 0 0 0] 1; n [0 0 0 0 0 0 0]"
                      " 0.5; }",
                      ["transportModel CrossPowerLaw", "Newtonian"]),
}


@pytest.mark.parametrize("refusal", list(REFUSALS))
def test_refusals(refusal: str, duct_template: Path, tmp_path: Path,
                  foam_env: dict[str, str]) -> None:
    """The function object refuses at start, with a non-zero exit, the message and no
    time written: a steady solver (simpleFoam, ddtSchemes default steadyState), an
    injection patch that is not a patch (the message lists the patches), rate 0, end
    before start, orientation sideways (the message lists the valid names),
    injection with shape file, a frozen flow (the solver solves it), the function
    object in fiberIcoFoam (which carries the cloud already), a non-Newtonian fluid.

    Reference: the dictionary rules of etc/caseDicts/fiberCloudProperties and the
    function object's header and docs/function-object.md (refused at start).
    """
    case = shutil.copytree(duct_template, tmp_path / "case")
    app, name, old, new, expected = REFUSALS[refusal]
    path = case / name
    text = path.read_text()
    assert old in text, (name, old)
    path.write_text(text.replace(old, new, 1))
    if refusal == "shape file":
        (case / "constant" / "shape.dat").write_text("((0 0 0) (1e-3 0 0))\n")
    proc = run([app], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, f"{refusal}: exit 0\n{out[-3000:]}"
    for text in expected:
        assert text in out, f"{refusal}: {text!r} not in the output:\n{out[-3000:]}"
    assert written_times(case) == [], f"{refusal}: times written {written_times(case)}"
    assert "End" not in out.split()[-3:], out[-500:]
