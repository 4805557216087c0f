"""The numpy reference run on a case, from the solver's initial state.

:func:`run_reference` runs an imposed linear-flow case as fiberIcoFoam does,
with :mod:`foamfiber.reference` for every fibre step, from the solver's own
initial state (:func:`initial_state`), and returns the write times in memory.
It re-implements the model options of each set (:func:`set_options`),
OpenFOAM's time loop, the fibre sub-steps and write times, and the walls
(python/README.md, "Imposed flow and the reference", lists them and the limits:
the domain is the mesh's bounding box and every boundary a wall).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foamfiber import reference as ref
from foamfiber._case import case_path, merged_set, read_dictionary
from foamfiber._results import (
    FiberSetState,
    Results,
    assemble_series,
    initial_state,
    read_field,
)

__all__ = [
    "ReferenceCase",
    "ReferenceSet",
    "SetOptions",
    "initial_state",
    "reference_case",
    "run_reference",
    "run_reference_case",
    "set_options",
]

FloatArray = NDArray[np.float64]

_SMALL = 1e-15  # OpenFOAM's SMALL (double precision)


@dataclass(eq=False)
class ReferenceSet:
    """One fibre set of a reference run, advanced in place by the run.

    Attributes
    ----------
    name : str
        Set name.
    fibers : foamfiber.reference.FiberSet
        Current state, ``F`` fibres of ``N`` segments.
    fiber_id, status : ndarray of int, shape (F,)
        Fibre identifiers; 0 free, 1 stuck.
    options : foamfiber.reference.Options
        Model options (external force and torque: the attributes below).
    external_force, external_torque : ndarray, shape (N, 3), or None
        Per segment [N], [N m].
    reynolds : ndarray, shape (F, N)
        Segment Reynolds numbers of the last step.
    joint_force, joint_moment : ndarray, shape (F, N, 3)
        Joint force at each segment's end [N]; joint moment ``Y_j`` on segment
        ``j``, zero on segment 0 and without elastic joints [N m].
    theta0 : ndarray, shape (F, N-1, 3), or None
        Equilibrium joint rotations [rad]; None when straight.
    equilibrium : str
        ``straight``, ``initial`` or ``curvature``.
    n_removed, n_escaped : int
        Fibre counters, as the solver's ``uniform/fiberCloudState``.
    d_template, l_template, rho_template : ndarray, shape (N,)
        Segment diameter [m], length [m], density [kg/m^3].

    """

    name: str
    fibers: ref.FiberSet
    fiber_id: NDArray[np.int64]
    status: NDArray[np.int64]
    options: ref.Options
    external_force: FloatArray | None
    external_torque: FloatArray | None
    reynolds: FloatArray
    joint_force: FloatArray
    joint_moment: FloatArray
    theta0: FloatArray | None
    equilibrium: str
    n_removed: int
    n_escaped: int
    d_template: FloatArray
    l_template: FloatArray
    rho_template: FloatArray

    @property
    def elastic(self) -> bool:
        """Whether the set has elastic joints (and so frames ``y``)."""
        return self.options.elastic is not None

    def state(self) -> FiberSetState:
        """Return the current state as :func:`foamfiber.read_state` reads a written one."""
        f = self.fibers
        elastic = self.elastic and f.y is not None
        theta0 = None
        if elastic and self.equilibrium == "initial":
            theta0 = np.zeros((f.n_fibers, f.n_segments, 3))
            if self.theta0 is not None:
                theta0[:, 1:] = self.theta0
        return FiberSetState(
            name=self.name,
            fiber_id=self.fiber_id.copy(),
            status=self.status.copy(),
            centre=np.array(f.r),
            axis=np.array(f.z),
            velocity=np.array(f.v),
            omega=np.array(f.w),
            joint_force=self.joint_force.copy(),
            reynolds=self.reynolds.copy(),
            d=np.array(f.d[0]) if f.n_fibers else np.array(self.d_template),
            length=np.array(f.l[0]) if f.n_fibers else np.array(self.l_template),
            frame_y=np.array(f.y) if elastic else None,
            joint_moment=self.joint_moment.copy() if elastic else None,
            theta0=theta0,
            n_removed=self.n_removed,
            n_escaped=self.n_escaped,
        )


@dataclass(eq=False)
class ReferenceCase:
    """Everything a reference run of a case needs (see :func:`reference_case`).

    Attributes
    ----------
    case : Path
        Case folder.
    flow : foamfiber.reference.LinearFlow
        The imposed flow.
    fluid : foamfiber.reference.Fluid
        ``rhoFluid`` and ``nu``.
    sets : list of ReferenceSet
        The fibre sets at the start time.
    start_time, end_time, delta_t : float
        Time controls [s].
    start_name : str
        Name of the start time folder.
    start_index : int
        Time index at the start (0, or that of a restart).
    restart : bool
        Whether the start state was read from a written time.
    write_control : str
        ``none``, ``timeStep``, ``runTime`` or ``adjustableRunTime``.
    write_interval : float
        Steps or seconds.
    time_precision : int
        ``timePrecision`` of the time names.
    time_step : tuple of (str, float)
        ``("flow", 0)``, ``("fixed", deltaT)`` or ``("responseTime", factor)``.
    wall_interaction : str
        ``rebound``, ``stick`` or ``remove``.
    domain : tuple of ndarray
        Lower and upper corners of the mesh's bounding box [m], each shape (3,).

    """

    case: Path
    flow: ref.LinearFlow
    fluid: ref.Fluid
    sets: list[ReferenceSet]
    start_time: float
    end_time: float
    delta_t: float
    start_name: str
    start_index: int
    restart: bool
    write_control: str
    write_interval: float
    time_precision: int
    time_step: tuple[str, float]
    wall_interaction: str
    domain: tuple[FloatArray, FloatArray]


@dataclass(frozen=True)
class SetOptions:
    """The model options of one fibre set, as read from its dictionary.

    Attributes
    ----------
    options : foamfiber.reference.Options
        The options; ``external_force``, ``external_torque`` and
        ``elastic.equilibrium`` None (per fibre, see below).
    external_force, external_torque : ndarray, shape (N, 3), or None
        ``externalForce`` [N] and ``externalTorque`` [N m] per segment.
    equilibrium : str
        ``straight``, ``initial`` or ``curvature`` (``elasticJoints.equilibrium``).
    curvature : ndarray, shape (3,), or None
        ``(kappa_x [1/m], kappa_y [1/m], tau [rad/m])`` with ``equilibrium curvature``.

    """

    options: ref.Options
    external_force: FloatArray | None
    external_torque: FloatArray | None
    equilibrium: str = "straight"
    curvature: FloatArray | None = None


def _per_segment(value: Any, n: int, width: int = 0) -> FloatArray:
    """Broadcast a value or a list of ``n`` to ``(n,)`` (``width`` 0) or ``(n, width)``."""
    e = np.asarray(value, dtype=np.float64)
    shape = (n, width) if width else (n,)
    out: FloatArray = np.broadcast_to(e.reshape(-1, width) if width else e.reshape(-1), shape)
    return np.array(out)


def set_options(entries: Mapping[str, Any], g: ArrayLike = (0.0, 0.0, 0.0)) -> SetOptions:
    """Map a fibre set's dictionary entries onto the reference's options.

    Parameters
    ----------
    entries : mapping
        The set's entries with ``fiberDefaults`` merged under them
        (:func:`foamfiber.merged_set`); assumed valid.
    g : array_like, shape (3,)
        Gravitational acceleration ``g`` of the cloud [m/s^2].

    Returns
    -------
    SetOptions
        The options, the per-segment external force and torque, and the kind of
        equilibrium of the elastic joints.

    """
    opts = ref.Options.from_case(entries, g=g, n_fibers=1)
    external = {
        name: None if value is None else np.array(value[0])
        for name, value in (
            ("force", opts.external_force),
            ("torque", opts.external_torque),
        )
    }
    equilibrium, curvature = "straight", None
    if opts.elastic is not None:
        ej = entries["elasticJoints"]
        straight = ref.case_keyword("equilibrium", elastic=True).default
        equilibrium = str(ej.get("equilibrium", straight))
        if equilibrium == "curvature":
            curvature = np.asarray(ej["curvature"], dtype=np.float64).reshape(3)
        # the equilibrium per fibre is the run's (_equilibrium)
        opts = replace(opts, elastic=replace(opts.elastic, equilibrium=None))
    opts = replace(opts, external_force=None, external_torque=None)
    return SetOptions(opts, external["force"], external["torque"], equilibrium, curvature)


def _equilibrium(
    so: SetOptions, fibers: ref.FiberSet, theta0_state: FloatArray | None
) -> FloatArray | None:
    """``theta0`` per fibre, shape (F, N-1, 3), for the set's equilibrium (None: straight)."""
    n = fibers.n_segments
    if so.options.elastic is None or so.equilibrium == "straight" or n < 2:
        return None
    if so.equilibrium == "curvature":
        assert so.curvature is not None
        l_joint = 0.5 * (fibers.l[:, :-1] + fibers.l[:, 1:])  # (F, N-1)
        return l_joint[..., None] * so.curvature
    # equilibrium initial: the solver's theta0 of the initial state (or of a restart)
    if theta0_state is None:
        if fibers.n_fibers:
            raise ValueError("equilibrium initial: the solver's state has no theta0")
        return np.zeros((0, n - 1, 3))
    return np.array(theta0_state[:, 1:], dtype=np.float64)


