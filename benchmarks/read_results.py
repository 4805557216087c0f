"""Reading fibre results: foamfiber.read_results against foamlib and pyvista's OpenFOAM reader.

A case of about 1e4 fibres (the imposedShear tutorial with ``placement.count``
raised to 3334 per set: 10002 fibres of 7 segments, 70014 segments) is run by
fiberIcoFoam for a few steps, once with ``writeFormat ascii`` and once with
``binary``; then the lagrangian fields of every written time (``centre``,
``axis``, ``U``, ``omega``, ``jointForce``, ``setId``, ``fiberId``,
``segmentId``, ``status``, ``d``, ``l``, ``Re``) are read by

``read_results``
    :func:`foamfiber.read_results`: every field at every written time, with
    the state dictionary, grouped by set into ``(T, F, N, ...)`` arrays.
``read_results (foamlib parser)``
    the same, with foamlib's ``FoamFile(path)[None]`` parsing each field.
``own parser, fields``
    :func:`foamfiber.read_field` on each field file (no grouping).
``foamlib, fields``
    ``foamlib.FoamFile(path)[None]`` on each field file.
``pyvista POpenFOAMReader``
    VTK's OpenFOAM reader (new reader each repeat, lagrangian cloud only,
    every lagrangian array enabled, each written time), arrays to numpy; it
    reads the legacy ``positions`` file for the points and gives every
    lagrangian float field in single precision (float32, also with
    ``Use64BitFloats``), so it is checked to 1e-6 only.

The candidates run interleaved (one repeat of each in turn, ``--repeats``
times) and the table gives the median wall time and the ratio to
``read_results``. Every candidate's arrays are checked equal to
``read_field``'s first.

Run: ``.venv/bin/python benchmarks/read_results.py [--repeats 7] [--fibres 10002] [--keep DIR]``
(needs the built solver; ``. etc/bashrc`` is sourced for it).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import ROOT, foam_env, median, stamp, table  # noqa: E402

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

from foamfiber._results import (  # noqa: E402
    REQUIRED_FIELDS,
    _file,
    _foamlib_field,
    _read_results,
    read_field,
    read_results,
    written_times,
)

SETS = ("horizontal", "vertical", "zigzag")


def make_case(dest: Path, write_format: str, fibres: int) -> Path:
    """Copy the imposedShear tutorial, raise the counts, run fiberIcoFoam for 4 steps."""
    if dest.exists():
        shutil.rmtree(dest)
    src = ROOT / "tutorials" / "imposedShear"
    dest.mkdir(parents=True)
    for sub in ("0.orig", "constant", "system"):
        shutil.copytree(src / sub, dest / sub)
    shutil.copytree(src / "0.orig", dest / "0")
    env = foam_env()
    per_set = -(-fibres // len(SETS))

    def foam_dict(entry: str, value: str, file: str) -> None:
        subprocess.run(
            ["foamDictionary", "-entry", entry, "-set", value, file],
            cwd=dest,
            env=env,
            check=True,
            capture_output=True,
        )

    for entry, value in (
        ("writeFormat", write_format),
        ("endTime", "0.004"),
        ("deltaT", "0.001"),
        ("writeInterval", "0.002"),
    ):
        foam_dict(entry, value, "system/controlDict")
    for s in SETS:
        foam_dict(f"fiberSets/{s}/placement/count", str(per_set), "constant/fiberCloudProperties")
    for app in ("blockMesh", "fiberIcoFoam"):
        with open(dest / f"log.{app}", "w") as log:
            subprocess.run([app], cwd=dest, env=env, check=True, stdout=log, stderr=log)
    (dest / "case.foam").touch()
    return dest


def field_files(case: Path) -> list[Path]:
    out = []
    for t in written_times(case):
        folder = case / t / "lagrangian" / "fiberCloud"
        for name in REQUIRED_FIELDS:
            p = _file(folder, name)
            assert p is not None, folder / name
            out.append(p)
    return out


def own_fields(case: Path) -> dict[str, np.ndarray]:
    return {f"{p.parent.parent.parent.name}/{p.name}": read_field(p) for p in field_files(case)}


def foamlib_fields(case: Path) -> dict[str, np.ndarray]:
    return {f"{p.parent.parent.parent.name}/{p.name}": _foamlib_field(p) for p in field_files(case)}


def pyvista_fields(case: Path) -> dict[str, np.ndarray]:
    import pyvista as pv

    reader = pv.POpenFOAMReader(str(case / "case.foam"))
    for name in reader.patch_array_names:
        if name != "lagrangian/fiberCloud":
            reader.disable_patch_array(name)
    reader.enable_patch_array("lagrangian/fiberCloud")
    reader.reader.EnableAllLagrangianArrays()
    out = {}
    for t in written_times(case):
        reader.set_active_time_value(float(t))
        cloud = reader.read()["lagrangian"]["fiberCloud"]
        for name in REQUIRED_FIELDS:
            out[f"{t}/{name}"] = np.asarray(cloud.point_data[name])
    return out


def results_own(case: Path) -> Any:
    return read_results(case)


def results_foamlib(case: Path) -> Any:
    return _read_results(case, cloud="fiberCloud", times=None, initial=False, reader=_foamlib_field)


CANDIDATES: dict[str, Callable[[Path], Any]] = {
    "read_results": results_own,
    "read_results (foamlib parser)": results_foamlib,
    "own parser, fields": own_fields,
    "foamlib, fields": foamlib_fields,
    "pyvista POpenFOAMReader": pyvista_fields,
}


def check_equal(case: Path) -> None:
    """Every candidate reads the same numbers."""
    want = own_fields(case)
    for name, got in (("foamlib", foamlib_fields(case)), ("pyvista", pyvista_fields(case))):
        for key, a in want.items():
            b = got[key]
            if a.dtype.kind in "iu":
                ok = np.array_equal(a, np.asarray(b).astype(np.int64).reshape(a.shape))
            elif name == "pyvista":
                # VTK's reader gives lagrangian fields as float32 (even with
                # Use64BitFloats): equal to single precision only
                b64 = np.asarray(b, dtype=np.float64).reshape(a.shape)
                ok = np.allclose(a, b64, rtol=1e-6, atol=1e-6 * float(np.abs(a).max()))
            else:
                ok = np.array_equal(a, np.asarray(b, dtype=np.float64).reshape(a.shape))
            if not ok:
                raise SystemExit(f"{name} differs from read_field on {case}/{key}")
    a, b = results_own(case), results_foamlib(case)
    for s in a:
        if not np.array_equal(s.centre, b[s.name].centre, equal_nan=True):
            raise SystemExit(f"read_results with foamlib's parser differs on {case} set {s.name}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--fibres", type=int, default=10002)
    parser.add_argument("--keep", type=Path, default=None, help="make the cases here and keep them")
    args = parser.parse_args()
    base = args.keep or Path(tempfile.mkdtemp(prefix="read_results_"))
    cases = {fmt: make_case(base / fmt, fmt, args.fibres) for fmt in ("ascii", "binary")}
    for case in cases.values():
        check_equal(case)
    rows = []
    for fmt, case in cases.items():
        n_seg = sum(s.n_fibers * s.n_segments for s in read_results(case, times=None))
        times: dict[str, list[float]] = {k: [] for k in CANDIDATES}
        for _ in range(args.repeats):
            for name, fn in CANDIDATES.items():
                t0 = time.perf_counter()
                fn(case)
                times[name].append(time.perf_counter() - t0)
        ref = median(times["read_results"])
        n_t = len(written_times(case))
        size = sum(p.stat().st_size for p in field_files(case)) / 1e6
        for name, ts in times.items():
            rows.append(
                (
                    fmt,
                    f"{n_t} x {n_seg}",
                    f"{size:.1f}",
                    name,
                    f"{median(ts):.4f}",
                    f"{median(ts) / ref:.2f}",
                )
            )
    print(stamp("benchmarks/read_results.py"))
    print(
        table(
            ("format", "times x segments", "MB", "reader", "median [s]", "/ read_results"),
            rows,
        )
    )
    if args.keep is None:
        shutil.rmtree(base)


if __name__ == "__main__":
    main()
