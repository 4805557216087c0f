"""Export of the fibres as a meshio .vtu time series (+ .pvd + .series), and one set of names.

References: the arrays of :func:`foamfiber.read_results` the files were
written from, read back with meshio and with pyvista (VTK's own readers, as
ParaView uses); the array names of the interface I5 of issue 12 (the
lagrangian field names, as listed there, not taken from the code); and the
solver's own ``VTK/fiberCloud/*.vtp`` of the same run, whose names and points
the export must repeat.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

import foamfiber as ff
from foamfiber._cli import main

N = 7

#: I5 (issue 12): per-segment point data under the lagrangian field names,
#: per-fibre cell data; the sets of the imposedShear tutorial have no elastic joints
I5_POINT = {"U", "omega", "axis", "centre", "d", "l", "Re", "jointForce", "segmentId"}
I5_CELL = {"fiberId", "setId", "status"}


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    c = ff.new_case("imposedShear", tmp_path_factory.mktemp("exp") / "shear")
    ff.set_parameters(
        c,
        {
            "controlDict.endTime": 0.02,
            "controlDict.writeInterval": 0.01,
            "wallInteraction": "remove",
        },
    )
    ff.run_case(c, env=foam_env, progress=False)
    return c


def test_vtu_time_series_names_and_values(case: Path, tmp_path: Path) -> None:
    res = ff.read_results(case)
    pvd = ff.export_fibers(case, out=tmp_path / "vtu")
    assert pvd == tmp_path / "vtu" / "fibers.pvd"
    sets = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    assert [float(d.get("timestep", "nan")) for d in sets] == list(res.times)
    series = json.loads((tmp_path / "vtu" / "fibers.vtu.series").read_text())
    assert [f["time"] for f in series["files"]] == list(res.times)
    for k, d in enumerate(sets):
        mesh = meshio.read(tmp_path / "vtu" / d.get("file", ""))
        assert set(mesh.point_data) == I5_POINT
        assert set(mesh.cell_data) == I5_CELL
        present = [s.state(k) for s in res]
        # points: start and end of every segment, centre -/+ l axis / 2
        half = [0.5 * st.length[None, :, None] * st.axis for st in present]
        ends = np.concatenate(
            [
                np.stack([st.centre - h, st.centre + h], axis=2).reshape(-1, 3)
                for st, h in zip(present, half, strict=True)
            ]
        )
        np.testing.assert_allclose(mesh.points, ends, rtol=0, atol=1e-15)
        n_seg = sum(st.n_fibers * N for st in present)
        lines = mesh.cells_dict["line"]
        assert lines.shape == (n_seg, 2)
        np.testing.assert_array_equal(lines.ravel(), np.arange(2 * n_seg))
        # a segment's value on both its end points
        vel = np.concatenate([st.velocity.reshape(-1, 3) for st in present])
        np.testing.assert_array_equal(mesh.point_data["U"][0::2], vel)
        np.testing.assert_array_equal(mesh.point_data["U"][1::2], vel)
        np.testing.assert_array_equal(mesh.point_data["segmentId"][0 : 2 * N : 2], np.arange(N))
        cd = {key: v[0] for key, v in mesh.cell_data.items()}
        ids = np.concatenate([np.repeat(st.fiber_id, N) for st in present])
        np.testing.assert_array_equal(cd["fiberId"], ids)
        np.testing.assert_array_equal(np.unique(cd["setId"]), [0, 1, 2])
    with pytest.raises(ValueError, match="allowed: vtu"):
        ff.export_fibers(case, format="vtp")  # type: ignore[arg-type]


def test_pyvista_reads_the_series(case: Path, tmp_path: Path) -> None:
    import pyvista as pv

    res = ff.read_results(case)
    pvd = ff.export_fibers(case, out=tmp_path / "vtu")
    reader = pv.get_reader(str(pvd))
    np.testing.assert_allclose(reader.time_values, res.times)
    grid = pv.read(str(tmp_path / "vtu" / f"fibers_{res.time_names[-1]}.vtu"))
    n_fib = sum(int(s.present[-1].sum()) for s in res)
    assert grid.n_cells == n_fib * N and grid.n_points == 2 * n_fib * N
    assert set(grid.point_data) >= I5_POINT and set(grid.cell_data) >= I5_CELL


def test_export_cli(case: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", str(case)]) == 0
    out = Path(capsys.readouterr().out.strip())
    assert out == case / "VTK" / "fibers" / "fibers.pvd" and out.is_file()
    assert main(["export", str(case.parent / "missing")]) == 1
    assert "no such case folder" in capsys.readouterr().err


@pytest.mark.solver
def test_export_repeats_the_solver_vtp(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The same names, and the same points, in the solver's .vtp and in the export."""
    import pyvista as pv

    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(case, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01})
    ff.run_case(case, env=foam_env, progress=False)
    res = ff.read_results(case)
    ff.export_fibers(case, results=res)
    t = res.time_names[-1]
    vtp = pv.read(str(case / "VTK" / "fiberCloud" / f"fiberCloud_{t}.vtp"))
    vtu = pv.read(str(case / "VTK" / "fibers" / f"fibers_{t}.vtu"))
    assert set(vtp.point_data) == set(vtu.point_data) == I5_POINT
    assert set(vtp.cell_data) == set(vtu.cell_data) == I5_CELL
    # one polyline per fibre through its 2N segment end points, the export's points
    n_fib = sum(s.n_fibers for s in res)
    assert vtp.n_cells == n_fib and vtp.n_points == vtu.n_points == 2 * N * n_fib
    np.testing.assert_allclose(vtp.points, vtu.points, rtol=0, atol=1e-9)  # ASCII VTK digits
    np.testing.assert_allclose(vtp.point_data["U"], vtu.point_data["U"], rtol=1e-8, atol=1e-15)
