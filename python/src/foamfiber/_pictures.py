"""Pictures of a case without a display.

:func:`render_flow` (pyvista off screen through EGL: the flow on the plane of
the fibres, the fibres as tubes) and :func:`plot_time_series` (matplotlib, Agg).
The fibres at the start come from ``checkFiberCloud -writeInitialState``'s state.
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


#: Room of the figure around the picture [px]: left (y label), right, title + note,
#: below (x label); a colour bar; the legend
_MARGIN = dict(left=95, right=25, top=35, bottom=45, bar=85, legend=70)


def _figure_size(
    aspect: float, window_size: tuple[int, int], *, bars: int, legend: bool, axes: bool
) -> tuple[int, int, bool]:
    """Figure (width, height) [px] within ``window_size`` for a picture of ``aspect`` = w/h.

    Colour bars go below a wide picture (aspect > 1.4), right of the others;
    the figure is cut to what the picture needs, not padded with white.
    Returns the size and whether the bars are horizontal.
    """
    w, h = window_size
    m = _MARGIN
    horizontal = aspect > 1.4
    side = m["left"] + m["right"] if axes else 2 * m["right"]
    extra_w = side + (0 if horizontal else bars * m["bar"])
    extra_h = m["top"] + (m["bottom"] if axes else 25)
    extra_h += (bars * m["bar"] if horizontal else 0) + (m["legend"] if legend else 0)
    pic_w = max(50.0, w - extra_w)
    pic_h = pic_w / aspect
    if pic_h > h - extra_h:
        pic_h = max(50.0, h - extra_h)
        pic_w = pic_h * aspect
    # not narrower than 640 pixels (or the window): room for the title and the labels
    width = max(min(w, 640), round(pic_w + extra_w))
    return int(min(w, width)), int(min(h, round(pic_h + extra_h))), horizontal


def _compose(
    img: NDArray[np.uint8],
    path: Path,
    *,
    extent: tuple[float, float, float, float] | None,
    labels: tuple[str, str],
    title: str,
    note: str,
    bars: Sequence[tuple[str, str, tuple[float, float]]],
    handles: Sequence[Any],
    window_size: tuple[int, int],
) -> None:
    """Save a rendered image with axes in metres (or none), colour bars, a legend and a note."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    ih, iw = img.shape[:2]
    if extent is not None:
        aspect = (extent[1] - extent[0]) / (extent[3] - extent[2])
    else:
        aspect = iw / ih
    fw, fh, horizontal = _figure_size(
        aspect, window_size, bars=len(bars), legend=bool(handles), axes=extent is not None
    )
    dpi = 100
    fig, ax = plt.subplots(figsize=(fw / dpi, fh / dpi), dpi=dpi, layout="constrained")
    if extent is not None:
        ax.imshow(img, extent=extent, origin="upper", interpolation="antialiased")
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_aspect("equal")
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    else:
        ax.imshow(img, interpolation="antialiased")
        ax.set_axis_off()
    if note:  # wrapped to the figure's width: nothing clipped
        import textwrap

        title += "\n" + "\n".join(textwrap.wrap(note, width=max(30, int(fw / 8.5))))
    ax.set_title(title, fontsize="medium")
    for label, cmap, (lo, hi) in bars:
        bar = fig.colorbar(
            ScalarMappable(Normalize(lo, hi), cmap=cmap),
            ax=ax,
            shrink=0.85 if not horizontal else 0.6,
            orientation="horizontal" if horizontal else "vertical",
            aspect=30 if horizontal else 20,
        )
        bar.set_label(label)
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
            if ncol == 1 or leg.get_window_extent().width <= 0.98 * fw:
                break
            leg.remove()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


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


def crop_white(img: NDArray[np.uint8], pad: int = 8) -> NDArray[np.uint8]:
    """Return ``img`` without its white border, ``pad`` pixels kept.

    Parameters
    ----------
    img : ndarray of uint8, shape (H, W, 3 or 4)
        An RGB(A) picture.
    pad : int
        White pixels kept around what is not white.

    Returns
    -------
    ndarray of uint8, shape (h, w, 3 or 4)
        The cropped picture (``img`` itself when it is all white).

    """
    body = np.any(img[..., :3] < 250, axis=-1)
    rows, cols = np.flatnonzero(body.any(axis=1)), np.flatnonzero(body.any(axis=0))
    if not rows.size:
        return img
    r0, r1 = max(0, rows[0] - pad), min(img.shape[0], rows[-1] + pad + 1)
    c0, c1 = max(0, cols[0] - pad), min(img.shape[1], cols[-1] + pad + 1)
    return img[r0:r1, c0:c1]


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
