"""Export of the fibres over time as a meshio ``.vtu`` series, for ParaView and meshio.

The solver writes ``VTK/<cloud>/<cloud>_<time>.vtp``, one polyline per fibre;
this writes what it does not: a grid meshio reads (it has no polyline cell),
also for the in-memory results of :func:`foamfiber.run_reference`.

``fibers_<time>.vtu`` (one per written time)
    Points: the ``2N`` segment end points of each fibre in order, the start
    and end of each segment (``centre -/+ l axis / 2``) [m], as in the
    solver's ``.vtp``. Cells: one 2-node ``line`` per segment.
    Point data (the segment's value on both of its end points), under the
    lagrangian field names: ``U`` [m/s], ``omega`` [1/s], ``axis`` [-],
    ``centre`` [m], ``d`` [m], ``l`` [m], ``Re`` [-], ``jointForce`` [N],
    ``segmentId``; with elastic joints also ``y`` [-], ``jointMoment`` [N m],
    ``theta0`` [rad] and, with a pinned start, ``anchorForce`` [N] (where
    written at every time). Cell data: ``fiberId``, ``setId``, ``status``
    (0 free, 1 stuck).
``fibers.pvd`` and ``fibers.vtu.series``
    The time series, as a ParaView collection and as ParaView's JSON series.

Fibres absent at a time (removed, escaped) are not in that time's file.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from foamfiber._results import OPTIONAL_FIELDS, FiberSetSeries, Results, read_results

if TYPE_CHECKING:
    import pyvista as pv

__all__ = ["CELL_ARRAYS", "POINT_ARRAYS", "export_fibers", "read_fibres_vtk", "read_vtk_series"]

Format = Literal["vtu"]

#: Per-segment arrays (point data) by name, with the :class:`FiberSetSeries`
#: attribute each comes from (I5: the lagrangian field names)
POINT_ARRAYS: dict[str, str] = {
    "U": "velocity",
    "omega": "omega",
    "axis": "axis",
    "centre": "centre",
    "d": "d",
    "l": "length",
    "Re": "reynolds",
    "jointForce": "joint_force",
    "segmentId": "",
    **OPTIONAL_FIELDS,
}

#: Per-fibre arrays (cell data) by name
CELL_ARRAYS: tuple[str, ...] = ("fiberId", "setId", "status")


def _pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    lines += [f'    <DataSet timestep="{t!r}" part="0" file="{f}"/>' for t, f in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines))


def _series(path: Path, entries: list[tuple[float, str]]) -> None:
    doc = {"file-series-version": "1.0", "files": [{"name": f, "time": t} for t, f in entries]}
    path.write_text(json.dumps(doc, indent=2) + "\n")


def _set_arrays(
    s: FiberSetSeries, k: int, set_id: int, names: list[str]
) -> tuple[NDArray[np.float64], dict[str, NDArray[Any]], dict[str, NDArray[Any]]]:
    """Points ``(2 F N, 3)``, point data and cell data ``(F N, ...)`` of one set at time k."""
    sel = s.present[k]
    n_f, n = int(sel.sum()), s.n_segments
    start, end = s.state(k).segment_ends()  # (F, N, 3) each
    points = np.stack([start, end], axis=2).reshape(-1, 3)
    point: dict[str, NDArray[Any]] = {}
    for name in names:
        attr = POINT_ARRAYS[name]
        if name == "segmentId":
            seg: NDArray[Any] = np.broadcast_to(np.arange(n, dtype=np.int32), (n_f, n))
        elif attr in ("d", "length"):
            seg = np.broadcast_to(getattr(s, attr), (n_f, n))
        elif getattr(s, attr) is None:
            # a field of other sets (elastic joints): zero here, as the solver writes it
            seg = np.zeros((n_f, n, 3))
        else:
            seg = getattr(s, attr)[k, sel]
        # the segment's value on both of its end points
        point[name] = np.repeat(seg.reshape((n_f * n, -1)), 2, axis=0).reshape(
            (2 * n_f * n,) + seg.shape[2:]
        )
    cell: dict[str, NDArray[Any]] = {
        "fiberId": np.repeat(s.fiber_id[sel], n).astype(np.int32),
        "setId": np.full(n_f * n, set_id, np.int32),
        "status": np.repeat(s.status[k, sel], n).astype(np.int32),
    }
    return points, point, cell


def _write_vtu(path: Path, res: Results, k: int, names: list[str]) -> None:
    import meshio

    pts, point, cell = [], [], []
    for set_id, s in enumerate(res):
        if not s.present[k].any():
            continue
        p, pd, cd = _set_arrays(s, k, set_id, names)
        pts.append(p)
        point.append(pd)
        cell.append(cd)
    if pts:
        points = np.concatenate(pts)
        pdata = {n: np.concatenate([b[n] for b in point]) for n in names}
        cdata = {n: [np.concatenate([b[n] for b in cell])] for n in CELL_ARRAYS}
    else:
        points = np.zeros((0, 3))
        pdata = {
            n: np.zeros((0, 3) if n not in ("d", "l", "Re", "segmentId") else 0) for n in names
        }
        cdata = {n: [np.zeros(0, np.int32)] for n in CELL_ARRAYS}
    lines = np.arange(points.shape[0], dtype=np.int64).reshape(-1, 2)
    mesh = meshio.Mesh(points, [("line", lines)], point_data=pdata, cell_data=cdata)
    meshio.write(str(path), mesh, file_format="vtu")


def export_fibers(
    case: str | os.PathLike[str],
    *,
    out: str | os.PathLike[str] | None = None,
    format: Format = "vtu",
    cloud: str = "fiberCloud",
    results: Results | None = None,
) -> Path:
    """Write the fibres of every written time as a meshio ``.vtu`` time series.

    Parameters
    ----------
    case
        Case folder (with a written fibre state unless ``results`` is given).
    out
        Output folder; ``CASE/VTK/fibers`` when None.
    format
        ``vtu``, the only one: the solver writes the ``.vtp`` polylines
        itself (``VTK/<cloud>/``). See the module documentation for the arrays.
    cloud
        Cloud name.
    results
        Already read results (:func:`foamfiber.read_results`); read when None.

    Returns
    -------
    Path
        The ``fibers.pvd`` collection (``fibers.vtu.series`` is beside it).

    Raises
    ------
    ValueError
        If ``format`` is not ``vtu``.
    FileNotFoundError
        If the case has no written fibre state.

    """
    if format != "vtu":
        raise ValueError(
            f"format = {format!r}; allowed: vtu (the solver writes the fibres as .vtp "
            f"polylines itself, in VTK/{cloud}/)"
        )
    res = results if results is not None else read_results(case, cloud=cloud)
    folder = Path(out) if out is not None else Path(case) / "VTK" / "fibers"
    folder.mkdir(parents=True, exist_ok=True)
    # the optional fields where some set has them
    names = [
        n
        for n, attr in POINT_ARRAYS.items()
        if n not in OPTIONAL_FIELDS or any(getattr(s, attr) is not None for s in res)
    ]
    entries: list[tuple[float, str]] = []
    for k, (t, name) in enumerate(zip(res.times, res.time_names, strict=True)):
        fname = f"fibers_{name}.vtu"
        _write_vtu(folder / fname, res, k, names)
        entries.append((float(t), fname))
    pvd = folder / "fibers.pvd"
    _pvd(pvd, entries)
    _series(folder / "fibers.vtu.series", entries)
    return pvd


#: What :func:`read_fibres_vtk` reads
VTK_SUFFIXES = (".vtp", ".pvtp", ".vtu")


def read_fibres_vtk(path: str | os.PathLike[str]) -> pv.PolyData:
    """Read one fibre VTK file of the solver (or of :func:`export_fibers`) as pyvista PolyData.

    ``pyvista.read`` reads a serial run's ``.vtp`` but not the ``.pvtp`` a
    parallel run writes (one piece per processor, ``<cloud>_<time>/*.vtp``);
    this reads both, and ``export_fibers``' ``.vtu``.

    Parameters
    ----------
    path
        A ``.vtp``, ``.pvtp`` or ``.vtu`` file.

    Returns
    -------
    pyvista.PolyData
        The solver's files: one polyline cell per fibre through its ``2 N``
        segment end points [m] (all processors' pieces appended, processor
        order); point data ``centre`` [m], ``U`` [m/s], ``omega`` [1/s],
        ``axis``, ``d`` [m], ``l`` [m], ``Re``, ``jointForce`` [N],
        ``segmentId``, ...; cell data ``fiberId``, ``setId``, ``status``. A
        ``.vtu`` of ``export_fibers`` as its surface (a line per segment).

    Raises
    ------
    FileNotFoundError
        If the file (or a piece the ``.pvtp`` names) does not exist.
    ValueError
        If the suffix is not one of :data:`VTK_SUFFIXES`, or the file is not
        readable VTK XML.

    """
    import pyvista as pv

    path = Path(path)
    if path.suffix not in VTK_SUFFIXES:
        raise ValueError(f"{path}: not a fibre VTK file (allowed: {', '.join(VTK_SUFFIXES)})")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    if path.suffix == ".pvtp":
        from vtkmodules.vtkIOXML import vtkXMLPPolyDataReader

        for piece in re.findall(r'<Piece\s+Source="([^"]+)"', path.read_text(errors="replace")):
            if not (path.parent / piece).is_file():
                raise FileNotFoundError(f"{path}: piece {piece} missing")
        reader: Any = vtkXMLPPolyDataReader()
    elif path.suffix == ".vtp":
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

        reader = vtkXMLPolyDataReader()
    else:
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

        reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    if reader.GetErrorCode():
        raise ValueError(f"{path}: not readable VTK XML (vtk error code {reader.GetErrorCode()})")
    data: Any = pv.wrap(reader.GetOutput())
    return data if isinstance(data, pv.PolyData) else data.extract_surface()


def read_vtk_series(
    path: str | os.PathLike[str],
    *,
    times: list[float] | None = None,
    cloud: str = "fiberCloud",
) -> list[tuple[float, pv.PolyData]]:
    """Read the fibres of every time of a VTK series, one pyvista PolyData per time.

    ``pyvista.read`` of a ``.vtp.series`` returns its first file only, and it
    cannot read a parallel run's ``.pvtp``; this reads each file of the series
    with :func:`read_fibres_vtk`.

    Parameters
    ----------
    path
        A ``.vtp.series`` / ``.vtu.series`` (ParaView's JSON series), a case
        folder (its ``VTK/<cloud>/<cloud>.vtp.series``), or one ``.vtp`` /
        ``.pvtp`` (a series of one, at the time the series next to it gives
        it, else NaN).
    times
        Times [s] to read, each the nearest time of the series; every time
        when None.
    cloud
        Cloud name (for a case folder).

    Returns
    -------
    list of (float, pyvista.PolyData)
        (time [s], fibres) by time; see :func:`read_fibres_vtk`.

    Raises
    ------
    FileNotFoundError
        If the series, or a file it names, does not exist.
    ValueError
        If the series is not ParaView's JSON series, or has no file.

    """
    path = Path(path)
    if path.is_dir():
        path = path / "VTK" / cloud / f"{cloud}.vtp.series"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no fibre VTK output; run the case first")
    if path.suffix in VTK_SUFFIXES:
        entries = [(math.nan, path)]
        sibling = path.parent / f"{cloud}.vtp.series"
        if sibling.is_file():
            entries = [(t, f) for t, f in _series_entries(sibling) if f == path] or entries
    else:
        entries = _series_entries(path)
    if times is not None:
        every = entries
        entries = [every[int(np.argmin([abs(e[0] - t) for e in every]))] for t in times]
    return [(t, read_fibres_vtk(f)) for t, f in entries]


def _series_entries(path: Path) -> list[tuple[float, Path]]:
    """(time [s], file) of every entry of a ParaView JSON series, by time."""
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        doc = json.loads(path.read_text())
        files = [(float(f["time"]), path.parent / str(f["name"])) for f in doc["files"]]
    except (ValueError, KeyError, TypeError) as e:
        raise ValueError(
            f"{path}: not a ParaView file series (JSON with 'files': [{{'name', 'time'}}]): {e}"
        ) from None
    if not files:
        raise ValueError(f"{path}: a series without files")
    return sorted(files, key=lambda e: e[0])
