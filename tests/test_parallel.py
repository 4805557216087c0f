"""The fibre cloud's exchange layer under domain decomposition (issue 14).

``fiberParallelTest`` (applications/test/fiberParallelTest) generates straight
fibres on the icoFoam cavity mesh, locates every segment (walks continued
across processors), samples the project's interpolated flow at every segment
(remote segments on the processor holding them), translates the fibres eight
times (whole fibres removed at walls, the others migrating whole to the
processor of segment 0) and regroups per-segment records split as decomposePar
splits a state; it checks ownership, wholeness and the regrouping itself
(FatalError otherwise) and writes the samples and final positions sorted by
fibre id.

Reference: the serial run of the same program, in which nothing is exchanged
(every segment is local, located by the same walk and sampled by the same
code). Asserted: the same fibres removed at walls, the same final positions
bit for bit (translations are the same arithmetic), samples equal to 1e-12
relative (cellPoint point values and gradients at processor points are
synchronised sums, summed in another order: round-off).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cloudcase import run

pytestmark = pytest.mark.solver

MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]

DECOMPOSE = """FoamFile {{ version 2.0; format ascii; class dictionary; object decomposeParDict; }}
numberOfSubdomains {n};
method {method};
simpleCoeffs {{ n ({nx} {ny} 1); delta 0.001; }}
hierarchicalCoeffs {{ n ({nx} {ny} 1); delta 0.001; order xyz; }}
"""


def _read(path: Path) -> tuple[dict[str, dict[tuple[int, int], np.ndarray]], str]:
    tables: dict[str, dict[tuple[int, int], np.ndarray]] = {}
    counts = ""
    section = ""
    for line in path.read_text().splitlines():
        words = line.split()
        if words[0] in ("samples", "positions", "finalSamples"):
            section = words[0]
            tables[section] = {}
        elif words[0] == "counts":
            counts = line
        else:
            tables[section][(int(words[0]), int(words[1]))] = np.array(
                [float(w) for w in words[2:]]
            )
    return tables, counts


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """The cavity mesh with the serial reference output of fiberParallelTest."""
    import shutil

    from conftest import SOURCE_TREE

    src = SOURCE_TREE / "tutorials" / "incompressible" / "icoFoam" / "cavity" / "cavity"
    case = tmp_path_factory.mktemp("parallel") / "cavity"
    shutil.copytree(src, case)
    run(["blockMesh"], case, foam_env)
    run(["fiberParallelTest"], case, foam_env)
    shutil.copy(case / "fiberParallelTest.dat", case / "serial.dat")
    return case


# Debian's OpenFOAM ships scotch, metis and kahip as dummy stubs: simple and
# hierarchical are the decomposition methods available
@pytest.mark.parametrize(
    ("n", "method", "nx", "ny"),
    [
        (2, "simple", 2, 1),
        (3, "hierarchical", 3, 1),
        (4, "simple", 2, 2),
        (4, "hierarchical", 4, 1),
    ],
)
def test_exchange_equals_serial(
    serial: Path, foam_env: dict[str, str], n: int, method: str, nx: int, ny: int
) -> None:
    case = serial
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=n, method=method, nx=nx, ny=ny)
    )
    run(["decomposePar", "-force"], case, foam_env)
    out = run([*MPIRUN, "-np", str(n), "fiberParallelTest", "-parallel"], case, foam_env)
    assert f"on {n} processors" in out.stdout

    ref, ref_counts = _read(case / "serial.dat")
    par, par_counts = _read(case / "fiberParallelTest.dat")
    assert par_counts == ref_counts
    # The decomposition really splits fibres: some segments are remote
    remote = int(out.stdout.split("remote segments at start ")[1].split(",")[0])
    assert remote > 0
    migrations = int(out.stdout.split("migrations ")[1].split(",")[0])
    assert migrations > 0
    for section in ("samples", "positions", "finalSamples"):
        assert par[section].keys() == ref[section].keys(), section
        a = np.array([ref[section][k] for k in sorted(ref[section])])
        b = np.array([par[section][k] for k in sorted(ref[section])])
        if section == "positions":
            np.testing.assert_array_equal(b, a)
        else:
            scale = np.abs(a).max()
            assert np.abs(b - a).max() <= 1e-12 * scale, section


def test_run_np_decomposes_runs_and_reconstructs(
    stock_cavity: Path, foam_env: dict[str, str]
) -> None:
    """``run_case(np=2)``: decomposePar, ``mpirun -np 2 icoFoam -parallel``, reconstructPar.

    Reference: the serial run of the same case; the flow agrees to the linear
    solvers' tolerance (1e-6 residual), not to round-off (the parallel solvers
    sum in another order). No fibres here (test_run_np_with_fibres has them).
    """
    import shutil

    from foamfiber._results import written_times
    from foamfiber._run import run_case

    serial = stock_cavity.parent / "serial"
    shutil.copytree(stock_cavity, serial)
    run_case(serial, env=foam_env, progress=False)
    results = run_case(stock_cavity, env=foam_env, progress=False, np=2)
    assert [r.app for r in results] == ["blockMesh", "decomposePar", "icoFoam", "reconstructPar"]
    log = (stock_cavity / "log.icoFoam").read_text()
    assert "nProcs : 2" in log
    assert written_times(stock_cavity) == written_times(serial)
    assert (stock_cavity / "system" / "decomposeParDict").is_file()

    def u(case: Path) -> np.ndarray:
        text = (case / "0.5" / "U").read_text()
        body = text.split("internalField", 1)[1].split("(", 2)[2]
        rows = body.split(")\n)", 1)[0].replace("(", " ").replace(")", " ").split()
        return np.array([float(x) for x in rows]).reshape(-1, 3)

    a, b = u(serial), u(stock_cavity)
    assert a.shape == (400, 3)
    assert np.abs(b - a).max() <= 1e-4 * np.abs(a).max()


def test_run_np_errors(stock_cavity: Path, foam_env: dict[str, str]) -> None:
    """A decomposeParDict for another N and ``--np 0`` are refused before anything runs."""
    from foamfiber._run import run_case

    (stock_cavity / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=4, method="simple", nx=2, ny=2)
    )
    with pytest.raises(ValueError, match="numberOfSubdomains 4, but np = 2"):
        run_case(stock_cavity, env=foam_env, progress=False, np=2)
    assert not list(stock_cavity.glob("processor*"))
    with pytest.raises(ValueError, match="np = 0"):
        run_case(stock_cavity, env=foam_env, progress=False, np=0)


def test_regroup_refuses_a_missing_segment(serial: Path, foam_env: dict[str, str]) -> None:
    """A decomposed state without one segment of a fibre: FatalError naming the fibre."""
    case = serial
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], case, foam_env)
    # Fibre 0 is still in the cavity at the end (the serial reference's positions)
    ref, _ = _read(case / "serial.dat")
    assert (0, 2) in ref["positions"]
    out = run(
        [*MPIRUN, "-np", "2", "fiberParallelTest", "-parallel", "-noWrite", "-dropSegment", "0"],
        case,
        foam_env,
        check=False,
    )
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "Fibre set 0, fibre 0: the decomposed state has the segments" in text
    assert "the state is damaged" in text


def test_run_np_with_fibres_is_the_serial_run(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """``foamfiber run --np 2`` on the cavity tutorial with fibres, in a frozen flow.

    Reference: the serial ``foamfiber run`` of the same case. The runner
    decomposes (decomposePar), runs ``mpirun -np 2 fiberIcoFoam -parallel``,
    reconstructs (reconstructPar, then reconstructFiberCloud): the fibre files of
    every written time are then those of the serial run in the serial order with
    17 digits, so ``read_results`` gives the serial arrays to round-off (1e-12
    relative: cellPoint point values at processor points are sums in another
    order) and the fibre ids and status exactly; a restart of the reconstructed
    case at ``np`` 3 (decomposePar + decomposeFiberCloud by the runner) continues
    the same trajectory.
    """
    from foamfiber._results import read_results, written_times
    from foamfiber._run import run_case

    from cloudcase import coarsen_cavity, copy_tutorial, set_control

    serial = copy_tutorial("cavity", tmp_path / "s")
    coarsen_cavity(serial, 20)
    props = serial / "constant" / "fiberCloudProperties"
    text = props.read_text()
    frozen = text.replace("type        interpolated;", "type interpolated; frozen true;", 1)
    props.write_text(frozen)
    assert "frozen true" in props.read_text()
    set_control(serial, endTime="0.4", writeInterval="0.1")
    par = tmp_path / "p"
    import shutil

    shutil.copytree(serial, par)
    run_case(serial, env=foam_env, progress=False)
    run_case(par, env=foam_env, progress=False, np=2)
    assert (par / "processor1").is_dir()
    assert written_times(par) == written_times(serial)
    a, b = read_results(serial), read_results(par)
    for name in [s.name for s in a]:
        sa, sb = a[name], b[name]
        np.testing.assert_array_equal(sb.fiber_id, sa.fiber_id)
        for field in ("centre", "axis", "velocity", "omega"):
            x, y = getattr(sa, field), getattr(sb, field)
            scale = np.abs(x).max()
            assert np.abs(y - x).max() <= 1e-12 * scale, (name, field)
    # The serial order with 17 digits: the files themselves
    t = written_times(serial)[-1]
    fid = "lagrangian/fiberCloud/fiberId"
    assert (par / t / fid).read_bytes() == (serial / t / fid).read_bytes()

    # Restart at np 3 from a middle time of the reconstructed case
    set_control(par, startFrom="startTime", startTime="0.2", endTime="0.4")
    (par / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=3, method="simple", nx=3, ny=1)
    )
    for t in written_times(par):
        if float(t) > 0.2:
            shutil.rmtree(par / t)
    # processor0-1 still hold 0.3 and 0.4, which the case no longer has: not
    # removed for another np without --force (issue 25 item 1)
    with pytest.raises(ValueError, match="hold the times 0.3 0.4 that are not reconstructed"):
        run_case(par, env=foam_env, progress=False, np=3)
    run_case(par, env=foam_env, progress=False, np=3, force=True)
    c = read_results(par)
    for name in [s.name for s in a]:
        x, y = a[name].centre, c[name].centre
        assert np.abs(y - x).max() <= 1e-12 * np.abs(x).max(), name