def reference_case(
    case: str | os.PathLike[str],
    *,
    env: Mapping[str, str] | None = None,
    cloud: str = "fiberCloud",
) -> ReferenceCase:
    """Set up a reference run of a case: the solver's initial state, the options, the controls.

    Parameters and errors as :func:`run_reference`, which runs the set-up returned.
    """
    root = case_path(case)
    props = read_dictionary(root / "constant" / f"{cloud}Properties")
    control = read_dictionary(root / "system" / "controlDict")
    flow = props.get("flow") or {}
    if flow.get("type") != "linear":
        raise ValueError(
            f"{root}: the reference needs an imposed linear flow (flow.type linear); "
            f"this case has flow.type {flow.get('type')}"
        )
    for name in props.get("fiberSets") or {}:
        injection = merged_set(props, name)[0].get("injection")
        if isinstance(injection, Mapping) and injection.get("type", "none") != "none":
            raise ValueError(
                f"{root}: fiberSets.{name}.injection: the reference does not model continuous "
                "injection (only the fibres placed at the start); compare a set without it"
            )
    if "patchInteraction" in props:
        raise ValueError(
            f"{root}: patchInteraction: the reference models the walls of wallInteraction "
            "only (every boundary of the mesh's bounding box a wall); compare without it"
        )
    wc = str(control.get("writeControl", "timeStep"))
    wc = "adjustableRunTime" if wc == "adjustable" else wc
    if wc not in ("none", "timeStep", "runTime", "adjustableRunTime"):
        raise ValueError(f"{root}: controlDict.writeControl {wc} is not supported by the reference")
    start_name, state = initial_state(root, env=env, cloud=cloud)
    nu = read_dictionary(root / "constant" / "transportProperties")["nu"]
    g = np.asarray(props.get("g", [0.0, 0.0, 0.0]), dtype=np.float64).reshape(3)
    sets: list[ReferenceSet] = []
    for name in props["fiberSets"]:
        entries, _ = merged_set(props, name)
        s, n, so = state[name], int(entries["segments"]), set_options(entries, g)
        n_f, rho = s.n_fibers, _per_segment(entries["rho"], int(entries["segments"]))
        y = s.frame_y if so.options.elastic is not None else None
        fibers = ref.make_fibers(
            s.centre,
            s.axis,
            d=np.broadcast_to(s.d, (n_f, n)),
            l=np.broadcast_to(s.length, (n_f, n)),
            rho=np.broadcast_to(rho, (n_f, n)),
            v=s.velocity,
            w=s.omega,
            y=None if y is None else np.asarray(y).reshape(n_f, n, 3),
        )
        sets.append(
            ReferenceSet(
                name=name,
                fibers=fibers,
                fiber_id=s.fiber_id.astype(np.int64),
                status=s.status.astype(np.int64),
                options=so.options,
                external_force=so.external_force,
                external_torque=so.external_torque,
                reynolds=np.zeros((n_f, n)),
                joint_force=np.zeros((n_f, n, 3)),
                joint_moment=np.zeros((n_f, n, 3)),
                theta0=_equilibrium(so, fibers, s.theta0),
                equilibrium=so.equilibrium,
                n_removed=s.n_removed,
                n_escaped=s.n_escaped,
                d_template=np.asarray(s.d, dtype=float),
                l_template=np.asarray(s.length, dtype=float),
                rho_template=rho,
            )
        )
    ts = props.get("timeStep") or {"type": "flow"}
    ts_type = str(ts.get("type", "flow"))
    if ts_type not in ("flow", "fixed", "responseTime"):
        raise ValueError(
            f"{root}: timeStep.type {ts_type} is not supported by the reference (it has no "
            "contacts: type contact sets the step from the contact law); use flow, fixed or "
            "responseTime"
        )
    ts_value = float(ts.get("deltaT", 0.0) if ts_type == "fixed" else ts.get("factor", 0.0))
    tfile = root / start_name / "uniform" / "time"
    points = read_field(root / "constant" / "polyMesh" / "points")
    return ReferenceCase(
        case=root,
        flow=ref.LinearFlow(
            np.asarray(flow.get("U0", [0.0, 0.0, 0.0]), dtype=np.float64),
            np.asarray(flow["G"], dtype=np.float64).reshape(3, 3),
        ),
        fluid=ref.Fluid(rho_f=float(props["rhoFluid"]), nu=float(getattr(nu, "value", nu))),
        sets=sets,
        start_time=float(start_name),
        end_time=float(control["endTime"]),
        delta_t=float(control["deltaT"]),
        start_name=start_name,
        start_index=int(read_dictionary(tfile).get("index", 0)) if tfile.is_file() else 0,
        restart=tfile.is_file(),
        write_control=wc,
        write_interval=float(control["writeInterval"]),
        time_precision=int(control.get("timePrecision", 6)),
        time_step=(ts_type, ts_value),
        wall_interaction=str(props.get("wallInteraction", "rebound")),
        domain=(points.min(axis=0).astype(float), points.max(axis=0).astype(float)),
    )


