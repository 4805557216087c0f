"""Output of the fibre cloud: formats, precision, compression, restart, placement.

- a run restarted from a written time continues bit for bit whatever the output
  format: ascii (17 significant digits in the field files whatever
  ``writePrecision``), binary, ascii with ``writeCompression on`` (and binary
  with it, which OpenFOAM writes uncompressed);
  reference: the same run not interrupted (the same arithmetic);
- the precision rule: ascii field files carry 17 significant digits with
  ``writePrecision 6``, ``positions`` (read by ParaView only) the case's 6; the
  same state rounded to 6 digits (an independent rewrite of the field files)
  does not restart bit for bit, which is why the state keeps 17;
- with ``writeCompression on`` (ascii: OpenFOAM's Time turns it off for binary)
  every file of ``lagrangian/fiberCloud`` is gzipped, ``positions`` included, and
  ``foamfiber.read_results`` and VTK's OpenFOAM reader (``pyvista.POpenFOAMReader``)
  read it;
- the start-up placement is unchanged: ``checkFiberCloud -writeInitialState`` of
  two ``placement box`` sets in the 100x100 cavity gives the centres, axes and
  cells that the binaries of commit 77cf9d6 (before the start-up changes of issue
  13) wrote, stored in ``tests/data/placement_box_cavity.npz`` (made by
  ``_placement_reference`` below with those binaries).
"""

from __future__ import annotations

import gzip
import os
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import initial_state_root, read_field, read_results

from cloudcase import copy_tutorial, fiber_set, run, set_control, write_cloud_properties

pytestmark = pytest.mark.solver

FIELDS = Path("lagrangian") / "fiberCloud"
DATA = Path(__file__).resolve().parent / "data" / "placement_box_cavity.npz"
STATE_FIELDS = ("centre", "axis", "U", "omega", "jointForce", "Re")
NUMBER = re.compile(r"-?\d+\.\d*(?:e[-+]?\d+)?|-?\d+e[-+]?\d+")


def _field(folder: Path, name: str) -> np.ndarray:
    for p in (folder / name, folder / f"{name}.gz"):
        if p.exists():
            return read_field(p)
    raise FileNotFoundError(folder / name)


def _shear(tmp: Path, env: dict[str, str], fmt: str, compression: str) -> Path:
    """imposedShear (50 fibres, linear flow), 20 steps, written at 0.01 and 0.02."""
    case = copy_tutorial("imposedShear", tmp / f"{fmt}_{compression}")
    set_control(case, endTime="0.02", deltaT="1e-3", writeInterval="0.01",
                writeFormat=fmt, writeCompression=compression, writePrecision="6")
    run(["blockMesh"], case, env)
    return case


def _restarted(case: Path, env: dict[str, str], digits: int = 0) -> Path:
    """A copy of the run, restarted from 0.01 to 0.02 (the state rounded to `digits`)."""
    other = case.parent / f"{case.name}_restarted"
    shutil.copytree(case, other)
    shutil.rmtree(other / "0.02")
    if digits:
        changed = 0
        for name in STATE_FIELDS + ("d", "l"):
            p = other / "0.01" / FIELDS / name
            txt = p.read_text()
            j = txt.index("}", txt.index("FoamFile")) + 1
            body = NUMBER.sub(lambda m: f"{float(m.group(0)):.{digits}g}", txt[j:])
            changed += body != txt[j:]
            p.write_text(txt[:j] + body)
        assert changed >= 4
    set_control(other, startFrom="latestTime")
    run(["fiberIcoFoam"], other, env)
    assert "Restart: read 50 fibres from 0.01" in (other / "log.fiberIcoFoam").read_text()
    return other


@pytest.mark.parametrize(
    ("fmt", "compression"),
    [("ascii", "off"), ("binary", "off"), ("ascii", "on"), ("binary", "on")],
)
def test_restart_is_bit_exact_in_every_format(
    tmp_path: Path, foam_env: dict[str, str], fmt: str, compression: str
) -> None:
    case = _shear(tmp_path, foam_env, fmt, compression)
    run(["fiberIcoFoam"], case, foam_env)
    folder = case / "0.01" / FIELDS
    files = sorted(p.name for p in folder.iterdir())
    if compression == "on" and fmt == "ascii":
        # every file of the state gzipped, positions included (OpenFOAM's Time
        # turns compression off for binary: 'inefficient/ineffective')
        assert files and all(f.endswith(".gz") for f in files), files
        assert "positions.gz" in files
        with gzip.open(folder / "centre.gz", "rt", errors="replace") as f:
            assert f"format      {fmt};" in f.read(2000)
    else:
        assert "positions" in files and not any(f.endswith(".gz") for f in files), files
    other = _restarted(case, foam_env)
    for name in STATE_FIELDS:
        a = _field(case / "0.02" / FIELDS, name)
        b = _field(other / "0.02" / FIELDS, name)
        assert np.array_equal(a, b), f"{fmt}, compression {compression}: {name} differs"
    # read_results reads every format, the same numbers
    res = {s.name: s for s in read_results(other)}
    n = sum(s.n_fibers * s.n_segments for s in res.values())
    assert n == 350


