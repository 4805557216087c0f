#!/usr/bin/env python3
"""Pictures of the ductContraction tutorial: the 3D duct, its flow and its fibres.

``foamfiber pictures`` draws any case: slice planes with every fibre over them
(``--planes``), or a 3D view (``--camera 3d``). This script draws what is
particular to the duct, off screen (pyvista through EGL, as ``foamfiber
pictures``), for each written time:

``images/fibres_t<time>.png``
    The duct in perspective from above: the mean-flow speed |U| on the
    mid-plane z = 0 (viridis), the outline of the walls, and the fibres of the
    upper half (centre of mass z > 0) as tubes coloured by fibre set; rulers
    in metres along the duct and across the inlet.
``images/alignment_t<time>.png``
    A closer view of the contraction (the mid-plane in grey: one colour bar),
    the fibres coloured by their alignment with the duct axis,
    |e_x . (end - start)| / (end-to-end length) (1: along the flow); a ruler
    along the contraction.

and once:

``images/alignment.png``
    The mean alignment of the fibres and their end-to-end length over their
    contour length against x, per set, at the last time, of all fibres and of
    those in the core of the duct (:func:`region`), with the contraction
    marked (matplotlib). ``--table`` prints the same means per section.
``images/fibres.png``
    The number of fibres injected, in the duct and escaped per set against
    time, from the ``fiberCloud: per set:`` lines of the solver log.

The fibres come from ``VTK/fiberCloud/fiberCloud.vtp.series`` (one ``.vtp``
per time, or a ``.pvtp`` of a parallel run); the flow from the time folders
(``pyvista.POpenFOAMReader``, a parallel case after ``reconstructPar``).
The tubes are drawn 20 (close view) and 35 (whole duct) times thicker than the
fibres (20 um would be invisible).

Usage: ``python pictures.py [CASE] [--times T ...] [--table]`` (default: this
folder, every written time with fibres in the duct).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

# Must be set before vtk is imported: no X display, render via EGL.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

#: Colours of the fibre sets in the order of ``fiberSets`` (red, black, orange, ...)
SET_COLOURS = ("#e41a1c", "#000000", "#ff7f00", "#377eb8", "#ff33cc", "#a6cee3")

#: Where the contraction starts and ends along x [m] (system/blockMeshDict)
CONTRACTION = (0.1, 0.2)


def set_names(case: Path) -> list[str]:
    """Return the fibre set names of ``constant/fiberCloudProperties`` in setId order."""
    import foamfiber

    return [str(name) for name in foamfiber.FiberCase(case)["fiberSets"]]


def fibre_series(case: Path) -> list[tuple[float, Path]]:
    """Return (time [s], file) of every fibre VTK file of the case, by time."""
    series = case / "VTK" / "fiberCloud" / "fiberCloud.vtp.series"
    if not series.is_file():
        raise FileNotFoundError(f"{series}: no fibre VTK output; run the case first")
    files = json.loads(series.read_text())["files"]
    return sorted((float(f["time"]), series.parent / f["name"]) for f in files)


def read_fibres(path: Path) -> Any:
    """Read one fibre VTK file (``.vtp`` or ``.pvtp``) as a pyvista PolyData.

    One polyline cell per fibre through the 2 N segment end points; cell data
    ``setId``, point data ``centre`` [m], ``U`` [m/s], ``Re`` [-], ...
    (:func:`foamfiber.read_fibres_vtk`: ``pyvista.read`` knows no ``.pvtp``).
    """
    import foamfiber

    return foamfiber.read_fibres_vtk(path)


def fibre_geometry(
    poly: Any,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Return per fibre its set index, the centre of its points and its end-to-end vector.

    Returns
    -------
    set_id : ndarray, shape (F,)
        ``setId`` of each fibre (the order of ``fiberSets``).
    centre : ndarray, shape (F, 3)
        Mean of the fibre's points [m] (its centre of mass for equal segments).
    end_to_end : ndarray, shape (F, 3)
        Last point minus first point [m].

    """
    n = poly.n_cells
    set_id = np.asarray(poly.cell_data["setId"], dtype=np.int64) if n else np.zeros(0, np.int64)
    centre = np.zeros((n, 3))
    e2e = np.zeros((n, 3))
    pts = np.asarray(poly.points, dtype=float)
    for c in range(n):
        ids = np.asarray(poly.get_cell(c).point_ids)
        centre[c] = pts[ids].mean(axis=0)
        e2e[c] = pts[ids[-1]] - pts[ids[0]]
    return set_id, centre, e2e