# the run (fiberCloud::evolve, stepSet) ------------------------------------- #
def _min_response_time(s: ReferenceSet, fluid: ref.Fluid) -> float:
    if not s.options.viscous_drag:
        return -1.0
    rf = ref.segment_resistance(s.l_template, s.d_template)
    m = s.rho_template * math.pi * s.d_template * s.d_template * s.l_template / 4.0
    a = 3.0 * math.pi * fluid.eta * s.l_template * np.maximum(rf.YA, rf.XA)
    return float(np.min(m / a))


def _fiber_dt(rc: ReferenceCase, flow_dt: float) -> float:
    kind, value = rc.time_step
    if kind == "fixed":
        return min(value, flow_dt)
    if kind == "responseTime":
        tau = min(_min_response_time(s, rc.fluid) for s in rc.sets) if rc.sets else math.inf
        return min(value * tau, flow_dt)
    return flow_dt


def _select(f: ref.FiberSet, k: Any, r: Any, z: Any, v: Any, w: Any, y: Any) -> ref.FiberSet:
    """Fibres ``k`` of ``f`` with the centres, axes, velocities and frames given."""
    yk = None if y is None else y[k]
    return ref.make_fibers(r[k], z[k], d=f.d[k], l=f.l[k], rho=f.rho[k], v=v[k], w=w[k], y=yk)