def test_ascii_state_keeps_17_digits_and_positions_follow_write_precision(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _shear(tmp_path, foam_env, "ascii", "off")
    run(["fiberIcoFoam"], case, foam_env)
    folder = case / "0.01" / FIELDS

    def digits(path: Path) -> int:
        txt = path.read_text()
        body = txt[txt.index("}", txt.index("FoamFile")) + 1:]
        return max(len(re.sub(r"[-.]|e.*", "", m.group(0)).lstrip("0"))
                   for m in NUMBER.finditer(body))

    assert digits(folder / "centre") == 17
    assert digits(folder / "U") == 17
    assert digits(folder / "positions") == 6
    # the cells of positions are the cells of the segments, the points centre to 6 digits
    rows = re.findall(r"^\((\S+) (\S+) (\S+)\) (\d+)$", (folder / "positions").read_text(), re.M)
    pts = np.array([[float(x) for x in r[:3]] for r in rows])
    centre = _field(folder, "centre")
    assert len(rows) == len(centre) == 350
    np.testing.assert_allclose(pts, centre, rtol=5e-6, atol=0)
    # the state rounded to writePrecision 6 does not continue the same trajectory
    other = _restarted(case, foam_env, digits=6)
    a = _field(case / "0.02" / FIELDS, "centre")
    b = _field(other / "0.02" / FIELDS, "centre")
    assert not np.array_equal(a, b)
    assert np.max(np.abs(a - b)) < 1e-6  # but it is the state to 6 digits


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_compressed_output_is_read_by_vtk(tmp_path: Path, foam_env: dict[str, str]) -> None:
    pv = pytest.importorskip("pyvista")
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    case = _shear(tmp_path, foam_env, "ascii", "on")
    run(["fiberIcoFoam"], case, foam_env)
    assert (case / "0.02" / FIELDS / "positions.gz").exists()
    (case / "case.foam").touch()
    reader = pv.POpenFOAMReader(str(case / "case.foam"))
    for name in reader.patch_array_names:
        if name != "lagrangian/fiberCloud":
            reader.disable_patch_array(name)
    reader.enable_patch_array("lagrangian/fiberCloud")
    reader.reader.EnableAllLagrangianArrays()
    reader.set_active_time_value(0.02)
    cloud = reader.read()["lagrangian"]["fiberCloud"]
    folder = case / "0.02" / FIELDS
    centre, u = _field(folder, "centre"), _field(folder, "U")
    assert cloud.n_points == len(centre) == 350
    # points from positions (6 digits), fields in VTK's float32
    np.testing.assert_allclose(np.asarray(cloud.points), centre, rtol=1e-5, atol=0)
    np.testing.assert_allclose(np.asarray(cloud.point_data["U"]), u, rtol=1e-6,
                               atol=1e-6 * float(np.abs(u).max()))


# --------------------------------------------------------------------------- #
# start-up placement
# --------------------------------------------------------------------------- #
def _placement_case(tmp: Path, env: dict[str, str]) -> Path:
    """The 100x100 cavity, two box sets (400 straight, 100 zigzag fibres of 7)."""
    case = copy_tutorial("cavity", tmp)
    lo, hi = "(0.005 0.005 0.005)", "(0.095 0.095 0.005)"
    sets = fiber_set("straight", "shape straight; direction (1 1 0); initialVelocity zero;",
                     f"type box; count 400; seed 3; min {lo}; max {hi};") + fiber_set(
        "zigzag", "shape zigzag; direction (1 0 0); angle 60; initialVelocity zero;",
        f"type box; count 100; min {lo}; max {hi};")
    write_cloud_properties(case, flow="type interpolated; interpolationSchemes { U cellPoint; }",
                           sets=sets)
    set_control(case, writeFormat="binary")
    run(["blockMesh"], case, env)
    return case


def _initial_placement(case: Path, env: dict[str, str]) -> dict[str, np.ndarray]:
    run(["checkFiberCloud", "-writeInitialState"], case, env)
    folder = initial_state_root(case) / "0" / FIELDS
    rows = re.findall(r"^\(\S+ \S+ \S+\) (\d+)$", (folder / "positions").read_text(), re.M)
    return {"centre": _field(folder, "centre"), "axis": _field(folder, "axis"),
            "cell": np.array([int(r) for r in rows], dtype=np.int32)}


def test_startup_placement_is_unchanged(tmp_path: Path, foam_env: dict[str, str]) -> None:
    got = _initial_placement(_placement_case(tmp_path, foam_env), foam_env)
    want = np.load(DATA)
    assert got["centre"].shape == want["centre"].shape == (3500, 3)
    for key in ("centre", "axis", "cell"):
        assert np.array_equal(got[key], want[key]), key


def _placement_reference(platform: str) -> None:
    """Write DATA with the binaries of `platform` (``.../platforms/linux64GccDPInt32Opt``
    of a build before the start-up changes): ``python tests/test_output.py PLATFORM``."""
    import tempfile

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from conftest import _runtime_environment

    env = _runtime_environment()
    env["PATH"] = f"{platform}/bin:{env['PATH']}"
    env["LD_LIBRARY_PATH"] = f"{platform}/lib:{env['LD_LIBRARY_PATH']}"
    with tempfile.TemporaryDirectory() as tmp:
        got = _initial_placement(_placement_case(Path(tmp), env), env)
    DATA.parent.mkdir(exist_ok=True)
    np.savez_compressed(DATA, **got)


if __name__ == "__main__":
    _placement_reference(sys.argv[1])
