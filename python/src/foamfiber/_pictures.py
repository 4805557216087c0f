"""Pictures of a case without a display (pyvista, off screen).

The flow field of an OpenFOAM case is read with VTK's OpenFOAM reader, the
fibres from the cloud's VTK polydata (``VTK/<cloud>/<cloud>_<time>.vtp``), and
both are rendered off screen through EGL (Mesa's llvmpipe), so no X server or
xvfb is needed.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

# Must be set before vtk is imported: skip the X display probe, render via EGL.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["render_flow", "written_times"]


def written_times(case: Path) -> list[float]:
    """Return the written times of a case, sorted.

    Parameters
    ----------
    case
        Case folder.

    Returns
    -------
    list of float
        Times [s] of the time folders (``0`` included), ascending.

    """
    times = []
    for p in Path(case).iterdir():
        if not p.is_dir():
            continue
        try:
            times.append(float(p.name))
        except ValueError:
            continue
    return sorted(times)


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
    fibres as tubes coloured by ``fiber_field``, seen along -z.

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
    available = [t for t in written_times(case) if t > 0 or times is not None]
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
