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
