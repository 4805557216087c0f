"""Pictures of a case without a display.

:func:`render_flow` (pyvista off screen through EGL: the flow on the plane of
the fibres, the fibres as tubes) and :func:`plot_time_series` (matplotlib, Agg).
The fibres at the start come from ``checkFiberCloud -writeInitialState``'s state.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from foamfiber._case import _is_time_name

if TYPE_CHECKING:
    import pyvista as pv

    from foamfiber._results import FiberSetState

# Must be set before vtk is imported: skip the X display probe, render via EGL.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["FIBER_FIELDS", "PLOT_QUANTITIES", "plot_time_series", "render_flow"]

#: Colours of the fibre sets in the order of ``fiberSets``, away from viridis' flow colours
#: and apart (red, white, magenta, black, orange, light blue, brown, grey)
SET_COLOURS = ("#e41a1c", "#ffffff", "#ff33cc", "#000000", "#ff7f00", "#a6cee3", "#8c510a", "#999")

#: Per-segment fibre fields :func:`render_flow` can colour the fibres by
#: (its magnitude for a vector), with the colour bar's label
FIBER_FIELDS: dict[str, str] = {
    "U": "|U| of the fibres [m/s]",
    "omega": "|omega| of the fibres [1/s]",
    "Re": "segment Reynolds number Re [-]",
    "jointForce": "|joint force| [N]",
}


def _time_folders(case: Path) -> list[float]:
    """Return the times [s] of every time folder of a case (``0`` included), ascending."""
    return sorted(
        float(p.name) for p in Path(case).iterdir() if p.is_dir() and _is_time_name(p.name)
    )


def _nearest(times: Sequence[float], t: float) -> float:
    return min(times, key=lambda x: abs(x - t))


def _same_time(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


def fiber_state_at(
    case: Path, t: float, cloud: str = "fiberCloud"
) -> dict[str, FiberSetState] | None:
    """Return the fibre sets written at time ``t`` [s] (or the initial state's), else None."""
    from foamfiber._results import initial_state_root, read_state, written_times

    for root in (case, initial_state_root(case, cloud)):
        if not root.is_dir():
            continue
        for name in written_times(root, cloud):
            if _same_time(float(name), t):
                return read_state(case, name, cloud, root=root)
    return None


def _fiber_tubes(
    state: Mapping[str, FiberSetState], radius: float, lift: float
) -> list[tuple[str, pv.PolyData]]:
    """Per set (with fibres) a tube around the polyline of each fibre through its joints."""
    import pyvista as pv

    out = []
    for name, s in state.items():
        if not s.n_fibers:
            continue
        j = s.joints()  # (F, N + 1, 3)
        n_f, n_p = j.shape[0], j.shape[1]
        pts = j.reshape(-1, 3) + np.array([0.0, 0.0, lift])
        ids = np.arange(n_f * n_p).reshape(n_f, n_p)
        lines = np.concatenate([np.full((n_f, 1), n_p), ids], axis=1).ravel()
        poly = pv.PolyData(pts, lines=lines)
        # per-point values of the segment fields: the mean of the adjacent segments
        for field in FIBER_FIELDS:
            mag = _segment_values(s, field)  # (F, N)
            per_point = np.concatenate(
                [mag[:, :1], 0.5 * (mag[:, :-1] + mag[:, 1:]), mag[:, -1:]], axis=1
            )
            poly.point_data[field] = per_point.ravel()
        out.append((name, poly.tube(radius=radius, n_sides=12)))
    return out


_FIBER_ATTRIBUTES = dict(U="velocity", omega="omega", jointForce="joint_force", Re="reynolds")


def _segment_values(s: FiberSetState, field: str) -> NDArray[np.float64]:
    """Return a field of :data:`FIBER_FIELDS` per segment (a vector's magnitude), ``(F, N)``."""
    v = np.asarray(getattr(s, _FIBER_ATTRIBUTES[field]), dtype=float)
    return np.linalg.norm(v, axis=-1) if v.ndim == 3 else v


def _flow_kind(case: Path) -> str | None:
    """``flow.type`` of the case's fibre dictionary, None without one."""
    from foamfiber._case import CLOUD_PROPERTIES, read_dictionary

    path = case / CLOUD_PROPERTIES
    if not path.is_file():
        return None
    flow = read_dictionary(path).get("flow")
    return str(flow.get("type")) if isinstance(flow, Mapping) else None


def render_flow(
    case: Path | str,
    *,
    times: Sequence[float] | None = None,
    field: str = "U",
    out_dir: Path | str | None = None,
    window_size: tuple[int, int] = (1024, 1024),
    cloud: str = "fiberCloud",
    fiber_field: str = "setId",
    fiber_radius: float | None = None,
) -> list[Path]:
    """Render the flow and the fibres at written times, one PNG each.

    The magnitude of ``field`` on the z-plane through the fibres, one colour
    range over the pictures (for an imposed linear flow and ``U``: the imposed
    ``|U0 + G x|``), the fibres as tubes coloured by set (a legend) or by a
    segment field (a second colour bar), axes in metres, the time as title.

    Parameters
    ----------
    case
        OpenFOAM case folder with a mesh and written time folders.
    times
        Times [s], each matched to the nearest time folder or initial state;
        every time with a fibre state when None.
    field
        Cell field to colour the flow by (a vector's magnitude).
    out_dir
        Folder for the pictures; ``case/images`` when None.
    window_size
        Picture size in pixels (width, height).
    cloud
        Name of the fibre cloud.
    fiber_field
        ``setId`` (a colour per set, with a legend) or one of
        :data:`FIBER_FIELDS`.
    fiber_radius
        Tube radius [m]; 0.4 % of the domain size when None.

    Returns
    -------
    list of Path
        The PNG files written, named ``<field>_t<time>.png``.

    Raises
    ------
    FileNotFoundError, KeyError, ValueError
        No mesh or time to render; ``field`` not written; unknown ``fiber_field``.

    """
    import pyvista as pv

    from foamfiber._results import initial_state_root, written_times

    if fiber_field != "setId" and fiber_field not in FIBER_FIELDS:
        allowed = ", ".join(FIBER_FIELDS)
        raise ValueError(f"fiber_field = {fiber_field!r}; allowed: setId, {allowed}")
    pv.OFF_SCREEN = True
    case = Path(case).resolve()
    if not (case / "constant" / "polyMesh" / "boundary").is_file():
        raise FileNotFoundError(f"{case}: no mesh (constant/polyMesh); run blockMesh first")
    folders = _time_folders(case)
    init = initial_state_root(case, cloud)
    init_times = [float(n) for n in written_times(init, cloud)] if init.is_dir() else []
    if times is None:
        wanted = sorted({*init_times, *(float(n) for n in written_times(case, cloud))})
    else:
        avail = sorted({*folders, *init_times})
        if not avail:
            raise FileNotFoundError(f"{case}: no time folder; run the solver first")
        wanted = [_nearest(avail, t) for t in times]
    if not wanted:
        raise FileNotFoundError(f"{case}: no written fibre state; run the solver first")
    imposed = None
    if field == "U" and _flow_kind(case) == "linear":
        from foamfiber._imposed import linear_flow_of

        imposed = linear_flow_of(case)

    foam = case / "case.foam"
    foam.touch(exist_ok=True)
    reader = pv.POpenFOAMReader(str(foam))
    reader.reader.Use64BitFloatsOn()  # fields in double precision (points stay float32)
    reader.enable_all_cell_arrays()
    out = Path(out_dir) if out_dir is not None else case / "images"
    out.mkdir(parents=True, exist_ok=True)

    # the flow on the plane at every time first: one colour range for all pictures
    scenes = []
    for t in wanted:
        # the mesh (and field) of the nearest time folder; the start's for the initial state
        reader.set_active_time_value(_nearest(folders, t) if folders else t)
        mesh = reader.read()["internalMesh"]
        if not isinstance(mesh, pv.UnstructuredGrid):
            raise FileNotFoundError(f"{case}: no internal mesh read at t = {t:g} s")
        state = fiber_state_at(case, t, cloud)
        plane, label = _flow_plane(mesh, state, t=t, field=field, imposed=imposed, where=case)
        scenes.append((t, mesh.bounds, plane, label, state))
    lo = min(float(np.min(sc[2]["flow"])) for sc in scenes)
    hi = max(float(np.max(sc[2]["flow"])) for sc in scenes)
    if not hi > lo:  # a uniform field: a range above it, not a degenerate bar
        hi = lo + (0.1 * abs(lo) if lo != 0 else 1.0)
    # one colour range of the fibres too, when coloured by a field
    fiber_clim = None
    if fiber_field != "setId":
        states = [s for sc in scenes for s in (sc[4] or {}).values() if s.n_fibers]
        vals = [_segment_values(s, fiber_field) for s in states]
        if vals:
            flo = min(float(v.min()) for v in vals)
            fhi = max(float(v.max()) for v in vals)
            fiber_clim = (flo, fhi if fhi > flo else flo + (0.1 * abs(flo) if flo else 1.0))
    written: list[Path] = []
    for t, bounds, plane, label, state in scenes:
        path = out / f"{field}_t{t:g}.png"
        _render_one(
            bounds,
            plane,
            state,
            t=t,
            label=label,
            clim=(lo, hi),
            path=path,
            window_size=window_size,
            fiber_field=fiber_field,
            fiber_radius=fiber_radius,
            fiber_clim=fiber_clim,
        )
        written.append(path)
    return written


def _flow_plane(
    mesh: pv.UnstructuredGrid,
    state: Mapping[str, FiberSetState] | None,
    *,
    t: float,
    field: str,
    imposed: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    where: Path,
) -> tuple[pv.PolyData, str]:
    """Return the z-plane through the fibres with the array ``flow``, and its colour-bar label."""
    x0, x1, y0, y1, z0, z1 = mesh.bounds
    if state:
        zs = np.concatenate([s.centre[..., 2].ravel() for s in state.values()])
        zc = float(np.clip(np.median(zs), z0, z1)) if zs.size else 0.5 * (z0 + z1)
    else:
        zc = 0.5 * (z0 + z1)
    plane = mesh.slice(normal="z", origin=(0.5 * (x0 + x1), 0.5 * (y0 + y1), zc))
    if imposed is not None:
        # the imposed flow is known everywhere: its value at the points, interpolated
        u0, g = imposed
        xp = np.asarray(plane.points)
        plane.point_data["flow"] = np.linalg.norm(u0[None, :] + xp @ g.T, axis=1)
        return plane, r"$|\mathbf{u}| = |\mathbf{U}_0 + \mathbf{G}\,\mathbf{x}|$ [m/s]"
    if field not in plane.cell_data:
        raise KeyError(f"{where}: field '{field}' not found at t = {t:g} s")
    raw = np.asarray(plane.cell_data[field], dtype=float)
    plane.cell_data["flow"] = np.linalg.norm(raw, axis=1) if raw.ndim == 2 else raw
    name = rf"$|\mathrm{{{field}}}|$" if raw.ndim == 2 else field
    return plane, f"{name} [m/s]" if field == "U" else name


def _render_one(
    bounds: Sequence[float],
    plane: pv.PolyData,
    state: Mapping[str, FiberSetState] | None,
    *,
    t: float,
    label: str,
    clim: tuple[float, float],
    path: Path,
    window_size: tuple[int, int],
    fiber_field: str,
    fiber_radius: float | None,
    fiber_clim: tuple[float, float] | None = None,
) -> None:
    """Render the scene with pyvista (the domain exactly) and compose the figure in matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyvista as pv
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    x0, x1, y0, y1, z0, z1 = bounds
    size = max(x1 - x0, y1 - y0, z1 - z0)
    zc = float(np.mean(np.asarray(plane.points)[:, 2])) if plane.n_points else 0.5 * (z0 + z1)
    lo, hi = clim
    # the scene: exactly the domain's xy extent in the window
    dx, dy = x1 - x0, y1 - y0
    w, h = window_size
    # the window has the domain's aspect ratio exactly (the camera shows dy in
    # the height): a long domain gets a lower window, not a clipped one
    aspect = dx / dy
    res_hf = min(2000.0, max(400.0, 1.5 * h))
    res_hf *= min(1.0, 2400.0 / (res_hf * aspect))
    res_hf *= max(1.0, 200.0 / (res_hf * aspect))
    res_h = max(1, round(res_hf))
    res_w = max(1, round(res_hf * aspect))
    # Any: pyvista's decorated plotter methods do not type-check
    plotter: Any = pv.Plotter(off_screen=True, window_size=[res_w, res_h])
    plotter.set_background("white")
    plotter.add_mesh(
        plane, scalars="flow", cmap="viridis", clim=(lo, hi), lighting=False, show_scalar_bar=False
    )
    radius = fiber_radius if fiber_radius is not None else 4e-3 * size
    handles: list[Line2D] = []
    fiber_range: tuple[float, float] | None = None
    if state:
        tubes = _fiber_tubes(state, radius, lift=1e-3 * size)
        if fiber_field == "setId":
            for name, tube in tubes:
                colour = SET_COLOURS[list(state).index(name) % len(SET_COLOURS)]
                plotter.add_mesh(tube, color=colour, smooth_shading=True)
                n = state[name].n_fibers
                handles.append(Line2D([], [], color=colour, lw=4, label=f"{name} ({n} fibres)"))
        elif tubes and fiber_clim is not None:
            fiber_range = fiber_clim
            for _, tube in tubes:
                plotter.add_mesh(
                    tube,
                    scalars=fiber_field,
                    cmap="autumn",
                    clim=fiber_range,
                    smooth_shading=True,
                    show_scalar_bar=False,
                )
    plotter.view_xy()
    plotter.enable_parallel_projection()
    cam = plotter.camera
    cam.focal_point = (0.5 * (x0 + x1), 0.5 * (y0 + y1), zc)
    cam.position = (0.5 * (x0 + x1), 0.5 * (y0 + y1), zc + 10 * size)
    cam.up = (0.0, 1.0, 0.0)
    cam.parallel_scale = 0.5 * dy
    cam.clipping_range = (size, 20 * size)
    img = np.asarray(plotter.screenshot(return_img=True))
    plotter.close()

    # the figure: axes in metres, colour bar(s) with units, legend of the sets
    dpi = 100
    fig, ax = plt.subplots(figsize=(w / dpi, h / dpi), dpi=dpi, layout="constrained")
    ax.imshow(img, extent=(x0, x1, y0, y1), origin="upper", interpolation="antialiased")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"t = {t:g} s")
    bar = fig.colorbar(ScalarMappable(Normalize(lo, hi), cmap="viridis"), ax=ax, shrink=0.85)
    bar.set_label(label)
    if fiber_range is not None:
        fbar = fig.colorbar(ScalarMappable(Normalize(*fiber_range), "autumn"), ax=ax, shrink=0.85)
        fbar.set_label(FIBER_FIELDS[fiber_field])
    if handles:
        # as many columns as fit the width: nothing clipped
        for ncol in range(min(4, len(handles)), 0, -1):
            # on grey, white and black set colours both stand out
            leg = fig.legend(
                handles=handles,
                loc="outside lower center",
                ncol=ncol,
                title="fibre sets",
                facecolor="0.6",
                edgecolor="0.4",
                framealpha=1.0,
            )
            fig.canvas.draw()
            if ncol == 1 or leg.get_window_extent().width <= 0.98 * w:
                break
            leg.remove()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


#: Quantities :func:`plot_time_series` can plot
PLOT_QUANTITIES: tuple[str, ...] = (
    "energy",
    "end_to_end",
    "orientation",
    "angle_xy",
    "joint_gap",
    "reynolds",
)

#: Components of the orientation tensor plotted, with their line styles
_TENSOR_LINES = (
    ((0, 0), "-"),
    ((1, 1), "--"),
    ((2, 2), ":"),
    ((0, 1), "-"),
    ((0, 2), "--"),
    ((1, 2), ":"),
)


def _per_time(func: Any, a: NDArray[np.float64]) -> NDArray[np.float64]:
    """``func(a_t)`` over the finite values at each time (axis 0), NaN where there is none.

    The ``numpy.nan*`` reductions warn ``All-NaN slice`` at a time without a
    fibre (before an injection starts, after every fibre has left); this
    reduces the times with values only. ``a`` is ``(T, ...)``; returns ``(T,)``.
    """
    flat = np.asarray(a, dtype=float).reshape(a.shape[0], -1)
    ok = np.isfinite(flat).any(axis=1)
    out = np.full(a.shape[0], np.nan)
    for k in np.flatnonzero(ok):
        row = flat[k]
        out[k] = float(func(row[np.isfinite(row)]))
    return out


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

    Per fibre set (a colour each, a legend), over the fibres present (a time
    without fibres of a set, before its injection starts, is a gap); the
    initial state starts the series when written; up to 40 times are marked.

    ``energy``
        Total kinetic energy (translational + rotational, the set's inertia
        model) and gravitational potential energy of the set [J].
    ``end_to_end``
        Mean end-to-end length [mm], with the band from the shortest to the
        longest fibre.
    ``orientation``
        The orientation tensor ``A = <p p>`` of the set
        (:meth:`FiberSetSeries.orientation_tensor`, ``p`` the unit end-to-end
        vector) [-]: its diagonal ``A_xx``, ``A_yy``, ``A_zz`` (top; 1 for
        every fibre along that axis, 1/3 for an isotropic 3D set) and its
        off-diagonal ``A_xy``, ``A_xz``, ``A_yz`` (bottom). It means the same
        in 2D and 3D and does not depend on which end a fibre starts at.
    ``angle_xy``
        Angle of the end-to-end vector in the xy plane [deg], unwrapped in
        time: each fibre a thin line, the set mean a thick one. For fibres
        that stay in the xy plane (rotations about z: the Jeffery orbits of
        the imposed shear tutorials); meaningless out of it.
    ``joint_gap``
        Largest joint gap over the segment length [-] (log scale).
    ``reynolds``
        Largest segment Reynolds number [-].

    Parameters
    ----------
    case
        Case folder (with a written fibre state unless ``results`` is given).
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
    ValueError, FileNotFoundError
        If a quantity is unknown, or nothing is written (without ``results``).

    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from foamfiber._results import Results, _read_results, read_field

    unknown = [q for q in quantities if q not in PLOT_QUANTITIES]
    if unknown:
        allowed = ", ".join(PLOT_QUANTITIES)
        raise ValueError(f"unknown quantity {', '.join(unknown)}; allowed: {allowed}")
    res = (
        results
        if isinstance(results, Results)
        else _read_results(case, cloud=cloud, times=None, initial=True, reader=read_field)
    )
    out = Path(out_dir) if out_dir is not None else Path(case) / "images"
    out.mkdir(parents=True, exist_ok=True)
    dpi = 100
    figsize = (size[0] / dpi, size[1] / dpi)
    written: list[Path] = []
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # markers on sparse series: every written time is a point of the curve
    mk = "o" if res.times.size <= 40 else None
    for q in quantities:
        if q == "orientation":
            fig, (ax, bx) = plt.subplots(
                2, 1, figsize=figsize, dpi=dpi, sharex=True, layout="constrained"
            )
        else:
            fig, ax = plt.subplots(figsize=figsize, dpi=dpi, layout="constrained")
            bx = None
        for k, s in enumerate(res):
            c = colours[k % len(colours)]
            t = s.times
            if not s.n_fibers:
                continue
            with np.errstate(all="ignore"):
                if q == "energy":
                    kin = np.nansum(s.kinetic_energy(), axis=1)
                    ax.plot(t, kin, color=c, marker=mk, label=f"{s.name}: kinetic")
                    pot = np.nansum(s.potential_energy(), axis=1)
                    if np.any(pot != 0):
                        ax.plot(t, pot, "--", color=c, marker=mk, label=f"{s.name}: potential")
                    ax.set_ylabel("energy of the set [J]")
                elif q == "end_to_end":
                    e = 1e3 * s.end_to_end()
                    band = _per_time(np.min, e), _per_time(np.max, e)
                    ax.fill_between(t, *band, color=c, alpha=0.2, linewidth=0)
                    ax.plot(t, _per_time(np.mean, e), color=c, marker=mk, label=s.name)
                    ax.set_ylabel("end-to-end length [mm]")
                elif q == "orientation":
                    a = s.orientation_tensor()
                    for (i, j), ls in _TENSOR_LINES:
                        axis = ax if i == j else bx
                        axis.plot(t, a[:, i, j], ls, color=c, marker=mk if ls == "-" else None)
                    ax.plot([], [], color=c, lw=4, label=s.name)
                elif q == "angle_xy":
                    a = np.degrees(_unwrap_nan(s.orientation_angle()))
                    ax.plot(t, a, color=c, linewidth=0.5, alpha=0.5)
                    ax.plot(t, _per_time(np.mean, a), color=c, linewidth=2, marker=mk, label=s.name)
                    ax.set_ylabel("angle of the end-to-end vector in the xy plane [deg]")
                elif q == "joint_gap":
                    if s.n_segments > 1:
                        lm = 0.5 * (s.length[:-1] + s.length[1:])
                        gap = _per_time(np.max, s.joint_gaps() / lm)
                        ax.semilogy(t, np.maximum(gap, 1e-18), color=c, marker=mk, label=s.name)
                    ax.set_ylabel("largest joint gap / l [-]")
                else:
                    ax.plot(t, _per_time(np.max, s.reynolds), color=c, marker=mk, label=s.name)
                    ax.set_ylabel("largest segment Reynolds number [-]")
        axes = [ax] if bx is None else [ax, bx]
        axes[-1].set_xlabel("time [s]")
        ax.set_title(f"{Path(res.case).name}: {q.replace('_', ' ')}")
        for axis in axes:
            axis.grid(True, alpha=0.3)
        if bx is not None:
            ax.set_title(
                f"{Path(res.case).name}: orientation tensor <p p> of the end-to-end unit vector p"
            )
            ax.set_ylabel("diagonal [-]")
            bx.set_ylabel("off-diagonal [-]")
            ax.set_ylim(-0.02, 1.02)
            bx.axhline(0.0, color="0.5", lw=0.8)
            ax.axhline(1 / 3, color="0.5", ls=(0, (1, 3)), lw=0.8, label="1/3: isotropic in 3D")
            for axis, names in ((ax, ("xx", "yy", "zz")), (bx, ("xy", "xz", "yz"))):
                styles = [
                    Line2D([], [], color="0.3", ls=ls, label=f"A_{n}")
                    for n, ls in zip(names, ("-", "--", ":"), strict=True)
                ]
                sets = axis.get_legend_handles_labels()[0] if axis is ax else []
                axis.legend(handles=[*sets, *styles], fontsize="small", ncol=2)
        elif ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small", title="fibre set")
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