def _advance_set(s: ReferenceSet, rc: ReferenceCase, dt: float, t_name: str, sub: int) -> None:
    """One fibre step of every free fibre of a set, then the wall check."""
    fib = s.fibers
    free = np.flatnonzero(s.status == 0)
    if free.size == 0:
        return
    n = fib.n_segments
    part = _select(fib, free, fib.r, fib.z, fib.v, fib.w, fib.y)
    opts = s.options
    if s.external_force is not None:
        opts = replace(opts, external_force=np.broadcast_to(s.external_force, (free.size, n, 3)))
    if s.external_torque is not None:
        opts = replace(opts, external_torque=np.broadcast_to(s.external_torque, (free.size, n, 3)))
    if opts.elastic is not None and s.theta0 is not None:
        opts = replace(opts, elastic=replace(opts.elastic, equilibrium=s.theta0[free]))
    new, diag = ref.step(part, rc.flow.at(part.r), dt, opts, rc.fluid)
    finite = np.all(np.isfinite(new.r + new.z + new.v + new.w), axis=(1, 2))
    if not finite.all():
        bad = int(s.fiber_id[free[np.flatnonzero(~finite)[0]]])
        raise RuntimeError(
            f"fibre set {s.name}, fibre {bad}: the fibre step gave a non-finite state "
            f"(NaN or Inf) at time {t_name}, sub-step {sub + 1} (dt = {dt:g} s)"
        )
    r, z = np.array(fib.r), np.array(fib.z)
    v, w = np.array(fib.v), np.array(fib.w)
    r[free], z[free], v[free], w[free] = new.r, new.z, new.v, new.w
    y = None
    if fib.y is not None:
        y = np.array(fib.y)
        y[free] = new.y if new.y is not None else fib.y[free]
    s.reynolds[free] = diag.reynolds
    xend = np.zeros((free.size, n, 3))
    xend[:, :-1] = diag.joint_forces
    s.joint_force[free] = xend
    if diag.joint_moments is not None:
        ym = np.zeros((free.size, n, 3))
        ym[:, 1:] = diag.joint_moments
        s.joint_moment[free] = ym

    lo, hi = rc.domain
    outside = np.any((new.r < lo) | (new.r > hi), axis=-1)  # (free, N)
    remove: list[int] = []
    for k in np.flatnonzero(outside.any(axis=1)):
        f = int(free[k])
        if rc.wall_interaction == "remove":
            remove.append(f)
            continue
        # back to the positions before the step (velocities kept)
        r[f], z[f] = fib.r[f], fib.z[f]
        if y is not None and fib.y is not None:
            y[f] = fib.y[f]
        if rc.wall_interaction == "stick" or s.options.start_end != "free":
            # stuck; or rebounding with a fixed start end: stopped where it was (a
            # uniform velocity change would move the fixed point), not stuck
            v[f], w[f] = 0.0, 0.0
            s.status[f] = int(rc.wall_interaction == "stick")
            continue
        # rebound: reflect the mass-averaged velocity normal to the exit face
        i = int(np.flatnonzero(outside[k])[0])
        p = new.r[k, i]
        dist = np.maximum(lo - p, p - hi)
        axis = int(np.argmax(dist))
        normal = np.zeros(3)
        normal[axis] = 1.0 if p[axis] > hi[axis] else -1.0
        m = fib.mass[f]
        vn = float((m[:, None] * v[f]).sum(axis=0) @ normal / m.sum())
        if vn > 0:
            v[f] = v[f] - 2.0 * vn * normal
    keep = np.ones(fib.n_fibers, bool)
    keep[remove] = False
    s.n_removed += len(remove)
    s.fibers = _select(fib, keep, r, z, v, w, y)
    s.fiber_id = s.fiber_id[keep]
    s.status = s.status[keep]
    s.reynolds = s.reynolds[keep]
    s.joint_force = s.joint_force[keep]
    s.joint_moment = s.joint_moment[keep]
    if s.theta0 is not None:
        s.theta0 = s.theta0[keep]


