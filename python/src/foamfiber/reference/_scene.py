"""Scene and state text files shared with the C++ driver.

A *scene* fully specifies a run of the model in a linear flow: fluid, flow,
selected terms, inertia, solver, scheme, time step and the initial fibres. The
C++ driver reads the same file, runs it and writes a *state* file, so the two
implementations of ``docs/model.md`` can be compared number by number.

Scene format (plain ASCII, whitespace-separated tokens, lines whose first
non-blank character is ``#`` are comments, keywords in this order)::

    foamfiberScene 1
    fluid <rhoF> <nu>
    flow <U0x> <U0y> <U0z> <G11> <G12> <G13> <G21> <G22> <G23> <G31> <G32> <G33>
    terms <viscousDrag 0|1> <dynamicDrag 0|1> <strainTorque 0|1> <cD>
    inertia <cylinder|thinRod|none>
    gravity <gx> <gy> <gz>            (or: gravity none)
    externalForce <0|1>
    solver <direct|tikhonov> <alpha>
    scheme <projected|thesis|extrapolated>
    dt <dt> steps <nSteps>
    fibers <F> <N>
    F*N lines, fibre-major: d l rho rx ry rz zx zy zz vx vy vz wx wy wz Fx Fy Fz

``G`` is row-major with ``G_ab = du_a/dx_b``; the flow is evaluated at the current
segment centres every step; the ``F`` columns are the external force per segment
(zeros with ``externalForce 0``).

Version 2 carries section 9 of docs/model.md (written when the options select
elastic joints, a fixed start end or an external torque, or the fibres carry
frames): three more lines after ``scheme`` and nine more columns::

    foamfiberScene 2
    ...                                  (as version 1 up to scheme)
    externalTorque <0|1>
    elastic none                         (or: elastic <E> <G> <tauD> <implicit|explicit>)
    startEnd <free|pinned|clamped>
    dt <dt> steps <nSteps>
    fibers <F> <N>
    F*N lines: d l rho rx ry rz zx zy zz vx vy vz wx wy wz Fx Fy Fz
               yx yy yz Tx Ty Tz t0x t0y t0z

with the frame axis ``y`` (all zero: no frames), the external torque ``T`` and the
equilibrium rotation ``t0`` of joint ``i`` on segment ``i`` (ignored on segment 0).

Version 3 (``write_scene(..., version=3)``) names the force terms by the C++
registration list (``src/fiberCloud/fiberMath/terms/forceTerms.hxx``, printed by
``fiberCoreDriver --terms``), so that a new term needs no change of the format: the
lines ``terms``, ``gravity``, ``externalForce`` and ``externalTorque`` of version 2
are replaced by three lines after ``flow``::

    forces <n> <term> ...                 (the selected terms, e.g. viscousDrag)
    coefficients <n> <name> <value> ...   (e.g. cD 1)
    g <gx> <gy> <gz>                      (gravity's g; zeros without gravity)

and the rest is as version 2 (27 columns). The ``Options`` field of a term or
coefficient is its snake_case name (``viscousDrag`` -> ``viscous_drag``, ``cD`` ->
``c_d``); a boolean field selects its term, the others (``gravity``,
``external_force``, ``external_torque``) select it when not ``None``.

State format (written by the driver)::

    foamfiberState 1
    fibers <F> <N>
    F*N lines: rx ry rz zx zy zz vx vy vz wx wy wz
    diagnostics <max||z|-1|> <max gap/l> <max residual>

and, for fibres with frames, ``foamfiberState 2`` with ``yx yy yz`` appended to each
line and the max frame error ``max(|y.z|, ||y| - 1|)`` as a fourth diagnostic.

Numbers are written with ``repr`` (shortest round-trip form) so that they are
read back bit for bit.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import cast, get_args

import numpy as np
from numpy.typing import NDArray

from ._elastic import Elasticity, JointMoments
from ._model import (
    FiberSet,
    Fluid,
    LinearFlow,
    Options,
    RotationalInertia,
    Scheme,
    Solver,
    StartEnd,
)
from ._vocabulary import FORCE_TERMS

__all__ = [
    "Scene",
    "State",
    "read_scene",
    "read_state",
    "read_trajectory",
    "write_scene",
    "write_state",
]

FloatArray = NDArray[np.float64]
PathLike = str | os.PathLike[str]


@dataclass(frozen=True, kw_only=True, eq=False)
class Scene:
    """Everything needed to run the model in a linear flow.

    Parameters
    ----------
    fibers : FiberSet
        Initial state, ``F`` fibres of ``N`` segments.
    flow : LinearFlow
        Imposed flow ``u = U0 + G x``.
    dt : float
        Time step [s].
    n_steps : int
        Number of steps.
    options : Options
        Model options (its ``external_force``, if any, has shape (F, N, 3) [N]).
    fluid : Fluid
        Fluid properties.

    """

    fibers: FiberSet
    flow: LinearFlow
    dt: float
    n_steps: int
    options: Options
    fluid: Fluid


@dataclass(frozen=True, kw_only=True, eq=False)
class State:
    """Contents of a state file.

    Attributes
    ----------
    r, z, v, w : ndarray, shape (F, N, 3)
        Centres [m], axes [-], velocities [m/s], angular velocities [1/s].
    max_axis_error : float
        ``max ||z| - 1|`` [-].
    max_joint_gap : float
        Max joint gap over mean segment length [-].
    max_constraint_residual : float
        Max residual of the velocity constraint [m/s].
    y : ndarray, shape (F, N, 3), or None
        Frame axes [-] (state version 2), else ``None``.
    max_frame_error : float
        ``max(|y.z|, ||y| - 1|)`` [-] (0 without frames).

    """

    r: FloatArray
    z: FloatArray
    v: FloatArray
    w: FloatArray
    max_axis_error: float
    max_joint_gap: float
    max_constraint_residual: float
    y: FloatArray | None = None
    max_frame_error: float = 0.0


#: The force terms of the C++ registration list (terms/forceTerms.hxx), in its
#: order, by dictionary name: the vocabulary's ``forces`` words but elasticJoints
#: (a model of the joints, not a force term of the step; tests/test_core.py checks
#: the list against ``fiberCoreDriver --terms``)
_FORCE_TERMS: tuple[str, ...] = tuple(t for t in FORCE_TERMS if t != "elasticJoints")

#: The coefficients of the terms (FOAMFIBER_FORCE_TERM_COEFFS)
_TERM_COEFFICIENTS: tuple[str, ...] = ("cD",)


def _field(name: str) -> str:
    """Return the ``Options`` field of a registered name (camelCase -> snake_case)."""
    return "".join("_" + ch.lower() if ch.isupper() else ch for ch in name)


def _selected(options: Options, name: str) -> bool:
    """Return whether ``options`` selects the registered term ``name``."""
    value = getattr(options, _field(name))
    return bool(value) if isinstance(value, bool) else value is not None


def _num(x: float) -> str:
    return repr(float(x))


def _line(*items: object) -> str:
    return " ".join(_num(i) if isinstance(i, float) else str(i) for i in items)


def write_scene(
    path: PathLike, scene: Scene, *, comment: str | None = None, version: int | None = None
) -> None:
    """Write a scene file.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    scene : Scene
        The scene.
    comment : str, optional
        Text written as ``#`` comment lines at the top.
    version : int, optional
        3: the force terms by name (see the module docstring). Default: 3 with
        ``correlation_drag``, 2 when the options use section 9 of docs/model.md or
        the fibres carry frames, else 1 (the positional ``terms`` line).

    Raises
    ------
    ValueError
        If the elastic moduli are not scalars (the C++ core takes one ``E`` and
        one ``G`` per set), an array has the wrong shape or ``version`` is not 3.

    Notes
    -----
    Version 2 is written when the options use section 9 of docs/model.md
    (elastic joints, a fixed start end, an external torque) or the fibres carry
    frames; version 1 otherwise.

    """
    o, fl, fib = scene.options, scene.flow, scene.fibers
    if version is None and o.correlation_drag:
        version = 3  # a term the positional versions cannot name
    if version is None:
        version = 2 if (o.coupled or o.external_torque is not None or fib.y is not None) else 1
    elif version != 3:
        raise ValueError(f"version {version}: only 3 can be asked for (1 and 2 are chosen)")
    n_f, n_s = fib.n_fibers, fib.n_segments
    out: list[str] = []
    if comment:
        out.extend("# " + c for c in comment.splitlines())
    out.append(f"foamfiberScene {version}")
    out.append(_line("fluid", float(scene.fluid.rho_f), float(scene.fluid.nu)))
    out.append(_line("flow", *(float(x) for x in fl.U0), *(float(x) for x in fl.G.ravel())))
    if version == 3:
        names = [n for n in _FORCE_TERMS if _selected(o, n)]
        out.append(_line("forces", len(names), *names))
        coeffs = [(n, float(getattr(o, _field(n)))) for n in _TERM_COEFFICIENTS]
        out.append(_line("coefficients", len(coeffs), *itertools.chain(*coeffs)))
        g = np.zeros(3) if o.gravity is None else o.gravity
        out.append(_line("g", *(float(x) for x in g)))
    else:
        out.append(
            _line(
                "terms",
                int(o.viscous_drag),
                int(o.dynamic_drag),
                int(o.strain_torque),
                float(o.c_d),
            )
        )
    out.append(f"inertia {o.rotational_inertia}")
    if version < 3:
        if o.gravity is None:
            out.append("gravity none")
        else:
            out.append(_line("gravity", *(float(x) for x in o.gravity)))
        out.append(f"externalForce {int(o.external_force is not None)}")
    out.append(_line("solver", o.solver, float(o.tikhonov_alpha)))
    out.append(f"scheme {o.scheme}")
    extra: tuple[FloatArray, ...] = ()
    if version >= 2:
        if version == 2:
            out.append(f"externalTorque {int(o.external_torque is not None)}")
        el = o.elastic
        theta0 = np.zeros((n_f, n_s, 3))
        if el is None:
            out.append("elastic none")
        else:
            e_mod = np.asarray(el.young_modulus)
            g_mod = np.asarray(el.shear_modulus)
            if e_mod.ndim or g_mod.ndim:
                raise ValueError("scene files carry one young_modulus and shear_modulus (scalars)")
            out.append(
                _line("elastic", float(e_mod), float(g_mod), float(el.damping_time), el.moments)
            )
            if el.equilibrium is not None and n_s > 1:
                theta0[:, 1:] = np.broadcast_to(el.equilibrium, (n_f, n_s - 1, 3))
        out.append(f"startEnd {o.start_end}")
        y = np.zeros((n_f, n_s, 3)) if fib.y is None else fib.y
        torque = np.zeros((n_f, n_s, 3)) if o.external_torque is None else o.external_torque
        extra = (y, torque, theta0)
    out.append(_line("dt", float(scene.dt), "steps", int(scene.n_steps)))
    out.append(f"fibers {n_f} {n_s}")
    ext = np.zeros((n_f, n_s, 3)) if o.external_force is None else o.external_force
    if ext.shape != (n_f, n_s, 3):
        raise ValueError(f"external_force has shape {ext.shape}, expected {(n_f, n_s, 3)}")
    n_col = 27 if version >= 2 else 18
    cols = np.concatenate(
        (
            fib.d[..., None],
            fib.l[..., None],
            fib.rho[..., None],
            fib.r,
            fib.z,
            fib.v,
            fib.w,
            ext,
            *extra,
        ),
        axis=-1,
    ).reshape(n_f * n_s, n_col)
    out.extend(" ".join(_num(x) for x in row) for row in cols)
    with open(path, "w", encoding="ascii") as fh:
        fh.write("\n".join(out) + "\n")


def _tokens(path: PathLike) -> Iterator[str]:
    with open(path, encoding="ascii") as fh:
        for line in fh:
            if line.lstrip().startswith("#"):
                continue
            yield from line.split()


def _is_number(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return False
    return True


class _Reader:
    def __init__(self, path: PathLike) -> None:
        # _tail: the token stream; _it: what is read next (the stream, or one
        # token put back by at_end in front of it, never nested)
        self._tail = _tokens(path)
        self._it: Iterator[str] = self._tail
        self._path = os.fspath(path)

    def word(self) -> str:
        try:
            return next(self._it)
        except StopIteration:
            raise ValueError(f"{self._path}: unexpected end of file") from None

    def expect(self, keyword: str) -> None:
        tok = self.word()
        if tok != keyword:
            raise ValueError(f"{self._path}: expected keyword {keyword!r}, found {tok!r}")

    def number(self) -> float:
        tok = self.word()
        try:
            return float(tok)
        except ValueError:
            raise ValueError(f"{self._path}: expected a number, found {tok!r}") from None

    def integer(self) -> int:
        tok = self.word()
        try:
            return int(tok)
        except ValueError:
            raise ValueError(f"{self._path}: expected an integer, found {tok!r}") from None

    def flag(self) -> bool:
        val = self.integer()
        if val not in (0, 1):
            raise ValueError(f"{self._path}: expected 0 or 1, found {val}")
        return bool(val)

    def choice(self, allowed: tuple[str, ...]) -> str:
        tok = self.word()
        if tok not in allowed:
            raise ValueError(f"{self._path}: expected one of {allowed}, found {tok!r}")
        return tok

    def numbers(self, count: int) -> FloatArray:
        toks = list(itertools.islice(self._it, count))
        if len(toks) < count:
            raise ValueError(f"{self._path}: unexpected end of file")
        try:
            return np.array(toks, dtype=np.float64)
        except ValueError:
            bad = next(t for t in toks if not _is_number(t))
            raise ValueError(f"{self._path}: expected a number, found {bad!r}") from None

    def end(self) -> None:
        for tok in self._it:
            raise ValueError(f"{self._path}: unexpected trailing token {tok!r}")

    def at_end(self) -> bool:
        """Whether no token is left (looks one token ahead)."""
        try:
            tok = next(self._it)
        except StopIteration:
            return True
        self._it = itertools.chain((tok,), self._tail)
        return False


def read_scene(path: PathLike) -> Scene:
    """Read a scene file written by :func:`write_scene` (or by hand).

    Parameters
    ----------
    path : str or os.PathLike
        Scene file.

    Returns
    -------
    Scene
        With ``options.external_force`` of shape (F, N, 3) [N] when
        ``externalForce 1``, else ``None``.

    Raises
    ------
    ValueError
        On any deviation from the format, naming the offending token.

    """
    rd = _Reader(path)
    rd.expect("foamfiberScene")
    version = rd.integer()
    if version not in (1, 2, 3):
        raise ValueError(f"{path}: unsupported scene version {version} (expected 1, 2 or 3)")
    rd.expect("fluid")
    fluid = Fluid(rho_f=rd.number(), nu=rd.number())
    rd.expect("flow")
    u0 = rd.numbers(3)
    grad = rd.numbers(9).reshape(3, 3)
    # Version 3: the terms and coefficients by name (selected, value)
    named: set[str] = set()
    coeffs: dict[str, float] = {}
    gravity: FloatArray | None = None
    if version == 3:
        rd.expect("forces")
        named = {rd.choice(_FORCE_TERMS) for _ in range(rd.integer())}
        rd.expect("coefficients")
        for _ in range(rd.integer()):
            name = _field(rd.choice(_TERM_COEFFICIENTS))
            coeffs[name] = rd.number()
        rd.expect("g")
        g = rd.numbers(3)
        gravity = g if "gravity" in named else None
        has_ext = "externalForce" in named
    else:
        rd.expect("terms")
        named = {n for n in ("viscousDrag", "dynamicDrag", "strainTorque") if rd.flag()}
        coeffs["c_d"] = rd.number()
    rd.expect("inertia")
    inertia = cast(RotationalInertia, rd.choice(("cylinder", "thinRod", "none")))
    if version < 3:
        rd.expect("gravity")
        first = rd.word()
        if first != "none":
            try:
                gx = float(first)
            except ValueError:
                raise ValueError(f"{path}: expected 'none' or a number, found {first!r}") from None
            gravity = np.array([gx, rd.number(), rd.number()])
        rd.expect("externalForce")
        has_ext = rd.flag()
    rd.expect("solver")
    solver = cast(Solver, rd.choice(("direct", "tikhonov")))
    alpha = rd.number()
    rd.expect("scheme")
    scheme = cast(Scheme, rd.choice(get_args(Scheme)))
    has_torque = "externalTorque" in named
    elastic: tuple[float, float, float, str] | None = None
    start_end: StartEnd = "free"
    if version >= 2:
        if version == 2:
            rd.expect("externalTorque")
            has_torque = rd.flag()
        rd.expect("elastic")
        first = rd.word()
        if first != "none":
            try:
                e_mod = float(first)
            except ValueError:
                raise ValueError(f"{path}: expected 'none' or a number, found {first!r}") from None
            g_mod, tau_d = rd.number(), rd.number()
            elastic = (e_mod, g_mod, tau_d, rd.choice(("implicit", "explicit")))
        rd.expect("startEnd")
        start_end = cast(StartEnd, rd.choice(("free", "pinned", "clamped")))
    rd.expect("dt")
    dt = rd.number()
    rd.expect("steps")
    n_steps = rd.integer()
    rd.expect("fibers")
    n_f, n_s = rd.integer(), rd.integer()
    if n_f < 1 or n_s < 1:
        raise ValueError(f"{path}: need F >= 1 and N >= 1, got {n_f} {n_s}")
    n_col = 27 if version >= 2 else 18
    data = rd.numbers(n_f * n_s * n_col).reshape(n_f, n_s, n_col)
    rd.end()
    y = None
    if version >= 2 and np.any(data[..., 18:21] != 0.0):
        y = data[..., 18:21].copy()
    fibers = FiberSet(
        r=data[..., 3:6],
        z=data[..., 6:9],
        v=data[..., 9:12],
        w=data[..., 12:15],
        d=data[..., 0],
        l=data[..., 1],
        rho=data[..., 2],
        y=y,
    )
    elasticity = None
    if elastic is not None:
        e_mod, g_mod, tau_d, moments = elastic
        theta0 = data[:, 1:, 24:27].copy()
        elasticity = Elasticity(
            young_modulus=e_mod,
            shear_modulus=None if g_mod < 0.0 else g_mod,
            damping_time=tau_d,
            equilibrium=theta0 if np.any(theta0 != 0.0) else None,
            moments=cast(JointMoments, moments),
        )
    # The terms of one switch (a bool field) by name; those with data below
    switches = {
        _field(n): n in named
        for n in _FORCE_TERMS
        if isinstance(getattr(Options(), _field(n)), bool)
    }
    options = Options(
        **switches,
        **coeffs,  # type: ignore[arg-type]
        rotational_inertia=inertia,
        gravity=gravity,
        external_force=data[..., 15:18].copy() if has_ext else None,
        solver=solver,
        tikhonov_alpha=alpha,
        scheme=scheme,
        external_torque=data[..., 21:24].copy() if has_torque else None,
        elastic=elasticity,
        start_end=start_end,
    )
    return Scene(
        fibers=fibers,
        flow=LinearFlow(u0, grad),
        dt=dt,
        n_steps=n_steps,
        options=options,
        fluid=fluid,
    )


def write_state(
    path: PathLike,
    fibers: FiberSet,
    max_axis_error: float,
    max_joint_gap: float,
    max_constraint_residual: float,
    max_frame_error: float = 0.0,
) -> None:
    """Write a state file in the driver's output format.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    fibers : FiberSet
        State to write (``r, z, v, w``).
    max_axis_error, max_joint_gap, max_constraint_residual : float
        Diagnostics of the last step ([-], [-], [m/s]).
    max_frame_error : float
        ``max(|y.z|, ||y| - 1|)`` [-], written (version 2) when ``fibers.y`` is set.

    """
    n_f, n_s = fibers.n_fibers, fibers.n_segments
    parts = [fibers.r, fibers.z, fibers.v, fibers.w]
    diag = [float(max_axis_error), float(max_joint_gap), float(max_constraint_residual)]
    if fibers.y is not None:
        parts.append(fibers.y)
        diag.append(float(max_frame_error))
    cols = np.concatenate(parts, axis=-1)
    version = 2 if fibers.y is not None else 1
    out = [f"foamfiberState {version}", f"fibers {n_f} {n_s}"]
    out.extend(" ".join(_num(x) for x in row) for row in cols.reshape(n_f * n_s, 3 * len(parts)))
    out.append(_line("diagnostics", *diag))
    with open(path, "w", encoding="ascii") as fh:
        fh.write("\n".join(out) + "\n")


def _read_state_block(rd: _Reader, path: PathLike) -> State:
    """One state block (version 1 or 2) from the reader's position."""
    rd.expect("foamfiberState")
    version = rd.integer()
    if version not in (1, 2):
        raise ValueError(f"{path}: unsupported state version {version} (expected 1 or 2)")
    rd.expect("fibers")
    n_f, n_s = rd.integer(), rd.integer()
    n_col = 15 if version == 2 else 12
    data = rd.numbers(n_f * n_s * n_col).reshape(n_f, n_s, n_col)
    rd.expect("diagnostics")
    diag = rd.numbers(4 if version == 2 else 3)
    return State(
        r=data[..., 0:3],
        z=data[..., 3:6],
        v=data[..., 6:9],
        w=data[..., 9:12],
        max_axis_error=float(diag[0]),
        max_joint_gap=float(diag[1]),
        max_constraint_residual=float(diag[2]),
        y=data[..., 12:15].copy() if version == 2 else None,
        max_frame_error=float(diag[3]) if version == 2 else 0.0,
    )


def read_state(path: PathLike) -> State:
    """Read a state file written by the C++ driver (or :func:`write_state`).

    Parameters
    ----------
    path : str or os.PathLike
        State file.

    Returns
    -------
    State
        Arrays of shape (F, N, 3) and the three diagnostics.

    Raises
    ------
    ValueError
        On any deviation from the format.

    """
    rd = _Reader(path)
    state = _read_state_block(rd, path)
    rd.end()
    return state


def read_trajectory(path: PathLike) -> list[State]:
    """Read the consecutive state blocks of ``fiberCoreDriver --every K``.

    Parameters
    ----------
    path : str or os.PathLike
        Trajectory file: the initial state, the state after every K-th step and
        the final state, each a state block (version 1 or 2).

    Returns
    -------
    list of State
        One per block, in file order; the diagnostics of each block are the
        maxima over the steps so far.

    Raises
    ------
    ValueError
        On any deviation from the format.

    """
    rd = _Reader(path)
    states = [_read_state_block(rd, path)]
    while not rd.at_end():
        states.append(_read_state_block(rd, path))
    return states
