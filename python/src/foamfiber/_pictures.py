"""Pictures of a case without a display: pyvista flow fields, matplotlib plots.

:func:`render_flow`: the flow field of an OpenFOAM case is read with VTK's
OpenFOAM reader, the fibres from the cloud's VTK polydata
(``VTK/<cloud>/<cloud>_<time>.vtp``, or from the lagrangian state when the
case writes no VTK), and both are rendered off screen through EGL (Mesa's
llvmpipe), so no X server or xvfb is needed.

:func:`plot_time_series`: matplotlib (Agg) plots of fibre quantities against
time, one PNG per quantity.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from foamfiber._case import _is_time_name

# Must be set before vtk is imported: skip the X display probe, render via EGL.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["PLOT_QUANTITIES", "plot_time_series", "render_flow"]


def _time_folders(case: Path) -> list[float]:
    """Return the times [s] of every time folder of a case (``0`` included), ascending."""
    return sorted(
        float(p.name) for p in Path(case).iterdir() if p.is_dir() and _is_time_name(p.name)
    )


def _nearest(times: Sequence[float], t: float) -> float:
    return min(times, key=lambda x: abs(x - t))


def _fibers_at(case: Path, cloud: str, t: float) -> Path | None:
    folder = case / "VTK" / cloud
    if not folder.is_dir():
        return None
    best: tuple[float, Path] | None = None
    for p in folder.glob(f"{cloud}_*.vtp"):
        try:
            tp = float(p.stem[len(cloud) + 1 :])
        except ValueError:
            continue
        if abs(tp - t) <= 1e-9 * max(1.0, abs(t)) and (best is None or abs(tp - t) < best[0]):
            best = (abs(tp - t), p)
    return None if best is None else best[1]


def _fibers_from_state(case: Path, cloud: str, t: float) -> object | None:
    """Segments of the lagrangian state at time t as pyvista lines, or None."""
    import pyvista as pv

    from foamfiber._results import read_state
    from foamfiber._results import written_times as state_times

    names = [n for n in state_times(case, cloud) if abs(float(n) - t) <= 1e-9 * max(1.0, abs(t))]
    if not names:
        return None
    points, lines, set_id, fiber_id, reynolds = [], [], [], [], []
    base = 0
    for k, s in enumerate(read_state(case, names[0], cloud).values()):
        if not s.n_fibers:
            continue
        j = s.joints()
        n_f, n = s.n_fibers, s.n_segments
        points.append(j.reshape(-1, 3))
        first = base + (n + 1) * np.arange(n_f)[:, None] + np.arange(n)[None, :]
        lines.append(np.stack([np.full(first.shape, 2), first, first + 1], -1).reshape(-1))
        set_id.append(np.full(n_f * n, k))
        fiber_id.append(np.repeat(s.fiber_id, n))
        reynolds.append(s.reynolds.reshape(-1))
        base += n_f * (n + 1)
    if not points:
        return None
    poly = pv.PolyData(np.concatenate(points), lines=np.concatenate(lines))
    poly.cell_data["setId"] = np.concatenate(set_id).astype(np.int32)
    poly.cell_data["fiberId"] = np.concatenate(fiber_id).astype(np.int32)
    poly.cell_data["Re"] = np.concatenate(reynolds)
    return poly


def render_flow(
    case: Path,
    *,
    times: Sequence[float] | None = None,
    field: str = "U",
    out_dir: Path | None = None,
    window_size: tuple[int, int] = (1024, 1024),
    cloud: str = "fiberCloud",
    fiber_field: str = "setId",
    fiber_radius: float | None = None,
) -> list[Path]:
    """Render a flow field and the fibres at written times, one PNG each.

    The flow is shown by the magnitude of ``field`` on the plane through the
    fibres (normal to z; the middle of the mesh when there are none), the
    fibres as tubes coloured by ``fiber_field``, seen along -z. The fibres
    come from the cloud's VTK output, or from the lagrangian state when the
    case writes no VTK (``output { vtk false; }``).

    Parameters
    ----------
    case
        OpenFOAM case folder with a mesh and written time folders.
    times
        Times [s] to render; each is matched to the nearest written time.
        All written times after 0 when None.
    field
        Cell field to colour by; its magnitude for a vector [field units].
    out_dir
        Folder for the pictures; ``case/images`` when None.
    window_size
        Picture size in pixels (width, height).
    cloud
        Name of the fibre cloud.
    fiber_field
        Per-segment field of the fibres to colour them by (``setId``,
        ``Re``, ``U``, ...).
    fiber_radius
        Tube radius [m]; 0.4 % of the domain size when None (real fibres are
        far too thin to see at the scale of the flow).

    Returns
    -------
    list of Path
        The PNG files written, named ``<field>_t<time>.png``.

    Raises
    ------
    FileNotFoundError
        If the case has no mesh or no written time after 0.
    KeyError
        If ``field`` is not written at a requested time.

    """
    import pyvista as pv

    pv.OFF_SCREEN = True
    case = Path(case).resolve()
    if not (case / "constant" / "polyMesh" / "boundary").is_file():
        raise FileNotFoundError(f"{case}: no mesh (constant/polyMesh); run blockMesh first")
    available = [t for t in _time_folders(case) if t > 0 or times is not None]
    if not available:
        raise FileNotFoundError(f"{case}: no written time after 0; run the solver first")
    wanted = available if times is None else [_nearest(available, t) for t in times]

    foam = case / "case.foam"
    foam.touch(exist_ok=True)
    reader = pv.POpenFOAMReader(str(foam))
    reader.enable_all_cell_arrays()
    out = Path(out_dir) if out_dir is not None else case / "images"
    out.mkdir(parents=True, exist_ok=True)

    written: list[Path] = []
    for t in wanted:
        reader.set_active_time_value(t)
        mesh = reader.read()["internalMesh"]
        if field not in mesh.cell_data:
            raise KeyError(f"{case}: field '{field}' not found at t = {t:g} s")
        x0, x1, y0, y1, z0, z1 = mesh.bounds
        size = max(x1 - x0, y1 - y0, z1 - z0)
        fib_path = _fibers_at(case, cloud, t)
        fibers = pv.read(str(fib_path)) if fib_path is not None else None
        if fibers is None:
            fibers = _fibers_from_state(case, cloud, t)
        if fibers is not None and fibers.n_points:
            zc = float(np.clip(np.median(fibers.points[:, 2]), z0, z1))
        else:
            zc = 0.5 * (z0 + z1)
        plane = mesh.slice(normal="z", origin=(0.5 * (x0 + x1), 0.5 * (y0 + y1), zc))
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
        plotter.add_mesh(
            plane,
            scalars=field,
            cmap="viridis",
            scalar_bar_args={"title": f"|{field}| [m/s]", "vertical": True},
        )
        if fibers is not None and fibers.n_cells:
            # Lift the fibres just above the plane, towards the camera
            fibers = fibers.translate((0.0, 0.0, 1e-3 * size), inplace=False)
            radius = fiber_radius if fiber_radius is not None else 4e-3 * size
            plotter.add_mesh(
                fibers.tube(radius=radius, n_sides=12),
                scalars=fiber_field if fiber_field in fibers.cell_data else None,
                cmap="autumn",
                show_scalar_bar=False,
                color=None if fiber_field in fibers.cell_data else "white",
            )
        plotter.add_text(f"t = {t:g} s", position="upper_left", font_size=14)
        plotter.view_xy()
        plotter.camera.zoom(1.15)
        path = out / f"{field}_t{t:g}.png"
        plotter.screenshot(str(path))
        plotter.close()
        written.append(path)
    return written


#: Quantities :func:`plot_time_series` can plot
PLOT_QUANTITIES: tuple[str, ...] = (
    "energy",
    "end_to_end",
    "orientation",
    "joint_gap",
    "reynolds",
)


def plot_time_series(
    case: Path | str,
    *,
    quantities: Sequence[str] = ("energy", "end_to_end", "orientation"),
    out_dir: Path | str | None = None,
    size: tuple[int, int] = (900, 600),
    cloud: str = "fiberCloud",
    results: object | None = None,
) -> list[Path]:
    """Plot fibre quantities against time, one PNG per quantity (matplotlib).

    Per fibre set, over the fibres present at each time:

    ``energy``
        Total kinetic energy (translational + rotational, the set's inertia
        model) and gravitational potential energy of the set [J].
    ``end_to_end``
        Mean end-to-end length [mm], with the band from the shortest to the
        longest fibre.
    ``orientation``
        Angle of the end-to-end vector in the xy plane [deg], unwrapped in
        time: each fibre a thin line, the set mean a thick one.
    ``joint_gap``
        Largest joint gap over the segment length [-] (log scale).
    ``reynolds``
        Largest segment Reynolds number [-].

    Parameters
    ----------
    case
        Case folder with a written fibre state (or a reference output folder).
    quantities
        Any of :data:`PLOT_QUANTITIES`.
    out_dir
        Folder for the pictures; ``case/images`` when None.
    size
        Picture size in pixels (width, height).
    cloud
        Cloud name.
    results
        Already read :class:`foamfiber.Results`; read from the case when None.

    Returns
    -------
    list of Path
        The PNG files written, ``<quantity>.png``.

    Raises
    ------
    ValueError
        If a quantity is unknown.
    FileNotFoundError
        If the case has no written fibre state.

    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from foamfiber._results import Results, read_results

    unknown = [q for q in quantities if q not in PLOT_QUANTITIES]
    if unknown:
        raise ValueError(
            f"unknown quantity {', '.join(unknown)}; allowed: {', '.join(PLOT_QUANTITIES)}"
        )
    res = results if isinstance(results, Results) else read_results(case, cloud=cloud)
    out = Path(out_dir) if out_dir is not None else Path(case) / "images"
    out.mkdir(parents=True, exist_ok=True)
    dpi = 100
    written: list[Path] = []
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for q in quantities:
        fig, ax = plt.subplots(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
        for k, s in enumerate(res):
            c = colours[k % len(colours)]
            t = s.times
            if not s.n_fibers:
                continue
            with np.errstate(all="ignore"):
                if q == "energy":
                    ax.plot(
                        t,
                        np.nansum(s.kinetic_energy(), axis=1),
                        color=c,
                        label=f"{s.name}: kinetic",
                    )
                    pot = np.nansum(s.potential_energy(), axis=1)
                    if np.any(pot != 0):
                        ax.plot(t, pot, "--", color=c, label=f"{s.name}: potential")
                    ax.set_ylabel("energy of the set [J]")
                elif q == "end_to_end":
                    e = 1e3 * s.end_to_end()
                    ax.fill_between(
                        t,
                        np.nanmin(e, axis=1),
                        np.nanmax(e, axis=1),
                        color=c,
                        alpha=0.2,
                        linewidth=0,
                    )
                    ax.plot(t, np.nanmean(e, axis=1), color=c, label=s.name)
                    ax.set_ylabel("end-to-end length [mm]")
                elif q == "orientation":
                    a = s.orientation_angle()
                    a = np.degrees(_unwrap_nan(a))
                    ax.plot(t, a, color=c, linewidth=0.5, alpha=0.5)
                    ax.plot(t, np.nanmean(a, axis=1), color=c, linewidth=2, label=s.name)
                    ax.set_ylabel("orientation in the xy plane [deg]")
                elif q == "joint_gap":
                    if s.n_segments > 1:
                        lm = 0.5 * (s.length[:-1] + s.length[1:])
                        gap = np.nanmax(s.joint_gaps() / lm, axis=(1, 2))
                        ax.semilogy(t, np.maximum(gap, 1e-18), color=c, label=s.name)
                    ax.set_ylabel("largest joint gap / l [-]")
                else:
                    ax.plot(t, np.nanmax(s.reynolds, axis=(1, 2)), color=c, label=s.name)
                    ax.set_ylabel("largest segment Reynolds number [-]")
        ax.set_xlabel("time [s]")
        ax.set_title(f"{Path(res.case).name}: {q.replace('_', ' ')}")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
        fig.tight_layout()
        path = out / f"{q}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        written.append(path)
    return written


def _unwrap_nan(a: np.ndarray) -> np.ndarray:
    """numpy.unwrap along time (axis 0), per fibre, ignoring NaN gaps."""
    out = np.array(a, dtype=float)
    for f in range(out.shape[1]):
        col = out[:, f]
        ok = np.isfinite(col)
        if ok.any():
            col[ok] = np.unwrap(col[ok])
    return out