def run_reference(
    case: str | os.PathLike[str],
    *,
    progress: bool = False,
    env: Mapping[str, str] | None = None,
    cloud: str = "fiberCloud",
) -> Results:
    """Run the numpy reference of the fibre model on an imposed linear-flow case.

    The fibres at the start are the solver's (:func:`initial_state`); the steps,
    sub-steps, walls and write times are the reference's own (see the module
    documentation). Nothing is written but the initial state.

    Parameters
    ----------
    case
        Case folder with ``flow { type linear; }``.
    progress
        Show a tqdm bar of the time steps.
    env
        Environment of ``blockMesh`` and ``checkFiberCloud`` (the start state).
    cloud
        Cloud name.

    Returns
    -------
    Results
        The fibre state at every write time (not the start time), shapes
        ``(T, F, N, ...)``, as :func:`foamfiber.read_results` returns the
        solver's; ``case`` is the case folder. It plots, exports and classifies
        as those (``results=`` of :func:`foamfiber.plot_time_series`,
        :func:`foamfiber.export_fibers`, :func:`foamfiber.case_regimes`).

    Raises
    ------
    InvalidParameterError, ValueError
        If the case is invalid, or not an imposed linear-flow case.
    RuntimeError
        If a fibre step gives a non-finite state.

    """
    return run_reference_case(reference_case(case, env=env, cloud=cloud), progress=progress)


