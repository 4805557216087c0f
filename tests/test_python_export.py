"""Export of the fibres as polylines over time (.vtu/.vtp + .pvd + .series).

References: the arrays the files were written from
(:meth:`foamfiber.FiberSetSeries.joints` and the per-segment fields), read
back with meshio and with pyvista (VTK's own readers, as ParaView uses), and
the time values of the results.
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


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    c = ff.new_case("imposedShear", tmp_path_factory.mktemp("exp") / "shear")
    ff.set_parameters(
        c,
        {
            "controlDict.endTime": 0.02,
            "controlDict.writeInterval": 0.01,
            "wallInteraction": "remove",
        },
    )
    ff.run_reference(c)
    return c / "reference"


def test_vtu_time_series(case: Path, tmp_path: Path) -> None:
    res = ff.read_results(case)
    pvd = ff.export_fibers(case, out=tmp_path / "vtu")
    assert pvd == tmp_path / "vtu" / "fibers.pvd"
    sets = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    assert [float(d.get("timestep", "nan")) for d in sets] == list(res.times)
    series = json.loads((tmp_path / "vtu" / "fibers.vtu.series").read_text())
    assert [f["time"] for f in series["files"]] == list(res.times)
    for k, d in enumerate(sets):
        mesh = meshio.read(tmp_path / "vtu" / d.get("file", ""))
        joints = np.concatenate([s.joints()[k][s.present[k]].reshape(-1, 3) for s in res])
        np.testing.assert_array_equal(mesh.points, joints)
        lines = mesh.cells_dict["line"]
        n_fib = sum(int(s.present[k].sum()) for s in res)
        assert lines.shape == (n_fib * N, 2)
        # each segment joins consecutive points of its fibre
        np.testing.assert_array_equal(lines[:, 1] - lines[:, 0], 1)
        cd = {key: v[0] for key, v in mesh.cell_data.items()}
        assert {"fiber_id", "set_id", "segment_id", "Re", "velocity"} <= set(cd)
        np.testing.assert_array_equal(cd["segment_id"][:N], np.arange(N))
        np.testing.assert_array_equal(np.unique(cd["set_id"]), [0, 1, 2])
        vel = np.concatenate([s.velocity[k][s.present[k]].reshape(-1, 3) for s in res])
        np.testing.assert_array_equal(cd["velocity"], vel)


def test_vtp_polylines_and_pyvista_reads_the_series(case: Path, tmp_path: Path) -> None:
    import pyvista as pv

    res = ff.read_results(case)
    pvd = ff.export_fibers(case, out=tmp_path / "vtp", format="vtp")
    reader = pv.get_reader(str(pvd))
    np.testing.assert_allclose(reader.time_values, res.times)
    poly = pv.read(str(tmp_path / "vtp" / f"fibers_{res.time_names[-1]}.vtp"))
    n_fib = sum(int(s.present[-1].sum()) for s in res)
    assert poly.n_lines == n_fib
    assert poly.n_points == n_fib * (N + 1)
    np.testing.assert_array_equal(poly.cell_data["fiber_id"][:3], res["horizontal"].fiber_id[:3])
    e2e = np.concatenate([s.end_to_end()[-1][s.present[-1]] for s in res])
    np.testing.assert_allclose(poly.cell_data["end_to_end"], e2e, rtol=1e-15)
    with pytest.raises(ValueError, match="allowed: vtu, vtp"):
        ff.export_fibers(case, format="vtk")  # type: ignore[arg-type]


def test_export_cli(case: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", str(case), "--format", "vtp"]) == 0
    out = Path(capsys.readouterr().out.strip())
    assert out == case / "VTK" / "fibers" / "fibers.pvd" and out.is_file()
    assert main(["export", str(case.parent / "missing")]) == 1
    assert "no such case folder" in capsys.readouterr().err
