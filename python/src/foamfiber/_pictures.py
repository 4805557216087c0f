"""Pictures of a case without a display.

:func:`render_flow` (pyvista off screen through EGL: the flow on the plane of
the fibres, the fibres as tubes; the figure around it is :mod:`foamfiber._figure`)
and :func:`plot_time_series` (matplotlib, Agg; :mod:`foamfiber._plots`, re-exported
here). The fibres at the start come from ``checkFiberCloud -writeInitialState``'s
state.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from foamfiber._case import _is_time_name
from foamfiber._figure import compose as _compose
from foamfiber._figure import crop_white
from foamfiber._figure import figure_size as _figure_size
from foamfiber._plots import PLOT_QUANTITIES, plot_time_series

if TYPE_CHECKING:
    import pyvista as pv

    from foamfiber._results import FiberSetState

# Must be set before vtk is imported: skip the X display probe, render via EGL.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = [
    "CAMERAS",
    "FIBER_FIELDS",
    "PLOT_QUANTITIES",
    "crop_white",
    "fiber_state_at",
    "plot_time_series",
    "render_flow",
]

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
    "contacts": "contacts with other fibres' segments [-]",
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
            if getattr(s, _FIBER_ATTRIBUTES[field]) is None:
                continue  # an optional field not written (contacts)
            mag = _segment_values(s, field)  # (F, N)
            per_point = np.concatenate(
                [mag[:, :1], 0.5 * (mag[:, :-1] + mag[:, 1:]), mag[:, -1:]], axis=1
            )
            poly.point_data[field] = per_point.ravel()
        out.append((name, poly.tube(radius=radius, n_sides=12)))
    return out


_FIBER_ATTRIBUTES = dict(
    U="velocity", omega="omega", jointForce="joint_force", Re="reynolds", contacts="contacts"
)


def _segment_values(s: FiberSetState, field: str) -> NDArray[np.float64]:
    """Return a field of :data:`FIBER_FIELDS` per segment (a vector's magnitude), ``(F, N)``."""
    a = getattr(s, _FIBER_ATTRIBUTES[field])
    if a is None:
        raise ValueError(
            f"fiber_field = {field!r}: not written in this case (contacts: select it in "
            "output { fields (contacts); } with contacts { type frictional; })"
        )
    v = np.asarray(a, dtype=float)
    return np.linalg.norm(v, axis=-1) if v.ndim == 3 else v


def _flow_kind(case: Path) -> str | None:
    """``flow.type`` of the case's fibre dictionary, None without one."""
    from foamfiber._case import CLOUD_PROPERTIES, read_dictionary

    path = case / CLOUD_PROPERTIES
    if not path.is_file():
        return None
    flow = read_dictionary(path).get("flow")
    return str(flow.get("type")) if isinstance(flow, Mapping) else None


#: Cameras of :func:`render_flow`
CAMERAS: tuple[str, ...] = ("normal", "3d")

_AXES = "xyz"


@dataclass(frozen=True)
class _Plane:
    """A slice plane: its normal axis (0 x, 1 y, 2 z) and position [m] (None: the fibres')."""

    axis: int
    at: float | None

    @property
    def tag(self) -> str:
        """Name of the plane in file names: ``z``, ``z0.01``."""
        return _AXES[self.axis] + ("" if self.at is None else f"{self.at:g}")


def _parse_planes(planes: Sequence[str]) -> list[_Plane]:
    """Return the planes ``x``, ``y``, ``z`` or ``x=<position [m]>``; ValueError on a bad one."""
    out: list[_Plane] = []
    if isinstance(planes, str) or not planes:
        raise ValueError(
            f"planes = {planes!r}: a list of one or more of x, y, z or AXIS=POSITION [m], "
            "e.g. ['z'] or ['y=0.01', 'z']"
        )
    for spec in planes:
        name, _, at = str(spec).replace(" ", "").partition("=")
        try:
            if name not in _AXES or len(name) != 1 or (at == "" and "=" in str(spec)):
                raise ValueError
            pos = float(at) if at else None
            if pos is not None and not np.isfinite(pos):
                raise ValueError
        except ValueError:
            raise ValueError(
                f"planes: {spec!r} is not a plane; allowed: x, y, z (through the fibres' median) "
                "or AXIS=POSITION [m], e.g. z=0.005"
            ) from None
        out.append(_Plane(_AXES.index(name), pos))
    return out


def _in_plane_axes(axis: int) -> tuple[int, int]:
    """Return the picture's (horizontal, vertical) axes looking along ``axis``: x y, x z, y z."""
    return {2: (0, 1), 1: (0, 2), 0: (1, 2)}[axis]


def _default_radius(state: Mapping[str, FiberSetState] | None, pixel: float) -> float:
    """Tube radius [m]: the fibres' own d/2, or two pixels ``pixel`` [m] when that is larger.

    A thinner tube is hard to see. The radius stays below an
    eighth of the fibres' length, so that a fibre is drawn as a line (at
    least 4 times as long as the tube is wide), not a blob, in a domain much
    larger than the fibres.
    """
    r = _fibre_radius(state) or 0.0
    lengths = [float(np.sum(s.length)) for s in (state or {}).values() if s.n_fibers]
    cap = min(lengths) / 8.0 if lengths else pixel
    return max(r, min(2.0 * pixel, cap))


def _fibre_radius(state: Mapping[str, FiberSetState] | None) -> float | None:
    """Largest segment radius d/2 of the fibres [m], None without fibres."""
    ds = [float(np.max(s.d)) for s in (state or {}).values() if s.n_fibers and s.d.size]
    return 0.5 * max(ds) if ds else None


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
    tube_scale: float | None = None,
    planes: Sequence[str] = ("z",),
    camera: str = "normal",
) -> list[Path]:
    """Render the flow and the fibres at written times, one PNG each per plane (or view).

    The magnitude of ``field`` on slice planes of the mesh, one colour range
    over the pictures (for an imposed linear flow and ``U``: the imposed
    ``|U0 + G x|``), every fibre as a tube coloured by set (a legend) or by a
    segment field (a second colour bar), the time as title. The picture says
    how much thicker than the fibres the tubes are drawn.

    ``camera="normal"``: per plane an orthographic view along its normal, axes
    in metres; every fibre is drawn, on top of the flow on the plane (the
    fibres on either side, projected along the view). ``camera="3d"``: one
    perspective view of the domain (its outline) with every plane, the
    planes half transparent (fibres behind them dimmed), axes in metres.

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
        Largest picture size in pixels (width, height); the picture is cut
        to the domain's aspect ratio (no white space around a long domain).
    cloud
        Name of the fibre cloud.
    fiber_field
        ``setId`` (a colour per set, with a legend) or one of
        :data:`FIBER_FIELDS`.
    fiber_radius
        Tube radius [m]. None (and no ``tube_scale``): the fibres' radius d/2,
        or 2 pixels of the picture when that is larger (a 20 um fibre over a
        0.3 m domain would be invisible), but at most 1/8 of the fibres'
        length (a line, not a blob).
    tube_scale
        Tube radius as a multiple of the fibres' radius d/2 [-] (1: true to
        scale); not with ``fiber_radius``.
    planes
        Slice planes: ``x``, ``y``, ``z`` (normal to that axis, through the
        median of the fibres' centres, the domain's centre without fibres) or
        ``AXIS=POSITION`` [m], e.g. ``("z", "y=0.01")``.
    camera
        ``normal`` or ``3d`` (:data:`CAMERAS`).

    Returns
    -------
    list of Path
        The PNG files written: ``<field>_t<time>.png`` for the one default
        plane ``z``, ``<field>_<plane>_t<time>.png`` for others
        (``U_y0.01_t0.3.png``), ``<field>_3d_t<time>.png`` for ``camera="3d"``.

    Raises
    ------
    FileNotFoundError, KeyError, ValueError
        No mesh or time to render; ``field`` not written; an unknown
        ``fiber_field``, ``camera`` or plane, or a radius or scale not > 0.

    """
    import pyvista as pv

    from foamfiber._results import initial_state_root, written_times

    if fiber_field != "setId" and fiber_field not in FIBER_FIELDS:
        allowed = ", ".join(FIBER_FIELDS)
        raise ValueError(f"fiber_field = {fiber_field!r}; allowed: setId, {allowed}")
    if camera not in CAMERAS:
        raise ValueError(f"camera = {camera!r}; allowed: {', '.join(CAMERAS)}")
    for name, value in (("fiber_radius", fiber_radius), ("tube_scale", tube_scale)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: must be > 0 (or None: the default)")
    if fiber_radius is not None and tube_scale is not None:
        raise ValueError("fiber_radius and tube_scale: give one of them (or neither)")
    specs = _parse_planes(planes)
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

    # the flow on the planes at every time first: one colour range for all pictures
    scenes = []
    for t in wanted:
        # the mesh (and field) of the nearest time folder; the start's for the initial state
        reader.set_active_time_value(_nearest(folders, t) if folders else t)
        mesh = reader.read()["internalMesh"]
        if not isinstance(mesh, pv.UnstructuredGrid):
            raise FileNotFoundError(f"{case}: no internal mesh read at t = {t:g} s")
        state = fiber_state_at(case, t, cloud)
        cut = []
        for spec in specs:
            plane, label = _flow_plane(
                mesh, state, t=t, field=field, imposed=imposed, where=case, spec=spec
            )
            cut.append((spec, plane))
        scenes.append((t, mesh, cut, label, state))
    flows = [np.asarray(p["flow"]) for sc in scenes for _, p in sc[2] if p.n_points]
    if not flows:
        raise ValueError(f"{case}: the planes {', '.join(planes)} do not cut the mesh")
    lo = min(float(np.min(f)) for f in flows)
    hi = max(float(np.max(f)) for f in flows)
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
    tubes = _Tubes(radius=fiber_radius, scale=tube_scale)
    written: list[Path] = []
    for t, mesh, cut, label, state in scenes:
        common: dict[str, Any] = dict(
            t=t,
            label=label,
            clim=(lo, hi),
            window_size=window_size,
            fiber_field=fiber_field,
            tubes=tubes,
            fiber_clim=fiber_clim,
        )
        if camera == "3d":
            path = out / f"{field}_3d_t{t:g}.png"
            _render_3d(mesh, cut, state, path=path, **common)
            written.append(path)
            continue
        for spec, plane in cut:
            default = len(specs) == 1 and spec == _Plane(2, None)
            path = out / (f"{field}_t{t:g}.png" if default else f"{field}_{spec.tag}_t{t:g}.png")
            _render_one(mesh.bounds, plane, state, spec=spec, path=path, **common)
            written.append(path)
    return written


@dataclass(frozen=True)
class _Tubes:
    """The tube radius asked for: in metres, as a multiple of d/2, or neither (the default)."""

    radius: float | None = None
    scale: float | None = None

    def of(self, state: Mapping[str, FiberSetState] | None, pixel: float) -> float:
        """Tube radius [m] for the fibres of ``state`` in a picture of ``pixel`` [m] pixels."""
        if self.radius is not None:
            return self.radius
        r = _fibre_radius(state)
        if self.scale is not None:
            return self.scale * (r if r is not None else pixel)
        return _default_radius(state, pixel)


def _thickness_note(state: Mapping[str, FiberSetState] | None, radius: float) -> str:
    """``tubes drawn 7.5x thicker than the fibres (d = 20 um)`` when they are; else ``""``."""
    r = _fibre_radius(state)
    if r is None or radius <= 1.01 * r:
        return "fibres to scale" if r is not None else ""
    return f"tubes drawn {radius / r:.3g}x thicker than the fibres (d = {2e6 * r:.3g} um)"


def _flow_plane(
    mesh: pv.UnstructuredGrid,
    state: Mapping[str, FiberSetState] | None,
    *,
    t: float,
    field: str,
    imposed: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    where: Path,
    spec: _Plane = _Plane(2, None),
) -> tuple[pv.PolyData, str]:
    """Return the slice ``spec`` with the array ``flow``, and its colour-bar label.

    Without a position the plane passes through the median of the fibres'
    centres along its normal (the domain's centre without fibres).
    """
    b = mesh.bounds
    k = spec.axis
    lo, hi = b[2 * k], b[2 * k + 1]
    pos = spec.at
    if pos is None:
        cs = [s.centre[..., k].ravel() for s in (state or {}).values()]
        vals = np.concatenate(cs) if cs else np.zeros(0)
        pos = float(np.clip(np.median(vals), lo, hi)) if vals.size else 0.5 * (lo + hi)
        # rounded to a 20th of the domain's depth at most: a readable position
        q = 10.0 ** np.floor(np.log10(max(hi - lo, 1e-300) / 20.0))
        pos = float(np.clip(np.round(pos / q) * q, lo, hi)) + 0.0
    origin = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
    origin[k] = pos
    normal: Any = _AXES[k]  # "x", "y" or "z"
    plane = mesh.slice(normal=normal, origin=tuple(origin))
    plane.field_data["position"] = np.array([pos])
    if not plane.n_points:
        plane.point_data["flow"] = np.zeros(0)
        return plane, ""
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


def _add_fibres(
    plotter: Any,
    state: Mapping[str, FiberSetState] | None,
    *,
    radius: float,
    fiber_field: str,
    fiber_clim: tuple[float, float] | None,
    opacity: float = 1.0,
) -> tuple[list[Any], tuple[float, float] | None]:
    """Add the fibres as tubes; return the legend handles and the fibre colour range (or None)."""
    from matplotlib.lines import Line2D

    handles: list[Any] = []
    if not state:
        return handles, None
    tubes = _fiber_tubes(state, radius, lift=0.0)
    if fiber_field == "setId":
        for name, tube in tubes:
            colour = SET_COLOURS[list(state).index(name) % len(SET_COLOURS)]
            plotter.add_mesh(tube, color=colour, smooth_shading=True, opacity=opacity)
        for name, s in state.items():
            colour = SET_COLOURS[list(state).index(name) % len(SET_COLOURS)]
            label = f"{name} ({s.n_fibers} fibres)"
            handles.append(Line2D([], [], color=colour, lw=4, label=label))
        return handles, None
    if not tubes or fiber_clim is None:
        return handles, None
    for _, tube in tubes:
        plotter.add_mesh(
            tube,
            scalars=fiber_field,
            cmap="autumn",
            clim=fiber_clim,
            smooth_shading=True,
            show_scalar_bar=False,
            opacity=opacity,
        )
    return handles, fiber_clim


def _render_one(
    bounds: Sequence[float],
    plane: pv.PolyData,
    state: Mapping[str, FiberSetState] | None,
    *,
    spec: _Plane,
    t: float,
    label: str,
    clim: tuple[float, float],
    path: Path,
    window_size: tuple[int, int],
    fiber_field: str,
    tubes: _Tubes,
    fiber_clim: tuple[float, float] | None = None,
) -> None:
    """Render one plane seen along its normal (the domain exactly) and compose the figure."""
    import pyvista as pv

    k = spec.axis
    iu, iv = _in_plane_axes(k)
    lo3, hi3 = np.asarray(bounds[0::2], dtype=float), np.asarray(bounds[1::2], dtype=float)
    size = float(np.max(hi3 - lo3))
    du, dv = hi3[iu] - lo3[iu], hi3[iv] - lo3[iv]
    centre = 0.5 * (lo3 + hi3)
    aspect = du / dv
    # the render window has the domain's aspect ratio exactly (the camera
    # shows dv in the height): a long domain gets a lower window, not a clipped one
    h = window_size[1]
    res_hf = min(2000.0, max(400.0, 1.5 * h))
    res_hf *= min(1.0, 2400.0 / (res_hf * aspect))
    res_hf *= max(1.0, 200.0 / (res_hf * aspect))
    res_h = max(1, round(res_hf))
    res_w = max(1, round(res_hf * aspect))
    # the picture's pixel [m] in the final figure (about as wide as the window)
    fw, fh, _ = _figure_size(aspect, window_size, bars=1, legend=True, axes=True)
    pixel = max(du / max(fw - 200, 50), dv / max(fh - 250, 50))
    radius = tubes.of(state, pixel)
    # looking along +z from above, along +y from its low side, along -x from its high
    # side: x right and z (y) up; the plane moved behind every fibre along the view
    sign = {2: 1.0, 1: -1.0, 0: 1.0}[k]
    behind = lo3[k] - 0.01 * size if sign > 0 else hi3[k] + 0.01 * size
    moved = plane.copy()
    shift = np.zeros(3)
    shift[k] = behind - float(plane.field_data["position"][0])
    moved.points = np.asarray(moved.points) + shift
    # Any: pyvista's decorated plotter methods do not type-check
    plotter: Any = pv.Plotter(off_screen=True, window_size=[res_w, res_h])
    plotter.set_background("white")
    if moved.n_points:
        plotter.add_mesh(
            moved,
            scalars="flow",
            cmap="viridis",
            clim=clim,
            lighting=False,
            show_scalar_bar=False,
        )
    handles, fiber_range = _add_fibres(
        plotter, state, radius=radius, fiber_field=fiber_field, fiber_clim=fiber_clim
    )
    plotter.enable_parallel_projection()
    cam = plotter.camera
    eye = centre.copy()
    eye[k] += sign * 10 * size
    up = np.zeros(3)
    up[iv] = 1.0
    cam.focal_point = tuple(centre)
    cam.position = tuple(eye)
    cam.up = tuple(up)
    cam.parallel_scale = 0.5 * dv
    cam.clipping_range = (size, 20 * size)
    img = np.asarray(plotter.screenshot(return_img=True))
    plotter.close()
    pos = float(plane.field_data["position"][0])
    n_fib = sum(s.n_fibers for s in (state or {}).values())
    note = _thickness_note(state, radius)
    if n_fib:
        note = f"{n_fib} fibres (all, seen through the plane)" + (f"; {note}" if note else "")
    bars = [(label, "viridis", clim)]
    if fiber_range is not None:
        bars.append((FIBER_FIELDS[fiber_field], "autumn", fiber_range))
    _compose(
        img,
        path,
        extent=(lo3[iu], hi3[iu], lo3[iv], hi3[iv]),
        labels=(f"{_AXES[iu]} [m]", f"{_AXES[iv]} [m]"),
        title=f"t = {t:g} s, the flow on the plane {_AXES[k]} = {pos:.4g} m",
        note=note,
        bars=bars,
        handles=handles,
        window_size=window_size,
    )


def _render_3d(
    mesh: pv.UnstructuredGrid,
    cut: Sequence[tuple[_Plane, pv.PolyData]],
    state: Mapping[str, FiberSetState] | None,
    *,
    t: float,
    label: str,
    clim: tuple[float, float],
    path: Path,
    window_size: tuple[int, int],
    fiber_field: str,
    tubes: _Tubes,
    fiber_clim: tuple[float, float] | None = None,
) -> None:
    """Render the domain in perspective with its planes and fibres, axes in metres."""
    import pyvista as pv

    b = np.asarray(mesh.bounds, dtype=float)
    lo3, hi3 = b[0::2], b[1::2]
    ext = hi3 - lo3
    size = float(np.max(ext))
    w, h = window_size
    res = (int(1.5 * w), int(1.5 * h * 0.8))
    # a pixel [m] at the domain's size filling about 2/3 of the width
    pixel = size / (0.6 * w)
    radius = tubes.of(state, pixel)
    plotter: Any = pv.Plotter(off_screen=True, window_size=list(res))
    plotter.set_background("white")
    plotter.add_mesh(mesh.outline(), color="#595959", line_width=1)
    for _, plane in cut:
        if plane.n_points:
            plotter.add_mesh(
                plane,
                scalars="flow",
                cmap="viridis",
                clim=clim,
                lighting=False,
                show_scalar_bar=False,
                opacity=0.55,
            )
    handles, fiber_range = _add_fibres(
        plotter, state, radius=radius, fiber_field=fiber_field, fiber_clim=fiber_clim
    )
    # fewer labels on a short axis, so that they do not overlap
    labels = [2 if e < 0.25 * size else 4 for e in ext]
    plotter.show_bounds(
        mesh=mesh.outline(),
        n_xlabels=labels[0],
        n_ylabels=labels[1],
        n_zlabels=labels[2],
        xtitle="x [m]",
        ytitle="y [m]",
        ztitle="z [m]",
        color="black",
        font_size=14,
        location="outer",
        ticks="outside",
        fmt="%.3g",
    )
    # from the side of the domain's thinnest extent (z on a tie), tilted by
    # 55 degrees towards the middle one: the longest runs across the picture, left to right
    thin, mid, _ = sorted(range(3), key=lambda a: (float(ext[a]), -a))
    view = np.zeros(3)
    view[thin], view[mid] = np.cos(np.radians(55)), -np.sin(np.radians(55))
    up = np.zeros(3)
    up[mid] = 1.0
    longest = 3 - thin - mid
    if np.cross(-view, up)[longest] < 0:  # the longest axis to the right: the other side
        view[mid], up[mid] = -view[mid], -1.0
    # and a little from the low end of the longest axis: planes normal to it not edge-on
    view[longest] = -0.12
    view /= np.linalg.norm(view)
    centre = 0.5 * (lo3 + hi3)
    cam = plotter.camera
    cam.focal_point = tuple(centre)
    cam.position = tuple(centre + 3.0 * size * view)
    cam.up = tuple(up)
    plotter.reset_camera()
    cam.zoom(1.1)
    img = np.asarray(plotter.screenshot(return_img=True))
    plotter.close()
    img = crop_white(img)
    n_fib = sum(s.n_fibers for s in (state or {}).values())
    note = _thickness_note(state, radius)
    where = ", ".join(
        f"{_AXES[s.axis]} = {float(p.field_data['position'][0]):.4g} m" for s, p in cut
    )
    if n_fib:
        note = f"{n_fib} fibres (behind a plane: dimmed)" + (f"; {note}" if note else "")
    bars = [(label, "viridis", clim)]
    if fiber_range is not None:
        bars.append((FIBER_FIELDS[fiber_field], "autumn", fiber_range))
    _compose(
        img,
        path,
        extent=None,
        labels=("", ""),
        title=f"t = {t:g} s, the flow on the plane{'s' if len(cut) > 1 else ''} {where}",
        note=note,
        bars=bars,
        handles=handles,
        window_size=window_size,
    )