def run_reference_case(rc: ReferenceCase, *, progress: bool = False) -> Results:
    """Run a reference set-up (:func:`reference_case`), as :func:`run_reference` does.

    Its sets' ``options`` may be replaced first, e.g. to run the case's fibres
    with options of one's own (``tests/test_reference_vocabulary.py`` runs
    ``Options()`` on a case without the optional entries).

    Parameters
    ----------
    rc
        The set-up; its sets are advanced in place.
    progress
        Show a tqdm bar of the time steps.

    Returns
    -------
    Results
        As :func:`run_reference`.

    Raises
    ------
    RuntimeError
        If a fibre step gives a non-finite state.

    """
    names: list[str] = []
    states: list[dict[str, FiberSetState]] = []
    dt_flow = rc.delta_t
    t = rc.start_time
    index = rc.start_index
    write_index = int((t - rc.start_time + 0.5 * dt_flow) / rc.write_interval)
    n_steps = max(0, math.ceil((rc.end_time - 0.5 * dt_flow - t) / dt_flow))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, desc="reference", unit="step")
    while t < rc.end_time - 0.5 * dt_flow:
        t = t + dt_flow
        index += 1
        if abs(t) < 10 * _SMALL * dt_flow:
            t = 0.0
        if rc.write_control == "none":
            is_write = False
        elif rc.write_control == "timeStep":
            is_write = index % int(rc.write_interval) == 0
        else:
            wi = int(((t - rc.start_time) + 0.5 * dt_flow) / rc.write_interval)
            is_write = wi > write_index
            if is_write:
                write_index = wi
        n_sub = max(1, math.ceil(dt_flow / _fiber_dt(rc, dt_flow) - 1e-9))
        dt = dt_flow / n_sub
        name = f"{t:.{rc.time_precision}g}"  # OpenFOAM's time name (general format)
        for sub in range(n_sub):
            for s in rc.sets:
                _advance_set(s, rc, dt, name, sub)
        if is_write:
            names.append(name)
            states.append({s.name: s.state() for s in rc.sets})
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    series = {
        s.name: assemble_series(
            s.name,
            names,
            [st[s.name] for st in states],
            rho=s.rho_template,
            rho_fluid=rc.fluid.rho_f,
            gravity=s.options.gravity,
            rotational_inertia=s.options.rotational_inertia,
        )
        for s in rc.sets
    }
    times = np.array([float(x) for x in names])
    return Results(case=rc.case, times=times, time_names=tuple(names), sets=series)
