"""Export of the fibres as polylines over time, for ParaView.

One file per written time plus a collection that ParaView opens as one time
series:

``vtu`` (meshio)
    ``fibers_<time>.vtu``: an unstructured grid whose cells are the segments,
    each a 2-node ``line`` between consecutive points along a fibre (meshio has
    no polyline cell). Cell data: ``fiber_id``, ``set_id``, ``segment_id``
    (int32), ``status`` (0 free, 1 stuck), ``Re`` [-], ``velocity`` [m/s],
    ``omega`` [1/s], ``axis`` [-], ``joint_force`` [N], ``d`` [m], ``l`` [m].
``vtp`` (pyvista)
    ``fibers_<time>.vtp``: polydata with one true polyline per fibre through
    its ``N + 1`` points. Cell data (per fibre): ``fiber_id``, ``set_id``,
    ``status``, ``end_to_end`` [m]; point data: ``point_id`` (0 .. N along
    the fibre).

Both come with ``fibers.pvd`` (a ParaView collection) and a
``fibers.<ext>.series`` file (ParaView's JSON time series). Points are the
segment ends (:meth:`foamfiber.FiberSetSeries.joints`) [m]; fibres absent at a
time (removed) are simply not in that time's file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from foamfiber._results import Results, read_results

__all__ = ["export_fibers"]

Format = Literal["vtu", "vtp"]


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


def _time_arrays(
    results: Results, k: int
) -> tuple[NDArray[np.float64], list[dict[str, NDArray[np.generic]]], list[int]]:
    """Points and per-fibre blocks of all sets at time index k."""
    points: list[NDArray[np.float64]] = []
    blocks: list[dict[str, NDArray[np.generic]]] = []
    counts: list[int] = []
    for set_id, s in enumerate(results):
        sel = s.present[k]
        n_f, n = int(sel.sum()), s.n_segments
        counts.append(n)
        if n_f == 0:
            continue
        j = s.joints()[k, sel]  # (F, N+1, 3)
        points.append(j.reshape(-1, 3))
        blocks.append(
            {
                "n_fibers": np.array(n_f),
                "n_segments": np.array(n),
                "fiber_id": s.fiber_id[sel],
                "set_id": np.full(n_f, set_id),
                "status": s.status[k, sel],
                "end_to_end": s.end_to_end()[k, sel],
                "Re": s.reynolds[k, sel],
                "velocity": s.velocity[k, sel],
                "omega": s.omega[k, sel],
                "axis": s.axis[k, sel],
                "joint_force": s.joint_force[k, sel],
                "d": np.broadcast_to(s.d, (n_f, n)),
                "l": np.broadcast_to(s.length, (n_f, n)),
            }
        )
    pts = np.concatenate(points) if points else np.zeros((0, 3))
    return pts, blocks, counts


def _write_vtu(
    path: Path, pts: NDArray[np.float64], blocks: list[dict[str, NDArray[np.generic]]]
) -> None:
    import meshio

    conn: list[NDArray[np.int64]] = []
    cell: dict[str, list[NDArray[np.generic]]] = {
        k: []
        for k in (
            "fiber_id",
            "set_id",
            "segment_id",
            "status",
            "Re",
            "velocity",
            "omega",
            "axis",
            "joint_force",
            "d",
            "l",
        )
    }
    base = 0
    for b in blocks:
        n_f, n = int(b["n_fibers"]), int(b["n_segments"])
        first = base + (n + 1) * np.arange(n_f)[:, None] + np.arange(n)[None, :]  # (F, N)
        conn.append(np.stack([first, first + 1], axis=-1).reshape(-1, 2))
        base += n_f * (n + 1)
        cell["fiber_id"].append(np.repeat(b["fiber_id"], n).astype(np.int32))
        cell["set_id"].append(np.repeat(b["set_id"], n).astype(np.int32))
        cell["segment_id"].append(np.tile(np.arange(n), n_f).astype(np.int32))
        cell["status"].append(np.repeat(b["status"], n).astype(np.int32))
        for key in ("Re", "d", "l"):
            cell[key].append(np.asarray(b[key], dtype=np.float64).reshape(-1))
        for key in ("velocity", "omega", "axis", "joint_force"):
            cell[key].append(np.asarray(b[key], dtype=np.float64).reshape(-1, 3))
    lines = np.concatenate(conn) if conn else np.zeros((0, 2), np.int64)
    data = {
        k: [np.concatenate(v) if v else np.zeros((0,) if k not in _VEC else (0, 3))]
        for k, v in cell.items()
    }
    mesh = meshio.Mesh(pts, [("line", lines)], cell_data=data)
    meshio.write(str(path), mesh, file_format="vtu")


_VEC = {"velocity", "omega", "axis", "joint_force"}


def _write_vtp(
    path: Path, pts: NDArray[np.float64], blocks: list[dict[str, NDArray[np.generic]]]
) -> None:
    import pyvista as pv

    lines: list[NDArray[np.int64]] = []
    cell: dict[str, list[NDArray[np.generic]]] = {
        "fiber_id": [],
        "set_id": [],
        "status": [],
        "end_to_end": [],
    }
    point_id: list[NDArray[np.int64]] = []
    base = 0
    for b in blocks:
        n_f, n = int(b["n_fibers"]), int(b["n_segments"])
        ids = base + (n + 1) * np.arange(n_f)[:, None] + np.arange(n + 1)[None, :]
        lines.append(np.concatenate([np.full((n_f, 1), n + 1), ids], axis=1).reshape(-1))
        point_id.append(np.tile(np.arange(n + 1), n_f))
        base += n_f * (n + 1)
        cell["fiber_id"].append(np.asarray(b["fiber_id"], dtype=np.int32))
        cell["set_id"].append(np.asarray(b["set_id"], dtype=np.int32))
        cell["status"].append(np.asarray(b["status"], dtype=np.int32))
        cell["end_to_end"].append(np.asarray(b["end_to_end"], dtype=np.float64))
    if lines:
        poly = pv.PolyData(pts.copy(), lines=np.concatenate(lines))
        for k, v in cell.items():
            poly.cell_data[k] = np.concatenate(v)
        poly.point_data["point_id"] = np.concatenate(point_id).astype(np.int32)
    else:
        poly = pv.PolyData()
    poly.save(str(path))


def export_fibers(
    case: str | os.PathLike[str],
    *,
    out: str | os.PathLike[str] | None = None,
    format: Format = "vtu",
    cloud: str = "fiberCloud",
    results: Results | None = None,
) -> Path:
    """Write the fibres of every written time as polylines for ParaView.

    Parameters
    ----------
    case
        Case folder with a written fibre state (or a reference output folder).
    out
        Output folder; ``CASE/VTK/fibers`` when None.
    format
        ``vtu`` (meshio, segments as 2-node lines) or ``vtp`` (pyvista, one
        polyline per fibre); see the module documentation for the arrays.
    cloud
        Cloud name.
    results
        Already read results (:func:`foamfiber.read_results`); read when None.

    Returns
    -------
    Path
        The ``fibers.pvd`` collection (``fibers.<format>.series`` is beside it).

    Raises
    ------
    ValueError
        If ``format`` is not ``vtu`` or ``vtp``.
    FileNotFoundError
        If the case has no written fibre state.

    """
    if format not in ("vtu", "vtp"):
        raise ValueError(f"format = {format!r}; allowed: vtu, vtp")
    res = results if results is not None else read_results(case, cloud=cloud)
    folder = Path(out) if out is not None else Path(case) / "VTK" / "fibers"
    folder.mkdir(parents=True, exist_ok=True)
    entries: list[tuple[float, str]] = []
    for k, (t, name) in enumerate(zip(res.times, res.time_names, strict=True)):
        pts, blocks, _ = _time_arrays(res, k)
        fname = f"fibers_{name}.{format}"
        if format == "vtu":
            _write_vtu(folder / fname, pts, blocks)
        else:
            _write_vtp(folder / fname, pts, blocks)
        entries.append((float(t), fname))
    pvd = folder / "fibers.pvd"
    _pvd(pvd, entries)
    _series(folder / f"fibers.{format}.series", entries)
    return pvd
