"""Pictures of a case without a display (pyvista, off screen).

The flow field of an OpenFOAM case is read with VTK's OpenFOAM reader and
rendered off screen through EGL (Mesa's llvmpipe), so no X server or xvfb is
needed.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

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


def render_flow(
    case: Path,
    *,
    times: Sequence[float] | None = None,
    field: str = "U",
    out_dir: Path | None = None,
    window_size: tuple[int, int] = (1024, 1024),
) -> list[Path]:
    """Render the magnitude of a flow field at written times, one PNG each.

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
    available = [t for t in written_times(case) if t > 0]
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
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
        plotter.add_mesh(
            mesh,
            scalars=field,
            cmap="viridis",
            scalar_bar_args={"title": f"|{field}|", "vertical": True},
        )
        plotter.add_text(f"t = {t:g} s", position="upper_left", font_size=14)
        plotter.view_xy()
        plotter.camera.zoom(1.15)
        path = out / f"{field}_t{t:g}.png"
        plotter.screenshot(str(path))
        plotter.close()
        written.append(path)
    return written