def half_width(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Half width of the square duct at ``x`` [m] (system/blockMeshDict), [m]."""
    x = np.asarray(x, dtype=float)
    inside = 0.015 + 0.005 * np.cos(np.pi * (np.clip(x, *CONTRACTION) - CONTRACTION[0]) / 0.1)
    return np.asarray(inside)


def region(centre: NDArray[np.float64]) -> NDArray[np.str_]:
    """``core``, ``wall`` or ``between`` for each fibre centre ``(F, 3)`` [m].

    With ``r = max(|y|, |z|) / h(x)`` (0 on the axis, 1 at the wall): core
    ``r < 1/2`` (a quarter of the cross-section), wall ``r > 4/5`` (the outer
    fifth of the half-width, 36 % of the cross-section), between otherwise.
    """
    r = np.max(np.abs(centre[:, 1:]), axis=1) / half_width(centre[:, 0])
    return np.where(r < 0.5, "core", np.where(r > 0.8, "wall", "between"))


def alignment(e2e: NDArray[np.float64]) -> NDArray[np.float64]:
    """|cos| of the angle between each end-to-end vector ``(F, 3)`` [m] and x, ``(F,)`` [-]."""
    length = np.linalg.norm(e2e, axis=1)
    return np.abs(e2e[:, 0]) / np.where(length > 0, length, 1.0)


def flow_slice(case: Path, t: float) -> tuple[Any, Any, float]:
    """Return the mid-plane z = 0 with |U| (cell data ``speed`` [m/s]), walls' edges, max |U|."""
    import pyvista as pv

    foam = case / "case.foam"
    foam.touch(exist_ok=True)
    reader: Any = pv.POpenFOAMReader(str(foam))
    reader.enable_all_cell_arrays()
    times = np.asarray(reader.time_values, dtype=float)
    reader.set_active_time_value(float(times[np.argmin(np.abs(times - t))]))
    data: Any = reader.read()
    mesh = data["internalMesh"]
    plane = mesh.slice(normal="z", origin=(0.15, 0.0, 0.0))
    plane.cell_data["speed"] = np.linalg.norm(np.asarray(plane.cell_data["U"]), axis=1)
    walls = data["boundary"]["walls"].extract_feature_edges(
        boundary_edges=True, feature_edges=True, manifold_edges=False, feature_angle=20
    )
    return plane, walls, float(np.max(plane.cell_data["speed"]))


def _plotter(window_size: tuple[int, int]) -> Any:
    import pyvista as pv

    pv.OFF_SCREEN = True
    plotter: Any = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.set_background("white")
    return plotter


def _camera(plotter: Any, zoom: bool) -> None:
    """Look from above and the inlet side: at the whole duct, or at the contraction (zoom)."""
    cam = plotter.camera
    cam.up = (0.0, 0.0, 1.0)
    cam.view_angle = 30.0
    if zoom:
        cam.focal_point = (0.155, 0.0, 0.0)
        cam.position = (0.105, -0.075, 0.13)
    else:
        cam.focal_point = (0.15, 0.0, 0.0)
        cam.position = (0.10, -0.20, 0.32)
        plotter.reset_camera()  # the whole duct, seen from this direction
        cam.zoom(1.9)


def _rulers(plotter: Any, zoom: bool) -> None:
    """Scales in metres below the duct: along it (x) and across its inlet (its width).

    A ruler's labels are distances from its start: x in the view of the whole
    duct (it starts at the inlet), x - 0.1 m in the view of the contraction.
    """
    z = -0.02
    ticks = {"font_size_factor": 0.5, "label_size_factor": 0.7, "tick_color": "black"}
    if zoom:
        plotter.add_ruler(
            (0.1, -0.021, z),
            (0.2, -0.021, z),
            title="x - 0.1 m [m]",
            number_labels=5,
            label_format="%.3f",
            label_color="black",
            **ticks,
        )
    else:
        plotter.add_ruler(
            (0.0, -0.024, z),
            (0.3, -0.024, z),
            title="x [m]",
            number_labels=7,
            label_format="%.2f",
            label_color="black",
            **ticks,
        )
        plotter.add_ruler(
            (-0.004, 0.02, z),
            (-0.004, -0.02, z),
            title="inlet width [m]",
            number_labels=3,
            label_format="%.2f",
            label_color="black",
            **ticks,
        )


def _compose(
    img: NDArray[np.uint8],
    path: Path,
    *,
    title: str,
    bars: Sequence[tuple[str, str, tuple[float, float]]],
    handles: Sequence[tuple[str, str]],
) -> None:
    """Save the rendered image with colour bars (label, colour map, range) and a legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    h, w = img.shape[:2]
    fig, ax = plt.subplots(
        figsize=(w / 100 + 2.2 * len(bars), h / 100 + 0.9), dpi=100, layout="constrained"
    )
    ax.imshow(img)
    ax.set_axis_off()
    ax.set_title(title)
    for label, cmap, (lo, hi) in bars:
        bar = fig.colorbar(ScalarMappable(Normalize(lo, hi), cmap=cmap), ax=ax, shrink=0.7)
        bar.set_label(label)
    if handles:
        lines = [Line2D([], [], color=c, lw=4, label=lab) for lab, c in handles]
        fig.legend(
            handles=lines,
            loc="outside lower center",
            ncol=len(lines),
            title="fibre sets",
            facecolor="0.85",
        )
    fig.savefig(path)
    plt.close(fig)


def render_time(
    case: Path,
    t: float,
    vtk_file: Path,
    names: Sequence[str],
    *,
    speed_max: float,
    out: Path,
    window_size: tuple[int, int] = (1400, 640),
    radius: float = 2e-4,
) -> list[Path]:
    """Render ``fibres_t<t>.png`` and ``alignment_t<t>.png`` for one time; return their paths.

    Parameters
    ----------
    case
        The case folder.
    t
        Time [s] of the fibre file; the flow of the nearest time folder.
    vtk_file
        The fibre ``.vtp``/``.pvtp`` at ``t``.
    names
        Fibre set names in ``setId`` order.
    speed_max
        Upper end of the |U| colour range [m/s] (one range for every time).
    out
        Folder of the pictures.
    window_size
        Size of the rendered scene in pixels (width, height).
    radius
        Tube radius [m] of the close view; 1.75 times it in the view of the whole duct.

    """
    plane, walls, _ = flow_slice(case, t)
    poly = read_fibres(vtk_file)
    set_id, centre, e2e = fibre_geometry(poly)
    upper = np.flatnonzero(centre[:, 2] > 0.0) if poly.n_cells else np.zeros(0, np.int64)
    speed_bar = ("|U| on the mid-plane z = 0 [m/s]", "viridis", (0.0, speed_max))
    written = []
    for kind in ("fibres", "alignment"):
        r_tube = radius if kind == "alignment" else 1.75 * radius
        plotter = _plotter(window_size)
        if kind == "fibres":
            plotter.add_mesh(
                plane,
                scalars="speed",
                cmap="viridis",
                clim=(0.0, speed_max),
                lighting=False,
                show_scalar_bar=False,
            )
        else:  # one colour bar, the alignment's: the mid-plane in grey
            plotter.add_mesh(plane, color="#c8c8c8", lighting=False)
        plotter.add_mesh(walls, color="#595959", line_width=1)
        _rulers(plotter, zoom=kind == "alignment")
        handles: list[tuple[str, str]] = []
        bars = [speed_bar] if kind == "fibres" else []
        if kind == "fibres":
            for k, name in enumerate(names):
                colour = SET_COLOURS[k % len(SET_COLOURS)]
                handles.append((f"{name} ({int(np.sum(set_id == k))} fibres)", colour))
                cells = upper[set_id[upper] == k]
                if not cells.size:
                    continue
                tubes = (
                    poly.extract_cells(cells)
                    .extract_surface(algorithm="dataset_surface")
                    .tube(radius=r_tube, n_sides=8)
                )
                plotter.add_mesh(tubes, color=colour, smooth_shading=True)
        else:
            bars.append(("fibre alignment |cos(end-to-end, x)| [-]", "autumn", (0.0, 1.0)))
            if upper.size:
                sub = poly.extract_cells(upper).extract_surface(algorithm="dataset_surface")
                sub.cell_data["alignment"] = alignment(e2e[upper])
                tubes = sub.tube(radius=r_tube, n_sides=8)
                plotter.add_mesh(
                    tubes,
                    scalars="alignment",
                    cmap="autumn",
                    clim=(0.0, 1.0),
                    smooth_shading=True,
                    show_scalar_bar=False,
                )
        _camera(plotter, zoom=kind == "alignment")
        from foamfiber._pictures import crop_white

        img = crop_white(np.asarray(plotter.screenshot(return_img=True)), pad=12)
        plotter.close()
        where = "the contraction" if kind == "alignment" else "the duct"
        thicker = 2 * r_tube / float(np.mean(poly.point_data["d"])) if poly.n_cells else 0.0
        title = (
            f"t = {t:g} s: {poly.n_cells} fibres in the duct; {where}, "
            f"fibres of the upper half (z > 0) drawn {thicker:.0f}x thicker"
        )
        path = out / f"{kind}_t{t:g}.png"
        _compose(img, path, title=title, bars=bars, handles=handles)
        written.append(path)
    return written


#: Sections of the duct along x [m], for the table
SECTIONS = (
    ("inlet", 0.0, 0.1),
    ("contraction", 0.1, 0.2),
    ("x 0.15-0.2", 0.15, 0.2),
    ("outlet", 0.2, 0.3),
)


def fibre_measures(
    vtk_file: Path,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Per fibre of one time: set index, centre ``(F, 3)`` [m], alignment and extension [-].

    Alignment ``|cos(end-to-end, x)|``; extension the end-to-end length over
    the contour length (1: straight).
    """
    poly = read_fibres(vtk_file)
    set_id, centre, e2e = fibre_geometry(poly)
    contour = _contour_lengths(poly)
    extension = np.linalg.norm(e2e, axis=1) / np.where(contour > 0, contour, 1.0)
    return set_id, centre, alignment(e2e), extension


def fibre_table(t: float, vtk_file: Path, names: Sequence[str]) -> str:
    """Return the table of ``--table``: per set and section of the duct, the fibres' means.

    Columns: the number of fibres, the mean alignment and the mean extension
    (end-to-end / contour length) of all of them, of those in the core and of
    those near the wall (:func:`region`).
    """
    set_id, centre, align, ext = fibre_measures(vtk_file)
    where = region(centre)
    lines = [
        f"t = {t:g} s: per set and section (x of the fibre's centre), mean over the fibres "
        "(all / core / wall, see region())",
        f"{'set':<10} {'section':<12} {'n all':>5} {'core':>5} {'wall':>5}  "
        f"{'alignment all / core / wall':>28}  {'end-to-end/contour all / core / wall':>36}",
    ]

    def mean(v: NDArray[np.float64]) -> str:
        return f"{float(np.mean(v)):.2f}" if v.size else "  - "

    for k, name in enumerate(names):
        for label, x0, x1 in SECTIONS:
            sel = (set_id == k) & (centre[:, 0] >= x0) & (centre[:, 0] < x1)
            parts = {r: sel & (where == r) for r in ("core", "wall")}
            al = " / ".join(mean(align[m]) for m in (sel, parts["core"], parts["wall"]))
            ex = " / ".join(mean(ext[m]) for m in (sel, parts["core"], parts["wall"]))
            lines.append(
                f"{name:<10} {label:<12} {int(sel.sum()):>5} {int(parts['core'].sum()):>5} "
                f"{int(parts['wall'].sum()):>5}  {al:>28}  {ex:>36}"
            )
    # the fibres creeping along the contraction wall after an impact
    poly = read_fibres(vtk_file)
    u = np.asarray(poly.point_data["U"], dtype=float) if poly.n_cells else np.zeros((0, 3))
    speed = np.array(
        [
            np.linalg.norm(u[np.asarray(poly.get_cell(c).point_ids)].mean(axis=0))
            for c in range(poly.n_cells)
        ]
    )
    gap = half_width(centre[:, 0]) - np.max(np.abs(centre[:, 1:]), axis=1)
    slow = speed < 0.5
    at_wall = (
        slow & (centre[:, 0] >= CONTRACTION[0]) & (centre[:, 0] < CONTRACTION[1]) & (gap < 1e-3)
    )
    lines.append(
        f"slower than 0.5 m/s (mean over the fibre's points): {int(slow.sum())} of "
        f"{poly.n_cells} fibres, {int(at_wall.sum())} of them within 1 mm of the contraction wall"
    )
    return "\n".join(lines)


def plot_alignment(
    t: float, vtk_file: Path, names: Sequence[str], out: Path, bins: int = 15
) -> Path:
    """Plot, per set in ``bins`` bins of x at time ``t`` [s], the fibres' alignment and extension.

    Top: the mean |cos(end-to-end, x)| [-]; bottom: the mean end-to-end length
    over the contour length (the sum of the segment lengths) [-], 1 for a
    straight fibre. Solid: every fibre; dashed: the fibres of the core
    (:func:`region`). Returns the path of ``alignment.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    set_id, centre, align, extension = fibre_measures(vtk_file)
    core = region(centre) == "core"
    edges = np.linspace(0.0, 0.3, bins + 1)
    mid = 0.5 * (edges[:-1] + edges[1:])
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 7.5), dpi=100, sharex=True, layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for axis in (ax, bx):
        axis.axvspan(*CONTRACTION, color="0.9", label="contraction")
    for k, name in enumerate(names):
        for subset, style, what in (
            (set_id == k, "o-", "all"),
            ((set_id == k) & core, "s--", "core"),
        ):
            which = np.digitize(centre[subset, 0], edges) - 1
            for axis, values in ((ax, align[subset]), (bx, extension[subset])):
                mean = [
                    float(np.mean(values[which == b])) if np.any(which == b) else np.nan
                    for b in range(bins)
                ]
                axis.plot(
                    mid,
                    mean,
                    style,
                    color=colours[k % len(colours)],
                    ms=5 if what == "all" else 4,
                    label=f"{name}, {what} ({int(subset.sum())})",
                )
    ax.axhline(0.5, color="0.5", ls=":", lw=1, label="random in 3D (mean 0.5)")
    ax.set_ylim(0.0, 1.0)
    ax.set_ylabel("mean |cos(end-to-end, x)| [-]")
    ax.set_title(
        f"fibres against x (centre of the fibre), t = {t:g} s\n"
        "solid: all fibres; dashed: the core, max(|y|, |z|) < h(x)/2"
    )
    ax.legend(fontsize="small", ncol=2, loc="lower right")
    bx.set_ylim(0.0, 1.05)
    bx.set_xlim(0.0, 0.3)
    bx.set_xlabel("x [m]")
    bx.set_ylabel("mean end-to-end / contour length [-]")
    for axis in (ax, bx):
        axis.grid(True, alpha=0.3)
    path = out / "alignment.png"
    fig.savefig(path)
    plt.close(fig)
    return path


def _contour_lengths(poly: Any) -> NDArray[np.float64]:
    """Return each fibre's contour length [m], the sum of its segment lengths, ``(F,)``.

    The polyline of a fibre runs through both end points of every segment, in
    order: segment j is the pair of points 2 j, 2 j + 1.
    """
    pts = np.asarray(poly.points, dtype=float)
    out = np.zeros(poly.n_cells)
    for c in range(poly.n_cells):
        p = pts[np.asarray(poly.get_cell(c).point_ids)]
        out[c] = float(np.sum(np.linalg.norm(p[1::2] - p[0::2], axis=1)))
    return out


_SET_COUNTS = re.compile(
    r"(\w+) \(fibres (\d+), injected \d+ now, (\d+) in all, escaped (\d+), removed (\d+)\)"
)


def read_counts(log: Path) -> tuple[NDArray[np.float64], dict[str, NDArray[np.int64]]]:
    """Read the per-set counts of the ``fiberCloud: per set:`` lines of a solver log.

    Returns
    -------
    times : ndarray, shape (T,)
        Flow time [s] of each line.
    counts : dict of ndarray, shape (T, 4)
        Per set: fibres in the domain, injected in all, escaped, removed.

    """
    t_now = 0.0
    times: list[float] = []
    rows: dict[str, list[list[int]]] = {}
    for line in log.read_text(errors="replace").splitlines():
        if line.startswith("Time = "):
            t_now = float(line.split()[2])
        elif line.startswith("fiberCloud: per set:"):
            times.append(t_now)
            for m in _SET_COUNTS.finditer(line):
                rows.setdefault(m.group(1), []).append([int(g) for g in m.groups()[1:]])
    return np.array(times), {k: np.array(v, dtype=np.int64) for k, v in rows.items()}


def plot_counts(log: Path, out: Path) -> Path | None:
    """Plot per set the fibres in the duct, injected and escaped against time; None without."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not log.is_file():
        return None
    times, counts = read_counts(log)
    if not counts:
        return None
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100, layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (name, c) in enumerate(counts.items()):
        col = colours[k % len(colours)]
        t = times[: len(c)]
        ax.plot(t, c[:, 1], ":", color=col, label=f"{name}: injected")
        ax.plot(t, c[:, 0], "-", color=col, label=f"{name}: in the duct")
        ax.plot(t, c[:, 2], "--", color=col, label=f"{name}: escaped (outlet)")
        if np.any(c[:, 3]):
            ax.plot(t, c[:, 3], "-.", color=col, label=f"{name}: removed")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("fibres")
    ax.set_title(f"fibre count per set ({log.name})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    path = out / "fibres.png"
    fig.savefig(path)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Write every picture of the case; print their paths."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("case", nargs="?", default=str(Path(__file__).resolve().parent))
    parser.add_argument(
        "--times", nargs="*", type=float, help="times [s] (default: all with fibres)"
    )
    parser.add_argument("--log", default=None, help="solver log (default: CASE/log.<application>)")
    parser.add_argument(
        "--table",
        action="store_true",
        help="print the fibres' mean alignment and extension per set and section at the "
        "last time (the README's numbers) and stop",
    )
    args = parser.parse_args(argv)
    case = Path(args.case).resolve()
    out = case / "images"
    out.mkdir(exist_ok=True)
    names = set_names(case)
    series = fibre_series(case)
    if args.times:
        series = [min(series, key=lambda s: abs(s[0] - t)) for t in args.times]
    if args.table:
        print(fibre_table(*series[-1], names))
        return 0
    speed_max = max(flow_slice(case, t)[2] for t, _ in series[-1:])
    for t, f in series:
        if read_fibres(f).n_cells == 0 and not args.times:
            continue  # before the injection starts: nothing to see
        for p in render_time(case, t, f, names, speed_max=speed_max, out=out):
            print(p)
    print(plot_alignment(*series[-1], names, out))
    log = Path(args.log) if args.log else None
    if log is None:
        logs = sorted(case.glob("log.*Foam"))
        log = logs[0] if logs else case / "log.pimpleFoam"
    counts = plot_counts(log, out)
    if counts is not None:
        print(counts)
    return 0


if __name__ == "__main__":
    sys.exit(main())
