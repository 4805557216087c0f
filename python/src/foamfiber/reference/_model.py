"""The fibre model: state, forces, one implicit time step, diagnostics.

This is a literal, vectorised implementation of ``docs/model.md``; the equation
numbers below are those of the thesis (Andric 2012).

Geometry (2.1, 2.3)
    A fibre is a chain of ``N`` rigid cylinders ``i = 0..N-1`` (diameter ``d_i``,
    length ``l_i``, density ``rho_i``) with centres ``r_i`` and unit axes ``z_i``;
    segment ``i`` runs from ``P_i = r_i - l_i/2 z_i`` to ``E_i = r_i + l_i/2 z_i``
    and joint ``j`` connects ``E_{j-1}`` to ``P_j``. All fibres of one
    :class:`FiberSet` have the same ``N``; arrays are ``(F, N, 3)`` for vectors,
    ``(F, N, 3, 3)`` for tensors and ``(F, N)`` for per-segment scalars.

Forces and torques (2.5-2.17)
    Viscous drag ``A^v (u - v)`` and torque ``C^v (Omega - w)`` with the Kim &
    Karrila tensors of the Cox equivalent spheroid (2.9-2.12, see
    :mod:`._resistance`); the strain-rate torque ``pi eta l^3 Y^H z x (E z)``
    (the ``H^v : E`` term of 2.10/2.13, written so that the torque-free rotation
    is Jeffery's); dynamic (cross-flow) drag ``A^I (u - v)``, ``C^I (Omega - w)``
    and ``1/24 C_D rho_f d l^3 v_perp z x (E z)`` (2.3.2, with the sign of the
    strain part corrected, ``v_perp = |(I - zz)(u - v)|``); gravity with buoyancy
    ``(m - rho_f V) g``; and an external force per segment. Only the selected
    terms are computed.

Inertia (B.12-B.15, 4.3)
    ``cylinder``: ``I = m(l^2 + 3R^2)/12 (I - zz) + m R^2/2 zz`` and
    the gyroscopic term ``Idot . w = w x (I w)`` linearised as
    ``m(3R^2 - l^2)/12 (w_{n-1} x z)(z . w_n)`` (one dyad; the two-dyad ``Idot``
    of B.15 adds an axial row that makes the step unstable, docs/model.md
    section 5); ``thinRod``: ``I = m l^2/12``, ``Idot = 0``; ``none``: massless
    rotation.

Time step (2.18-2.21, 2.27)
    Velocities are implicit in the drag (2.18, 2.20) with the coefficient
    tensors at the old state; the joint forces ``X_j`` follow from the velocity
    form of the connectivity constraint (2.3 differentiated; the printed 2.4 and
    2.21 have the rotational sign reversed),
    ``v_i + (l_i/2) w_i x z_i = v_{i+1} - (l_{i+1}/2) w_{i+1} x z_{i+1}``  (*),
    a block-tridiagonal system with 3x3 blocks solved by block-Thomas
    elimination (``direct``) or, for comparison, by the Tikhonov-regularised
    normal equations of appendix C (``tikhonov``). No shear-rate scaling
    (appendix D) is used: it divides by zero in still fluid.

Update (2.30-2.31)
    ``projected``: exact rotation of each axis by ``w dt``, the fibre's centre
    of mass moved with its mass-weighted velocity, and the chain rebuilt so that
    the joints coincide; ``thesis``: the explicit updates 2.30-2.31 as printed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal, NamedTuple, cast, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._elastic import (
    Elasticity,
    JointMoments,
    elastic_joint_state,
    orthonormalised,
    parallel_transport_frames,
)
from ._finite_re import finite_re_factors
from ._resistance import check_cox_validity, segment_resistance
from ._vocabulary import CASE_OPTIONS, FORCE_TERMS, case_keyword

__all__ = [
    "Energies",
    "FiberSet",
    "FlowAtCentres",
    "Fluid",
    "LinearFlow",
    "Options",
    "StartEnd",
    "StepDiagnostics",
    "elastic_energy",
    "energies",
    "inertia_tensor",
    "joint_gaps",
    "make_fibers",
    "relative_rotations",
    "run",
    "step",
    "straight_fibers",
    "with_frames",
]

RotationalInertia = Literal["cylinder", "thinRod", "none"]
Solver = Literal["direct", "tikhonov"]
Scheme = Literal["projected", "thesis", "extrapolated"]
StartEnd = Literal["free", "pinned", "clamped"]

FloatArray = NDArray[np.float64]

_EYE = np.eye(3)


# --------------------------------------------------------------------------- #
# small vectorised helpers
# --------------------------------------------------------------------------- #
_LEVI_CIVITA = np.zeros((3, 3, 3))
_LEVI_CIVITA[0, 1, 2] = _LEVI_CIVITA[1, 2, 0] = _LEVI_CIVITA[2, 0, 1] = 1.0
_LEVI_CIVITA[0, 2, 1] = _LEVI_CIVITA[2, 1, 0] = _LEVI_CIVITA[1, 0, 2] = -1.0


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Dot product over the last axis."""
    return cast(FloatArray, np.einsum("...a,...a->...", a, b))


def _norm(a: FloatArray) -> FloatArray:
    """Euclidean norm over the last axis."""
    return cast(FloatArray, np.sqrt(np.einsum("...a,...a->...", a, a)))


def _matvec(m: FloatArray, x: FloatArray) -> FloatArray:
    """Batched ``m @ x`` for ``m (..., 3, 3)`` and ``x (..., 3)``."""
    return (m @ x[..., None])[..., 0]


def _outer(a: FloatArray, b: FloatArray) -> FloatArray:
    """Batched outer product ``a b^T``."""
    return a[..., :, None] * b[..., None, :]


# (Z)_ab = -eps_abc z_c, flattened so that Z(z) is one matmul: (..., 3) @ (3, 9)
_CROSS_MATRIX_MAP = np.ascontiguousarray((-_LEVI_CIVITA).reshape(9, 3).T)


def _cross_matrix(z: FloatArray) -> FloatArray:
    """Cross-product matrices ``Z`` with ``Z a = z x a``; shape ``(..., 3, 3)``."""
    out: FloatArray = (z @ _CROSS_MATRIX_MAP).reshape(*z.shape, 3)
    return out


def _solve(a: FloatArray, b: FloatArray) -> FloatArray:
    """Batched LU solve (partial pivoting) of ``a x = b`` with ``b (..., 3)``."""
    return cast(FloatArray, np.linalg.solve(a, b[..., None])[..., 0])


def _frozen_array(x: ArrayLike, shape: tuple[int, ...], name: str) -> FloatArray:
    arr = np.asarray(x, dtype=np.float64)
    try:
        arr = np.broadcast_to(arr, shape)
    except ValueError as exc:
        raise ValueError(f"{name} has shape {arr.shape}, expected {shape}") from exc
    arr = np.array(arr, dtype=np.float64)  # own copy
    arr.setflags(write=False)
    return arr


# --------------------------------------------------------------------------- #
# data classes
# --------------------------------------------------------------------------- #
@dataclass(frozen=True, kw_only=True, eq=False)
class Fluid:
    """Carrier fluid properties.

    Parameters
    ----------
    rho_f : float
        Fluid density [kg/m^3].
    nu : float
        Kinematic viscosity [m^2/s]; the dynamic viscosity is ``eta = rho_f nu``.

    """

    rho_f: float
    nu: float

    def __post_init__(self) -> None:
        if not (self.rho_f >= 0.0 and self.nu >= 0.0):
            raise ValueError(f"need rho_f >= 0 and nu >= 0, got {self.rho_f!r}, {self.nu!r}")

    @property
    def eta(self) -> float:
        """Dynamic viscosity ``rho_f nu`` [Pa s]."""
        return self.rho_f * self.nu


@dataclass(frozen=True, kw_only=True, eq=False)
class Options:
    """Selection of force terms, inertia model, solver and update scheme.

    Every field is an option of a fibre set's dictionary in the case, its name
    the case keyword in snake_case; the defaults are those of the C++ case
    reader (``fiberSet::readOptions``), so that ``Options()`` means what a set
    without the optional entries means. The table of both is
    :data:`foamfiber.reference.CASE_OPTIONS`; :meth:`from_case` and
    :meth:`to_case` translate through it.

    Parameters
    ----------
    viscous_drag : bool
        Stokes drag and torque of the equivalent spheroid (``viscousDrag``,
        2.9-2.12). Default True.
    correlation_drag : bool
        Finite-Reynolds drag (``correlationDrag``, docs/model.md section 14): the
        viscous drag raised to the drag of a long cylinder at the segment Reynolds
        numbers (Kaplun, White; ``C_t = 4 Re_t^(-1/2)``). Needs ``viscous_drag``,
        excludes ``dynamic_drag``. Default False.
    dynamic_drag : bool
        Cross-flow (form) drag and torque (``dynamicDrag``, 2.3.2). Default False.
    c_d : float
        Cross-flow drag coefficient ``C_D`` [-] of the dynamic drag (``cD``, default 1).
    strain_torque : bool
        Strain-rate torques (``strainTorque``, the ``H : E`` terms of 2.10 and
        2.17). Default True.
    rotational_inertia : {"cylinder", "thinRod", "none"}
        Rotational inertia model (``rotationalInertia``, B.12-B.15, 4.3, or
        massless rotation). Default ``cylinder``.
    gravity : array_like of shape (3,) or None
        Gravitational acceleration [m/s^2] (the term ``gravity`` of ``forces``
        with the cloud's ``g``); adds ``(m - rho_f V) g`` per segment. Default None.
    external_force : array_like of shape (F, N, 3) or None
        Constant external force per segment [N] (``externalForce``). Default None.
    solver : {"direct", "tikhonov"}
        Joint-force solver (``solver``): block-Thomas elimination or Tikhonov
        (appendix C). Default ``direct``.
    tikhonov_alpha : float
        Tikhonov parameter relative to the largest entry of the joint matrix [-]
        (``tikhonovAlpha``; used by ``solver="tikhonov"`` only). Default 0, as the
        case: the unregularised normal equations.
    scheme : {"projected", "thesis", "extrapolated"}
        Time step (``scheme``, docs/model.md section 7): ``projected`` (first
        order, the default), ``thesis`` (2.30-2.31 as published) or
        ``extrapolated`` (second order: Richardson extrapolation of two projected
        half steps and one full step, projected back onto closed joints and unit
        axes; section 7.1).
    external_torque : array_like of shape (F, N, 3) or None
        Constant external torque per segment [N m] (``externalTorque``, section 9).
        Default None.
    elastic : Elasticity or None
        Elastic bending and twisting joints (``elasticJoints``, section 9); ``None``
        (default): free joints, as in the thesis.
    start_end : {"free", "pinned", "clamped"}
        Condition at the start point of segment 0 (``startEnd``, section 9):
        ``free`` (default), ``pinned`` (start point fixed, rotation free) or
        ``clamped`` (segment 0 fixed: start point and frame).

    Notes
    -----
    A case must give ``forces``; ``Options()`` stands for
    ``forces (viscousDrag strainTorque)``, the terms of the C++ core's
    ``ForceTerms()`` (:data:`foamfiber.reference.DEFAULT_FORCES`), with cylinder
    inertia, the direct solver and the projected scheme. The thesis's
    selection of every fluid term is ``Options(dynamic_drag=True)``.
    ``rotational_inertia="none"`` requires ``viscous_drag`` (the rotational matrix
    ``K`` would be singular about the axis otherwise).
    With ``elastic=None``, ``start_end="free"`` and no external torque the step is
    bit for bit that of sections 4-8; ``elastic`` or a fixed start end select the
    coupled solver of section 9, which needs ``solver="direct"`` and
    ``scheme="projected"`` or ``"extrapolated"``.

    """

    viscous_drag: bool = True
    correlation_drag: bool = False
    dynamic_drag: bool = False
    c_d: float = 1.0
    strain_torque: bool = True
    rotational_inertia: RotationalInertia = "cylinder"
    gravity: FloatArray | None = None
    external_force: FloatArray | None = None
    solver: Solver = "direct"
    tikhonov_alpha: float = 0.0
    scheme: Scheme = "projected"
    external_torque: FloatArray | None = None
    elastic: Elasticity | None = None
    start_end: StartEnd = "free"

    def __post_init__(self) -> None:
        for name, kind in (
            ("rotational_inertia", RotationalInertia),
            ("solver", Solver),
            ("scheme", Scheme),
            ("start_end", StartEnd),
        ):
            if getattr(self, name) not in get_args(kind):
                raise ValueError(
                    f"{name} = {getattr(self, name)!r}; expected one of {get_args(kind)}"
                )
        if self.correlation_drag and (not self.viscous_drag or self.dynamic_drag):
            raise ValueError(
                "correlation_drag needs viscous_drag=True and excludes dynamic_drag "
                "(docs/model.md section 14)"
            )
        if self.rotational_inertia == "none" and not self.viscous_drag:
            raise ValueError('rotational_inertia="none" needs viscous_drag=True')
        if self.gravity is not None:
            object.__setattr__(self, "gravity", _frozen_array(self.gravity, (3,), "gravity"))
        if self.external_force is not None:
            ext = np.array(self.external_force, dtype=np.float64)
            if ext.ndim != 3 or ext.shape[-1] != 3:
                raise ValueError(f"external_force must have shape (F, N, 3), got {ext.shape}")
            ext.setflags(write=False)
            object.__setattr__(self, "external_force", ext)
        if self.external_torque is not None:
            ext_t = np.array(self.external_torque, dtype=np.float64)
            if ext_t.ndim != 3 or ext_t.shape[-1] != 3:
                raise ValueError(f"external_torque must have shape (F, N, 3), got {ext_t.shape}")
            ext_t.setflags(write=False)
            object.__setattr__(self, "external_torque", ext_t)
        if self.elastic is not None and not isinstance(self.elastic, Elasticity):
            raise TypeError(f"elastic must be an Elasticity or None, got {type(self.elastic)}")
        if self.coupled and (self.solver != "direct" or self.scheme == "thesis"):
            raise ValueError(
                "elastic joints and fixed start ends need solver='direct' and "
                "scheme='projected' or 'extrapolated' (docs/model.md section 9)"
            )

    @property
    def coupled(self) -> bool:
        """Whether the step uses the coupled (section 9) solver."""
        return self.elastic is not None or self.start_end != "free"

    @classmethod
    def from_case(
        cls,
        entries: Mapping[str, Any],
        *,
        g: ArrayLike = (0.0, 0.0, 0.0),
        n_fibers: int = 1,
    ) -> Options:
        """Return the options of a fibre set's dictionary (:data:`CASE_OPTIONS`).

        An absent entry has the C++ case reader's default (those of ``Options()``).

        Parameters
        ----------
        entries : mapping
            The set's entries with ``fiberDefaults`` merged under them
            (:func:`foamfiber.merged_set`), as foamlib reads them; assumed valid
            (the solver's checker, :func:`foamfiber.validate_case`, checks a case).
            ``forces`` is required; ``segments`` (and ``l`` with ``equilibrium
            curvature``) when ``externalForce``, ``externalTorque`` or elastic
            joints with a curvature are selected.
        g : array_like, shape (3,)
            The cloud's gravitational acceleration ``g`` [m/s^2] (used with the
            term ``gravity``).
        n_fibers : int
            ``F`` of the per-fibre arrays ``external_force`` and
            ``external_torque``, shape (F, N, 3) (the case gives one vector or
            ``N`` vectors, the same for every fibre).

        Returns
        -------
        Options
            The options. ``elasticJoints.equilibrium initial`` (the joint
            rotations of each fibre's initial shape, not in the dictionary) gives
            ``elastic.equilibrium`` None: replace it by the fibres' own.

        Raises
        ------
        KeyError
            If ``forces`` (or an entry a selected term needs) is missing.
        ValueError
            If ``forces`` has a word that is not a force term.

        """
        forces_entry = entries["forces"]
        forces = (
            [str(forces_entry)]
            if isinstance(forces_entry, str)
            else [str(f) for f in forces_entry]
        )
        unknown = [f for f in forces if f not in FORCE_TERMS]
        if unknown:
            raise ValueError(
                f"forces: unknown force term {unknown[0]!r}; valid: {' '.join(FORCE_TERMS)}"
            )
        kw: dict[str, Any] = {}
        for row in CASE_OPTIONS:
            selected = row.keyword in forces
            if row.kind == "term":
                kw[row.field] = selected
            elif row.kind == "term+cloud":
                kw[row.field] = np.asarray(g, dtype=np.float64).reshape(3) if selected else None
            elif row.kind == "entry":
                value = entries.get(row.keyword, row.default)
                kw[row.field] = str(value) if row.values else float(value)
            elif row.kind == "term+entry" and selected:
                if row.field == "elastic":
                    kw["elastic"] = _elasticity_from_case(entries)
                else:
                    n = int(entries["segments"])
                    e = np.asarray(entries[row.keyword], dtype=np.float64).reshape(-1, 3)
                    kw[row.field] = np.broadcast_to(e, (n_fibers, n, 3))
        return cls(**kw)

    def to_case(self, *, where: str = "fiberDefaults") -> dict[str, Any]:
        """Return the case entries of these options (:data:`CASE_OPTIONS`).

        Every model entry is given explicitly (defaults too), so that the case
        means these options whatever its ``fiberDefaults`` hold; the result is
        the ``values`` of :func:`foamfiber.set_parameters`.

        Parameters
        ----------
        where : str
            The dictionary of the entries: ``"fiberDefaults"`` or
            ``"fiberSets.<set>"``.

        Returns
        -------
        dict
            Parameter key to value: ``<where>.forces`` (list of words),
            ``<where>.cD``, ``.rotationalInertia``, ``.solver``,
            ``.tikhonovAlpha``, ``.scheme``, ``.startEnd``; with the terms,
            ``<where>.externalForce`` / ``.externalTorque`` (N vectors [N], [N m])
            and ``<where>.elasticJoints`` (a dict: ``E``, ``G`` [Pa],
            ``dampingTime`` [s], ``moments``, ``equilibrium straight``); with
            gravity ``g`` (the cloud's, [m/s^2]). A term not selected has no
            entry: a case that has ``externalForce``, ``externalTorque`` or
            ``elasticJoints`` without the term is refused by the checker.

        Raises
        ------
        ValueError
            If an option has no case entry: per-fibre external loads that differ
            between fibres, a Young's or shear modulus per joint, or equilibrium
            rotations (give ``equilibrium initial`` or ``curvature`` in the case).

        """
        out: dict[str, Any] = {}
        forces: list[str] = []
        for row in CASE_OPTIONS:
            value = getattr(self, row.field) if "." not in row.field else None
            if row.kind == "term":
                if value:
                    forces.append(row.keyword)
            elif row.kind == "term+cloud":
                if value is not None:
                    forces.append(row.keyword)
                    out[row.cloud_keyword] = tuple(float(x) for x in np.asarray(value))
            elif row.kind == "entry":
                out[f"{where}.{row.keyword}"] = value
            elif row.kind == "term+entry" and value is not None:
                forces.append(row.keyword)
                if isinstance(value, Elasticity):
                    out[f"{where}.{row.keyword}"] = _elasticity_to_case(value)
                else:
                    per_fibre = np.asarray(value, dtype=np.float64)
                    if per_fibre.shape[0] and np.any(per_fibre != per_fibre[:1]):
                        raise ValueError(
                            f"{row.field}: differs between fibres; the case entry "
                            f"{row.keyword} is one per segment, the same for every fibre"
                        )
                    out[f"{where}.{row.keyword}"] = [
                        tuple(float(x) for x in seg) for seg in per_fibre[0]
                    ]
        order = {name: i for i, name in enumerate(FORCE_TERMS)}
        forces.sort(key=order.__getitem__)
        return {f"{where}.forces": forces, **out}


def _elasticity_from_case(entries: Mapping[str, Any]) -> Elasticity:
    """Return the ``elasticJoints`` sub-dictionary of a set as an :class:`Elasticity`."""
    ej = entries["elasticJoints"]

    def get(keyword: str) -> Any:
        return ej.get(keyword, case_keyword(keyword, elastic=True).default)

    equilibrium = None
    if str(get("equilibrium")) == "curvature":
        n = int(entries["segments"])
        lengths = np.broadcast_to(np.asarray(entries["l"], dtype=np.float64).reshape(-1), (n,))
        kappa = np.asarray(ej["curvature"], dtype=np.float64).reshape(3)
        equilibrium = (0.5 * (lengths[:-1] + lengths[1:]))[:, None] * kappa  # (N-1, 3)
    shear = get("G")
    return Elasticity(
        young_modulus=float(ej["E"]),
        shear_modulus=None if shear is None else float(shear),
        damping_time=float(get("dampingTime")),
        equilibrium=equilibrium,
        moments=cast(JointMoments, str(get("moments"))),
    )


def _elasticity_to_case(el: Elasticity) -> dict[str, Any]:
    """Return an :class:`Elasticity` as the ``elasticJoints`` sub-dictionary of a set."""
    e_mod, g_mod = np.asarray(el.young_modulus), np.asarray(el.shear_modulus)
    if e_mod.ndim or g_mod.ndim:
        raise ValueError(
            "elastic: a Young's or shear modulus per joint has no case entry "
            "(elasticJoints.E and G are one value per set)"
        )
    if el.equilibrium is not None:
        raise ValueError(
            "elastic.equilibrium: equilibrium rotations per joint have no case entry; "
            "give elasticJoints.equilibrium initial or curvature in the case"
        )
    return {
        "E": float(e_mod),
        "G": float(g_mod),
        "dampingTime": float(el.damping_time),
        "moments": el.moments,
        "equilibrium": "straight",
    }


@dataclass(frozen=True, kw_only=True, eq=False)
class FiberSet:
    """State and parameters of ``F`` fibres of ``N`` segments each.

    Parameters
    ----------
    r : array_like, shape (F, N, 3)
        Segment centres of mass [m].
    z : array_like, shape (F, N, 3)
        Segment unit axes (start point to end point) [-].
    v : array_like, shape (F, N, 3)
        Segment velocities [m/s].
    w : array_like, shape (F, N, 3)
        Segment angular velocities [1/s].
    d, l, rho : array_like, broadcastable to (F, N)
        Segment diameter [m], length [m] and density [kg/m^3].
    y : array_like, shape (F, N, 3), optional
        Second material axis of each segment, unit and perpendicular to ``z``
        (thesis 2.1; frame ``[y x z, y, z]``), needed by elastic joints
        (docs/model.md section 9). ``None`` (default): no frames; :func:`step`
        with elastic joints then starts from :func:`with_frames`.

    Notes
    -----
    The arrays are stored as read-only float64 copies; :func:`step` returns a
    new instance. Use :func:`make_fibers` or :func:`straight_fibers` to build one
    with defaults.

    """

    r: FloatArray
    z: FloatArray
    v: FloatArray
    w: FloatArray
    d: FloatArray
    l: FloatArray  # noqa: E741
    rho: FloatArray
    y: FloatArray | None = None
    _volume: FloatArray = field(init=False, repr=False)
    _mass: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        r = np.asarray(self.r, dtype=np.float64)
        if r.ndim != 3 or r.shape[-1] != 3:
            raise ValueError(f"r must have shape (F, N, 3), got {r.shape}")
        shape = r.shape
        for name in ("r", "z", "v", "w"):
            object.__setattr__(self, name, _frozen_array(getattr(self, name), shape, name))
        for name in ("d", "l", "rho"):
            object.__setattr__(self, name, _frozen_array(getattr(self, name), shape[:2], name))
        if np.any(~(self.d > 0)) or np.any(~(self.l > 0)) or np.any(~(self.rho >= 0)):
            raise ValueError("d and l must be positive and rho non-negative")
        if self.y is not None:
            object.__setattr__(self, "y", _frozen_array(self.y, shape, "y"))
            zn = self.z / _norm(self.z)[..., None]
            err = np.maximum(np.abs(_dot(self.y, zn)), np.abs(_norm(self.y) - 1.0))
            if not np.all(err <= 1e-8):
                raise ValueError(
                    f"y must be unit and perpendicular to z (to 1e-8), worst {np.max(err)!r}"
                )
        volume = 0.25 * math.pi * self.d * self.d * self.l
        mass = self.rho * volume
        volume.setflags(write=False)
        mass.setflags(write=False)
        object.__setattr__(self, "_volume", volume)
        object.__setattr__(self, "_mass", mass)

    @property
    def n_fibers(self) -> int:
        """Number of fibres ``F``."""
        return int(self.r.shape[0])

    @property
    def n_segments(self) -> int:
        """Number of segments per fibre ``N``."""
        return int(self.r.shape[1])

    @property
    def mass(self) -> FloatArray:
        """Segment masses ``m = rho pi d^2 l / 4`` [kg], shape (F, N)."""
        return self._mass

    @property
    def volume(self) -> FloatArray:
        """Segment volumes ``V = pi d^2 l / 4`` [m^3], shape (F, N)."""
        return self._volume

    @property
    def start_points(self) -> FloatArray:
        """Segment start points ``P = r - l/2 z`` [m], shape (F, N, 3)."""
        return self.r - 0.5 * self.l[..., None] * self.z

    @property
    def end_points(self) -> FloatArray:
        """Segment end points ``E = r + l/2 z`` [m], shape (F, N, 3)."""
        return self.r + 0.5 * self.l[..., None] * self.z

    @classmethod
    def _trusted(
        cls,
        r: FloatArray,
        z: FloatArray,
        v: FloatArray,
        w: FloatArray,
        like: FiberSet,
        y: FloatArray | None = None,
    ) -> FiberSet:
        """Build a state sharing the parameters of ``like`` (fresh float64 arrays only)."""
        new = object.__new__(cls)
        for name, arr in (("r", r), ("z", z), ("v", v), ("w", w)):
            arr.setflags(write=False)
            object.__setattr__(new, name, arr)
        if y is not None:
            y.setflags(write=False)
        object.__setattr__(new, "y", y)
        for name in ("d", "l", "rho", "_volume", "_mass"):
            object.__setattr__(new, name, getattr(like, name))
        return new

    def replace(self, **changes: ArrayLike) -> FiberSet:
        """Return a copy with the given fields replaced (``dataclasses.replace``)."""
        return replace(self, **changes)  # type: ignore[arg-type]


def make_fibers(
    r: ArrayLike,
    z: ArrayLike,
    *,
    d: ArrayLike,
    l: ArrayLike,  # noqa: E741
    rho: ArrayLike,
    v: ArrayLike | None = None,
    w: ArrayLike | None = None,
    y: ArrayLike | None = None,
) -> FiberSet:
    """Build a :class:`FiberSet`, with zero velocities by default.

    Parameters
    ----------
    r, z : array_like, shape (F, N, 3)
        Centres [m] and unit axes [-].
    d, l, rho : array_like, broadcastable to (F, N)
        Diameter [m], length [m], density [kg/m^3].
    v, w : array_like, shape (F, N, 3), optional
        Velocities [m/s] and angular velocities [1/s]; zero if omitted.
    y : array_like, shape (F, N, 3), optional
        Second frame axes [-] (see :class:`FiberSet`); none if omitted.

    Returns
    -------
    FiberSet

    """
    ra = np.asarray(r, dtype=np.float64)
    zero = np.zeros(ra.shape)
    return FiberSet(
        r=ra,
        z=np.asarray(z, dtype=np.float64),
        v=zero if v is None else np.asarray(v, dtype=np.float64),
        w=zero if w is None else np.asarray(w, dtype=np.float64),
        d=np.asarray(d, dtype=np.float64),
        l=np.asarray(l, dtype=np.float64),
        rho=np.asarray(rho, dtype=np.float64),
        y=None if y is None else np.asarray(y, dtype=np.float64),
    )


def with_frames(fibers: FiberSet) -> FiberSet:
    """Return ``fibers`` with untwisted frames (parallel transport along each chain).

    Parameters
    ----------
    fibers : FiberSet
        Any state; its ``y``, if any, is replaced.

    Returns
    -------
    FiberSet
        Same state with ``y`` from :func:`parallel_transport_frames` (docs/model.md
        section 9): the joint rotations are pure bends (no twist).

    """
    zn = fibers.z / _norm(fibers.z)[..., None]
    return fibers.replace(y=parallel_transport_frames(zn))


def straight_fibers(
    centres: ArrayLike,
    directions: ArrayLike,
    n_segments: int,
    *,
    d: ArrayLike,
    l: ArrayLike,  # noqa: E741
    rho: ArrayLike,
    v: ArrayLike | None = None,
) -> FiberSet:
    """Straight fibres of ``n_segments`` equal segments centred at given points.

    Parameters
    ----------
    centres : array_like, shape (F, 3) or (3,)
        Geometric centre of each fibre [m].
    directions : array_like, shape (F, 3) or (3,)
        Fibre direction (normalised here) [-].
    n_segments : int
        Segments per fibre ``N >= 1``.
    d, l, rho : array_like, broadcastable to (F, N)
        Diameter [m], segment length [m], density [kg/m^3]; ``l`` must be the same
        along a fibre for the fibre to be centred (it is chained in any case).
    v : array_like, broadcastable to (F, N, 3), optional
        Initial velocity [m/s] (zero if omitted); angular velocities are zero.

    Returns
    -------
    FiberSet
        With joints coinciding exactly and the mass-weighted centre at ``centres``
        (geometric centre for uniform segments).

    """
    c = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    u = np.atleast_2d(np.asarray(directions, dtype=np.float64))
    n_f = max(c.shape[0], u.shape[0])
    c = np.broadcast_to(c, (n_f, 3))
    u = np.broadcast_to(u / np.linalg.norm(u, axis=-1, keepdims=True), (n_f, 3))
    shape = (n_f, n_segments)
    la = np.broadcast_to(np.asarray(l, dtype=np.float64), shape)
    da = np.broadcast_to(np.asarray(d, dtype=np.float64), shape)
    rhoa = np.broadcast_to(np.asarray(rho, dtype=np.float64), shape)
    z = np.broadcast_to(u[:, None, :], (n_f, n_segments, 3)).copy()
    m = rhoa * da * da * la
    r = _chain(z, la, c, m)
    vv = np.zeros((n_f, n_segments, 3)) if v is None else np.broadcast_to(v, z.shape)
    return make_fibers(r, z, d=da, l=la, rho=rhoa, v=vv)


class FlowAtCentres(NamedTuple):
    """Fluid quantities at the segment centres.

    Attributes
    ----------
    u : ndarray, shape (..., 3)
        Fluid velocity [m/s].
    Omega : ndarray, shape (..., 3)
        Fluid angular velocity ``curl(u)/2`` [1/s].
    E : ndarray, shape (..., 3, 3)
        Strain-rate tensor ``symm(grad u)`` [1/s].

    """

    u: FloatArray
    Omega: FloatArray
    E: FloatArray


@dataclass(frozen=True, eq=False)
class LinearFlow:
    """Linear flow ``u(x) = U0 + G x``.

    Parameters
    ----------
    U0 : array_like, shape (3,)
        Velocity at the origin [m/s].
    G : array_like, shape (3, 3)
        Velocity gradient, ``G[a, b] = du_a/dx_b`` [1/s].

    """

    U0: FloatArray
    G: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self) -> None:
        object.__setattr__(self, "U0", _frozen_array(self.U0, (3,), "U0"))
        object.__setattr__(self, "G", _frozen_array(self.G, (3, 3), "G"))

    @classmethod
    def shear(cls, rate: float, U0: ArrayLike = (0.0, 0.0, 0.0)) -> LinearFlow:
        """Return the simple shear ``u = (rate * y, 0, 0) + U0``, rate in [1/s]."""
        g = np.zeros((3, 3))
        g[0, 1] = rate
        return cls(np.asarray(U0, dtype=np.float64), g)

    @property
    def strain_rate(self) -> FloatArray:
        """``E = (G + G^T)/2`` [1/s], shape (3, 3)."""
        e: FloatArray = 0.5 * (self.G + self.G.T)
        return e

    @property
    def angular_velocity(self) -> FloatArray:
        """``Omega = curl(u)/2 = (G32 - G23, G13 - G31, G21 - G12)/2`` [1/s], shape (3,)."""
        g = self.G
        omega: FloatArray = 0.5 * np.array(
            [g[2, 1] - g[1, 2], g[0, 2] - g[2, 0], g[1, 0] - g[0, 1]]
        )
        return omega

    def at(self, points: ArrayLike) -> FlowAtCentres:
        """Evaluate the flow at points.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Positions [m], e.g. the segment centres ``(F, N, 3)``.

        Returns
        -------
        FlowAtCentres
            ``u (..., 3)`` [m/s], ``Omega (..., 3)`` [1/s], ``E (..., 3, 3)`` [1/s].

        """
        x = np.asarray(points, dtype=np.float64)
        u = self.U0 + x @ self.G.T
        lead = x.shape[:-1]
        return FlowAtCentres(
            u,
            np.broadcast_to(self.angular_velocity, (*lead, 3)).copy(),
            np.broadcast_to(self.strain_rate, (*lead, 3, 3)).copy(),
        )


@dataclass(frozen=True, eq=False)
class StepDiagnostics:
    """Per-step quality measures (docs/model.md section 8).

    Attributes
    ----------
    max_axis_error : float
        ``max ||z_i| - 1|`` over all segments of the new state [-].
    max_joint_gap : float
        ``max |P_{i+1} - E_i| / ((l_i + l_{i+1})/2)`` over all joints of the new state [-].
    max_constraint_residual : float
        Max over joints of ``|v_i + l_i/2 w_i x z_i - v_{i+1} + l_{i+1}/2 w_{i+1} x z_{i+1}|``
        with the solved velocities and the old axes [m/s] (equation (*)).
    reynolds : ndarray, shape (F, N)
        Segment Reynolds numbers ``rho_f d |u - v| / eta = d |u - v| / nu`` with the
        new velocities and the fluid velocity at the old centres [-] (0 if ``nu = 0``).
    joint_forces : ndarray, shape (F, N-1, 3)
        Joint forces ``X_j``, ``j = 1..N-1`` [N].
    max_frame_error : float
        ``max(|y.z|, ||y| - 1|)`` over the segments of the new state [-] (0 without
        frames; section 9).
    joint_moments : ndarray, shape (F, N-1, 3), or None
        Joint moments ``Y_j`` of the step (elastic plus damping, on segment ``j-1``
        as ``+Y_j``) [N m]; ``None`` without elastic joints (section 9).
    solved_velocity : ndarray, shape (F, N, 3), or None
        Velocities from the solve of the step, before the velocity rebuild of
        section 7 (they satisfy the discrete equations of motion and (*) with the
        old axes) [m/s].

    """

    max_axis_error: float
    max_joint_gap: float
    max_constraint_residual: float
    reynolds: FloatArray
    joint_forces: FloatArray
    max_frame_error: float = 0.0
    joint_moments: FloatArray | None = None
    solved_velocity: FloatArray | None = None


class Energies(NamedTuple):
    """Mechanical energies per segment, each of shape (F, N) [J].

    Attributes
    ----------
    translational : ndarray
        ``m |v|^2 / 2`` (4.13).
    rotational : ndarray
        ``w . I w / 2`` with the selected inertia model (4.14).
    gravitational : ndarray
        ``-(m - rho_f V) g . r`` (zero without gravity).
    external : ndarray
        ``-F . r`` of the constant external force (zero without it); this is the
        potential of the pendulum of chapter 4 (4.12, up to a constant).

    """

    translational: FloatArray
    rotational: FloatArray
    gravitational: FloatArray
    external: FloatArray


# --------------------------------------------------------------------------- #
# model pieces
# --------------------------------------------------------------------------- #
def inertia_tensor(fibers: FiberSet, kind: RotationalInertia) -> FloatArray | None:
    """Rotational inertia tensor about the segment centres (B.12, 4.3).

    Parameters
    ----------
    fibers : FiberSet
        State (axes, dimensions, densities).
    kind : {"cylinder", "thinRod", "none"}
        ``cylinder``: ``m(l^2 + 3R^2)/12 (I - zz) + m R^2/2 zz``;
        ``thinRod``: ``m l^2/12 I``; ``none``: no inertia.

    Returns
    -------
    ndarray of shape (F, N, 3, 3) or None
        The tensor [kg m^2], or ``None`` for ``none``.

    """
    m = fibers.mass
    ll = fibers.l * fibers.l
    if kind == "none":
        return None
    if kind == "thinRod":
        return (m * ll / 12.0)[..., None, None] * _EYE
    if kind == "cylinder":
        z = fibers.z
        r2 = 0.25 * fibers.d * fibers.d
        i_perp = m * (ll + 3.0 * r2) / 12.0
        i_ax = 0.5 * m * r2
        return i_perp[..., None, None] * _EYE + (i_ax - i_perp)[..., None, None] * _outer(z, z)
    raise ValueError(f"unknown rotational inertia {kind!r}")


def joint_gaps(fibers: FiberSet) -> FloatArray:
    """Joint gaps ``|P_{i+1} - E_i|`` [m], shape (F, N-1)."""
    return cast(
        FloatArray,
        np.linalg.norm(fibers.start_points[:, 1:] - fibers.end_points[:, :-1], axis=-1),
    )


def _mass_average(m: FloatArray, x: FloatArray) -> FloatArray:
    """Mass-weighted mean over the segments of each fibre, shape (F, 3)."""
    return cast(FloatArray, (m[:, None, :] @ x)[:, 0, :] / m.sum(axis=1)[:, None])


def _chain(z: FloatArray, l: FloatArray, c: FloatArray, m: FloatArray) -> FloatArray:  # noqa: E741
    """Centres of a chain with axes ``z`` whose mass-weighted centre is ``c`` (section 7)."""
    half = 0.5 * l[..., None] * z
    q = np.zeros(z.shape)
    np.cumsum(half[:, :-1] + half[:, 1:], axis=1, out=q[:, 1:])
    return q + (c - _mass_average(m, q))[:, None, :]


def _joint_velocities(w: FloatArray, z: FloatArray, l: FloatArray) -> FloatArray:  # noqa: E741
    """Velocities of a rigidly jointed chain relative to segment 0 (section 7, step 4).

    ``p_0 = 0``, ``p_{i+1} = p_i + (l_i/2) w_i x z_i + (l_{i+1}/2) w_{i+1} x z_{i+1}``:
    the joints move together when every segment has velocity ``v_0 + p_i``;
    shape ``(F, N, 3)`` [m/s].
    """
    hw = 0.5 * l[..., None] * np.cross(w, z)
    p = np.zeros(z.shape)
    np.cumsum(hw[:, :-1] + hw[:, 1:], axis=1, out=p[:, 1:])
    return p


def _thomas(q: FloatArray, s: FloatArray, t: FloatArray, rhs: FloatArray) -> FloatArray:
    """Block-tridiagonal solve, batched over fibres (docs/model.md section 6).

    Row ``k = 0..J-1`` (joint ``j = k+1``) reads
    ``q[:, k] X[k-1] + s[:, k] X[k] + t[:, k] X[k+1] = rhs[:, k]``.
    """
    n_j = s.shape[1]
    sp = [s[:, 0]]
    vp = [rhs[:, 0]]
    for k in range(1, n_j):
        # L = Q_k S'_{k-1}^{-1}  <=>  S'_{k-1}^T L^T = Q_k^T
        lmat = np.swapaxes(
            np.linalg.solve(np.swapaxes(sp[k - 1], -1, -2), np.swapaxes(q[:, k], -1, -2)), -1, -2
        )
        sp.append(s[:, k] - lmat @ t[:, k - 1])
        vp.append(rhs[:, k] - _matvec(lmat, vp[k - 1]))
    x = np.empty_like(rhs)
    x[:, n_j - 1] = _solve(sp[n_j - 1], vp[n_j - 1])
    for k in range(n_j - 2, -1, -1):
        x[:, k] = _solve(sp[k], vp[k] - _matvec(t[:, k], x[:, k + 1]))
    return x


def _tikhonov(
    q: FloatArray, s: FloatArray, t: FloatArray, rhs: FloatArray, alpha_rel: float
) -> FloatArray:
    """Tikhonov-regularised dense solve ``(A^T A + alpha^2 I) x = A^T V`` (appendix C)."""
    n_f, n_j = s.shape[:2]
    n = 3 * n_j
    a = np.zeros((n_f, n, n))
    for k in range(n_j):
        a[:, 3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = s[:, k]
        if k > 0:
            a[:, 3 * k : 3 * k + 3, 3 * k - 3 : 3 * k] = q[:, k]
        if k < n_j - 1:
            a[:, 3 * k : 3 * k + 3, 3 * k + 3 : 3 * k + 6] = t[:, k]
    alpha = alpha_rel * np.max(np.abs(a), axis=(1, 2))
    at = np.swapaxes(a, 1, 2)
    normal = at @ a + (alpha * alpha)[:, None, None] * np.eye(n)
    x = _solve(normal, _matvec(at, rhs.reshape(n_f, n)))
    return x.reshape(n_f, n_j, 3)


FlowSampler = Callable[[FloatArray], FlowAtCentres]

#: ``scheme="extrapolated"``: largest difference [rad] between the two estimates,
#: ``|z_a - z_b|`` and ``dt |w_a - w_b|``, that is extrapolated (docs/model.md 7.1)
EXTRAPOLATION_LIMIT = 0.1


def step(
    fibers: FiberSet,
    flow_at_centres: tuple[ArrayLike, ArrayLike, ArrayLike],
    dt: float,
    options: Options,
    fluid: Fluid,
    *,
    sample: FlowSampler | None = None,
) -> tuple[FiberSet, StepDiagnostics]:
    """Advance all fibres by one time step (docs/model.md sections 4-8).

    Parameters
    ----------
    fibers : FiberSet
        State at step ``n-1``.
    flow_at_centres : (u, Omega, E)
        Fluid velocity ``(F, N, 3)`` [m/s], angular velocity ``(F, N, 3)`` [1/s]
        and strain rate ``(F, N, 3, 3)`` [1/s] at the current segment centres
        (e.g. ``LinearFlow.at(fibers.r)``).
    dt : float
        Time step [s].
    options : Options
        Selected terms, inertia, solver, scheme.
    fluid : Fluid
        Fluid density and viscosity.
    sample : callable, optional
        ``sample(points)`` gives the flow at points ``(F, N, 3)`` [m] as a
        :class:`FlowAtCentres` (e.g. ``LinearFlow.at``). Used by
        ``scheme="extrapolated"`` only, for the flow at the centres after the
        first half step; without it that flow is the first-order Taylor
        expansion of ``flow_at_centres`` about the old centres,
        ``u + (E + W) (r_half - r)``, ``W a = Omega x a``, with ``Omega`` and
        ``E`` unchanged (exact in linear flows; docs/model.md section 7.1).

    Returns
    -------
    new : FiberSet
        State at step ``n``.
    diagnostics : StepDiagnostics
        Axis-norm error, joint gap, constraint residual, Reynolds numbers, joint forces.

    Raises
    ------
    ValueError
        On bad shapes, ``dt <= 0``, or (with a drag term) a segment with
        ``l/d < exp(1.24**2)``.

    """
    if options.scheme == "extrapolated":
        return _step_extrapolated(fibers, flow_at_centres, dt, options, fluid, sample)
    return _step_single(fibers, flow_at_centres, dt, options, fluid)


def _step_single(
    fibers: FiberSet,
    flow_at_centres: tuple[ArrayLike, ArrayLike, ArrayLike],
    dt: float,
    options: Options,
    fluid: Fluid,
) -> tuple[FiberSet, StepDiagnostics]:
    """One step of the first-order scheme (``projected``, or ``thesis``); see :func:`step`.

    ``scheme="extrapolated"`` is stepped here as ``projected``.
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    n_f, n_s = fibers.n_fibers, fibers.n_segments
    shape = (n_f, n_s, 3)
    u = np.asarray(flow_at_centres[0], dtype=np.float64)
    om = np.asarray(flow_at_centres[1], dtype=np.float64)
    e_rate = np.asarray(flow_at_centres[2], dtype=np.float64)
    if u.shape != shape or om.shape != shape or e_rate.shape != (*shape, 3):
        raise ValueError(
            f"flow_at_centres shapes {u.shape}, {om.shape}, {e_rate.shape}; "
            f"expected {shape}, {shape}, {(*shape, 3)}"
        )
    r, z, v0, w0 = fibers.r, fibers.z, fibers.v, fibers.w
    d, l = fibers.d, fibers.l  # noqa: E741
    m = fibers.mass
    drag = options.viscous_drag or options.dynamic_drag
    zmat = _cross_matrix(z)  # Z a = z x a
    zz = _outer(z, z) if (drag or options.rotational_inertia == "cylinder") else None

    # ---- body forces (section 4) ----------------------------------------------
    body = None
    if options.gravity is not None:
        body = (m - fluid.rho_f * fibers.volume)[..., None] * options.gravity
    if options.external_force is not None:
        ext = options.external_force
        if ext.shape != shape:
            raise ValueError(f"external_force has shape {ext.shape}, expected {shape}")
        body = ext if body is None else body + ext

    # ---- hydrodynamic resistance (section 4) ----------------------------------
    a_res = None  # translational resistance A (F, N, 3, 3) [kg/s]
    c_res = None  # rotational resistance C [kg m^2/s]
    torque_e = None  # strain-rate torques T^E [N m]
    ez_cross = None  # z x (E z) [1/s]
    if drag:
        check_cox_validity(l / d)
        if options.strain_torque:
            ez_cross = _matvec(zmat, _matvec(e_rate, z))
    if options.viscous_drag:
        assert zz is not None
        rf = segment_resistance(l, d)
        ka = 3.0 * math.pi * fluid.eta * l
        kc = math.pi * fluid.eta * l**3
        if options.correlation_drag:
            # finite-Re drag (section 14): A = c_n I + (c_t - c_n) zz, C_perp and
            # T^E times f_n = c_n / (3 pi eta l Y^A)
            c_n, c_t, f_n = finite_re_factors(
                u - v0,
                z,
                d=d,
                l=l,
                nu=fluid.nu,
                eta=fluid.eta,
                stokes_normal=ka * rf.YA,
                stokes_tangential=ka * rf.YA + ka * (rf.XA - rf.YA),
            )
            c_perp = f_n * (kc * rf.YC)
            c_par = kc * rf.YC + kc * (rf.XC - rf.YC)
            a_res = c_n[..., None, None] * _EYE + (c_t - c_n)[..., None, None] * zz
            c_res = c_perp[..., None, None] * _EYE + (c_par - c_perp)[..., None, None] * zz
            if ez_cross is not None:
                torque_e = (f_n * (kc * rf.YH))[..., None] * ez_cross
        else:
            a_res = (ka * rf.YA)[..., None, None] * _EYE + (ka * (rf.XA - rf.YA))[
                ..., None, None
            ] * zz
            c_res = (kc * rf.YC)[..., None, None] * _EYE + (kc * (rf.XC - rf.YC))[
                ..., None, None
            ] * zz
            if ez_cross is not None:
                torque_e = (kc * rf.YH)[..., None] * ez_cross
    if options.dynamic_drag:
        assert zz is not None
        p_perp = _EYE - zz
        v_perp = _norm(_matvec(p_perp, u - v0))
        k_ai = 0.5 * options.c_d * fluid.rho_f * d * l * v_perp
        k_ci = options.c_d * fluid.rho_f * d * l**3 * v_perp / 24.0
        a_i = k_ai[..., None, None] * p_perp
        c_i = k_ci[..., None, None] * p_perp
        a_res = a_i if a_res is None else a_res + a_i
        c_res = c_i if c_res is None else c_res + c_i
        if ez_cross is not None:
            t_i = k_ci[..., None] * ez_cross
            torque_e = t_i if torque_e is None else torque_e + t_i

    # ---- translational equation (2.18): v = s + P (X_{i+1} - X_i) -------------
    m_dt = m / dt
    rhs_t = m_dt[..., None] * v0
    if body is not None:
        rhs_t = rhs_t + body
    if a_res is None:
        p_mob = (1.0 / m_dt)[..., None, None] * _EYE
    else:
        rhs_t = rhs_t + _matvec(a_res, u)
        p_mob = cast(FloatArray, np.linalg.inv(m_dt[..., None, None] * _EYE + a_res))
    s_vel = _matvec(p_mob, rhs_t)

    # ---- rotational equation (2.20): w = b + (l/2) K^-1 Z (X_{i+1} + X_i) -----
    mat_k = None
    rhs_r = None
    if options.rotational_inertia == "thinRod":
        i_dt = m * l * l / (12.0 * dt)
        rhs_r = i_dt[..., None] * w0
        mat_k = i_dt[..., None, None] * _EYE
    elif options.rotational_inertia == "cylinder":
        assert zz is not None
        r2 = 0.25 * d * d
        i_perp = m * (l * l + 3.0 * r2) / 12.0
        i_dt = (i_perp / dt)[..., None, None] * _EYE + ((0.5 * m * r2 - i_perp) / dt)[
            ..., None, None
        ] * zz
        rhs_r = _matvec(i_dt, w0)
        c_dot = m * (3.0 * r2 - l * l) / 12.0
        wxz = -_matvec(zmat, w0)
        # One-dyad gyroscopic tensor (docs/model.md section 5): Idot . w_n =
        # m(3R^2 - l^2)/12 (w_{n-1} x z)(z . w_n), equal to w x (I w) at w_n = w_{n-1},
        # without the axial row of B.15 that makes the step unstable
        mat_k = i_dt + c_dot[..., None, None] * _outer(wxz, z)
    if c_res is not None:
        mat_k = c_res if mat_k is None else mat_k + c_res
        t_c = _matvec(c_res, om)
        rhs_r = t_c if rhs_r is None else rhs_r + t_c
    if torque_e is not None:
        rhs_r = torque_e if rhs_r is None else rhs_r + torque_e
    if options.external_torque is not None:
        ext_t = options.external_torque
        if ext_t.shape != shape:
            raise ValueError(f"external_torque has shape {ext_t.shape}, expected {shape}")
        rhs_r = ext_t if rhs_r is None else rhs_r + ext_t
    if mat_k is None or rhs_r is None:  # pragma: no cover - excluded by Options
        raise ValueError("rotational equation is empty: select an inertia or viscous drag")
    if options.coupled:
        return _step_coupled(fibers, dt, options, fluid, u, zmat, p_mob, s_vel, mat_k, rhs_r)
    if options.rotational_inertia == "thinRod" and c_res is None:
        k_inv = (1.0 / mat_k[..., 0, 0])[..., None, None] * _EYE
    else:
        k_inv = cast(FloatArray, np.linalg.inv(mat_k))
    b_ang = _matvec(k_inv, rhs_r)

    # ---- joint forces (section 6) ---------------------------------------------
    half_l = 0.5 * l
    if n_s > 1:
        kz = k_inv @ zmat
        r_mob = (half_l * half_l)[..., None, None] * (zmat @ kz)
        h = half_l[..., None] * _matvec(zmat, b_ang)
        pm, pp = p_mob[:, :-1], p_mob[:, 1:]
        rm, rp = r_mob[:, :-1], r_mob[:, 1:]
        q_blk = -(pm + rm)
        s_blk = pm - rm + pp - rp
        t_blk = -(pp + rp)
        v_rhs = (s_vel[:, 1:] + h[:, 1:]) - (s_vel[:, :-1] - h[:, :-1])
        if options.solver == "direct":
            x_joint = _thomas(q_blk, s_blk, t_blk, v_rhs)
        else:
            x_joint = _tikhonov(q_blk, s_blk, t_blk, v_rhs, options.tikhonov_alpha)
        x_all = np.zeros((n_f, n_s + 1, 3))
        x_all[:, 1:-1] = x_joint
        x_next, x_prev = x_all[:, 1:], x_all[:, :-1]
        v_new = s_vel + _matvec(p_mob, x_next - x_prev)
        w_new = b_ang + half_l[..., None] * _matvec(kz, x_next + x_prev)
        # residual of (*) with the old axes: w x z = -Z w
        zw = half_l[..., None] * _matvec(zmat, w_new)
        res = (v_new[:, :-1] - zw[:, :-1]) - (v_new[:, 1:] + zw[:, 1:])
        residual = float(np.max(_norm(res)))
    else:
        x_joint = np.zeros((n_f, 0, 3))
        v_new, w_new = s_vel, b_ang
        residual = 0.0

    v_solved = v_new
    # ---- positions and orientations (section 7) -------------------------------
    if options.scheme != "thesis":
        # Rodrigues with k = w/|w|, a = |w| dt, written with sin(a)/|w| = dt sinc(a)
        # and (1 - cos a)/|w|^2 = dt^2/2 sinc(a/2)^2 (no division, exact at w = 0)
        angle = _norm(w_new) * dt
        c1 = np.cos(angle)[..., None]
        c2 = (dt * np.sinc(angle / math.pi))[..., None]
        c3 = (0.5 * dt * dt * np.sinc(angle / (2.0 * math.pi)) ** 2)[..., None]
        z_new = c1 * z - c2 * _matvec(zmat, w_new) + (c3 * _dot(w_new, z)[..., None]) * w_new
        z_new = z_new / _norm(z_new)[..., None]
        c_new = _mass_average(m, r + dt * v_new)
        r_new = _chain(z_new, l, c_new, m)
        # velocity rebuild: the joints move together with the new axes, the
        # centre-of-mass velocity is kept
        p = _joint_velocities(w_new, z_new, l)
        v_new = p + (_mass_average(m, v_new) - _mass_average(m, p))[:, None, :]
        y_new = None
        if fibers.y is not None:  # the frame turns with the axis (section 9)
            y = fibers.y
            y_new = c1 * y + c2 * np.cross(w_new, y) + (c3 * _dot(w_new, y)[..., None]) * w_new
            y_new = orthonormalised(y_new, z_new)
    else:
        r_new = r + dt * v_new
        z_new = z - dt * _matvec(zmat, w_new)
        y_new = None if fibers.y is None else fibers.y + dt * np.cross(w_new, fibers.y)

    new = FiberSet._trusted(r_new, z_new, v_new, w_new, fibers, y_new)

    axis_err, gap, reynolds = _invariants(r_new, z_new, half_l, d, u, v0, fluid)
    return new, StepDiagnostics(
        axis_err, gap, residual, reynolds, x_joint, _frame_error(y_new, z_new),
        solved_velocity=v_solved,
    )


def _invariants(
    r: FloatArray,
    z: FloatArray,
    half_l: FloatArray,
    d: FloatArray,
    u: FloatArray,
    v0: FloatArray,
    fluid: Fluid,
) -> tuple[float, float, FloatArray]:
    """Diagnostics of section 8 after a step.

    Returns ``max ||z| - 1|``, the largest joint gap over the mean segment length,
    and the segment Reynolds numbers (F, N) with the velocity ``v0`` the drag
    tensors of the step were evaluated with (0 without fluid).
    """
    axis_err = float(np.max(np.abs(_norm(z) - 1.0)))
    gap = 0.0
    if z.shape[1] > 1:
        half = half_l[..., None] * z
        gaps = _norm((r[:, 1:] - half[:, 1:]) - (r[:, :-1] + half[:, :-1]))
        gap = float(np.max(gaps / (half_l[:, :-1] + half_l[:, 1:])))
    if fluid.nu > 0.0:
        reynolds = d * _norm(u - v0) / fluid.nu
    else:  # no fluid
        reynolds = np.zeros(d.shape)
    return axis_err, gap, reynolds


def _frame_error(y: FloatArray | None, z: FloatArray) -> float:
    """``max(|y.z|, ||y| - 1|)`` (0 without frames)."""
    if y is None:
        return 0.0
    return float(max(np.max(np.abs(_dot(y, z))), np.max(np.abs(_norm(y) - 1.0))))


def _anchored_chain(z: FloatArray, l: FloatArray, first: FloatArray) -> FloatArray:  # noqa: E741
    """Centres of a chain with axes ``z`` whose first centre is ``first`` (F, 3)."""
    half = 0.5 * l[..., None] * z
    q = np.zeros(z.shape)
    np.cumsum(half[:, :-1] + half[:, 1:], axis=1, out=q[:, 1:])
    return q + first[:, None, :]


def _step_coupled(
    fibers: FiberSet,
    dt: float,
    options: Options,
    fluid: Fluid,
    u: FloatArray,
    zmat: FloatArray,
    p_mob: FloatArray,
    s_vel: FloatArray,
    mat_k: FloatArray,
    rhs_r: FloatArray,
) -> tuple[FiberSet, StepDiagnostics]:
    """Advance with elastic joints and/or a fixed start end (docs/model.md section 9).

    Unknowns per fibre: ``p_i = (X_i, w_i)``, ``i = 0..N-1`` (``X_0`` the anchor
    reaction, ``X_N = 0``), in a block-tridiagonal system with 6x6 blocks; the
    velocities follow as ``v_i = s_i + P_i (X_{i+1} - X_i)``.
    """
    n_f, n_s = fibers.n_fibers, fibers.n_segments
    r, z, v0, w0 = fibers.r, fibers.z, fibers.v, fibers.w
    d, l = fibers.d, fibers.l  # noqa: E741
    half_l = 0.5 * l
    start = options.start_end
    el = options.elastic

    # ---- frames and joint moments at n-1 (sections 9.1-9.4) ------------------
    y = fibers.y
    if el is not None and y is None:
        y = parallel_transport_frames(z / _norm(z)[..., None])
    b_full = np.zeros((n_f, n_s + 1, 3, 3))  # B_j, zero at j = 0 and j = N
    y_full = np.zeros((n_f, n_s + 1, 3))  # Y_j^0 (explicit part of the moment)
    b_mat = None
    if el is not None and n_s > 1 and y is not None:
        joints = elastic_joint_state(y, z, d, l, el)
        y_full[:, 1:-1] = joints.moment
        if el.moments == "implicit":
            b_mat = (dt + el.damping_time) * joints.tangent
            b_full[:, 1:-1] = b_mat
        elif el.damping_time > 0.0:
            y_full[:, 1:-1] += el.damping_time * _matvec(joints.tangent, w0[:, 1:] - w0[:, :-1])

    # ---- block-tridiagonal system in p_i = (X_i, w_i) (sections 9.5-9.6) ------
    p = p_mob.copy()
    s = s_vel.copy()
    if start == "clamped":  # segment 0 does not move
        p[:, 0] = 0.0
        s[:, 0] = 0.0
    hz = half_l[..., None, None] * zmat
    a_blk = np.zeros((n_f, n_s, 6, 6))
    d_blk = np.zeros((n_f, n_s, 6, 6))
    c_blk = np.zeros((n_f, n_s, 6, 6))
    rhs = np.zeros((n_f, n_s, 6))
    # constraint rows of joint i (velocity of E_{i-1} = velocity of P_i):
    # -P_{i-1} X_{i-1} - h_{i-1} Z_{i-1} w_{i-1} + (P_{i-1} + P_i) X_i - h_i Z_i w_i
    #   - P_i X_{i+1} = s_i - s_{i-1}
    d_blk[:, 1:, 0:3, 0:3] = p[:, :-1] + p[:, 1:]
    d_blk[:, :, 0:3, 3:6] = -hz
    a_blk[:, 1:, 0:3, 0:3] = -p[:, :-1]
    a_blk[:, 1:, 0:3, 3:6] = -hz[:, :-1]
    c_blk[:, :-1, 0:3, 0:3] = -p[:, :-1]
    rhs[:, 1:, 0:3] = s[:, 1:] - s[:, :-1]
    # rotational rows of segment i:
    # -B_i w_{i-1} - h_i Z_i X_i + (K_i + B_i + B_{i+1}) w_i - h_i Z_i X_{i+1}
    #   - B_{i+1} w_{i+1} = rhs_i + Y0_{i+1} - Y0_i
    d_blk[:, :, 3:6, 0:3] = -hz
    d_blk[:, :, 3:6, 3:6] = mat_k + b_full[:, :-1] + b_full[:, 1:]
    a_blk[:, 1:, 3:6, 3:6] = -b_full[:, 1:-1]
    c_blk[:, :-1, 3:6, 0:3] = -hz[:, :-1]
    c_blk[:, :-1, 3:6, 3:6] = -b_full[:, 1:-1]
    rhs[:, :, 3:6] = rhs_r + y_full[:, 1:] - y_full[:, :-1]
    # the start point (row 0 of the constraint): a fixed segment -1 for "pinned"
    if start == "pinned":  # P_0 X_0 - h_0 Z_0 w_0 - P_0 X_1 = s_0
        d_blk[:, 0, 0:3, 0:3] = p[:, 0]
        rhs[:, 0, 0:3] = s[:, 0]
    else:  # X_0 = 0
        d_blk[:, 0, 0:3, 3:6] = 0.0
        d_blk[:, 0, 0:3, 0:3] = _EYE
        d_blk[:, 0, 3:6, 0:3] = 0.0
        c_blk[:, 0, 0:3, :] = 0.0
    if start == "clamped":  # w_0 = 0
        d_blk[:, 0, 3:6, :] = 0.0
        d_blk[:, 0, 3:6, 3:6] = _EYE
        c_blk[:, 0, 3:6, :] = 0.0
        rhs[:, 0, 3:6] = 0.0
    sol = _thomas(a_blk, d_blk, c_blk, rhs)
    x_all = np.zeros((n_f, n_s + 1, 3))
    x_all[:, :-1] = sol[..., 0:3]
    w_new = sol[..., 3:6].copy()
    v_new = s + _matvec(p, x_all[:, 1:] - x_all[:, :-1])
    if start == "free":
        x_all[:, 0] = 0.0

    # residual of (*) with the old axes, and of the fixed start point
    zw = half_l[..., None] * _matvec(zmat, w_new)  # -(l/2) w x z
    res = (v_new[:, :-1] - zw[:, :-1]) - (v_new[:, 1:] + zw[:, 1:])
    residual = float(np.max(_norm(res))) if n_s > 1 else 0.0
    if start != "free":
        residual = max(residual, float(np.max(_norm(v_new[:, 0] + zw[:, 0]))))
    moments = None
    if el is not None and n_s > 1:
        moments = y_full[:, 1:-1].copy()
        if b_mat is not None:
            moments += _matvec(b_mat, w_new[:, 1:] - w_new[:, :-1])

    # ---- exact rotation of the frames, chain rebuilt (sections 7 and 9.7) -----
    angle = _norm(w_new) * dt
    c1 = np.cos(angle)[..., None]
    c2 = (dt * np.sinc(angle / math.pi))[..., None]
    c3 = (0.5 * dt * dt * np.sinc(angle / (2.0 * math.pi)) ** 2)[..., None]
    z_new = c1 * z - c2 * _matvec(zmat, w_new) + (c3 * _dot(w_new, z)[..., None]) * w_new
    z_new = z_new / _norm(z_new)[..., None]
    y_new = None
    if y is not None:
        y_new = c1 * y + c2 * np.cross(w_new, y) + (c3 * _dot(w_new, y)[..., None]) * w_new
        y_new = orthonormalised(y_new, z_new)
    if start == "clamped":
        z_new[:, 0] = z[:, 0]
        if y_new is not None and y is not None:
            y_new[:, 0] = y[:, 0]
    # Velocities rebuilt with the new axes (section 7, step 4)
    v_solved = v_new
    p = _joint_velocities(w_new, z_new, l)
    if start == "free":
        m = fibers.mass
        r_new = _chain(z_new, l, _mass_average(m, r + dt * v_new), m)
        v_new = p + (_mass_average(m, v_new) - _mass_average(m, p))[:, None, :]
    elif start == "pinned":  # the start point P_0 stays
        anchor = r[:, 0] - half_l[:, 0, None] * z[:, 0]
        r_new = _anchored_chain(z_new, l, anchor + half_l[:, 0, None] * z_new[:, 0])
        # P_0 at rest: v_0 = (l_0/2) w_0 x z_0
        v_new = p + (0.5 * l[:, 0, None] * np.cross(w_new[:, 0], z_new[:, 0]))[:, None, :]
    else:  # clamped: segment 0 stays, to the last bit
        r_new = _anchored_chain(z_new, l, r[:, 0])
        v_new = p + v_new[:, 0, None, :]
    new = FiberSet._trusted(r_new, z_new, v_new, w_new, fibers, y_new)

    axis_err, gap, reynolds = _invariants(r_new, z_new, half_l, d, u, v0, fluid)
    return new, StepDiagnostics(
        axis_err,
        gap,
        residual,
        reynolds,
        x_all[:, 1:-1].copy(),
        _frame_error(y_new, z_new),
        moments,
        v_solved,
    )


def _taylor_flow(
    flow: tuple[FloatArray, FloatArray, FloatArray], dr: FloatArray
) -> FlowAtCentres:
    """Flow at the moved centres ``r + dr`` to first order (docs/model.md 7.1).

    ``u + E dr + Omega x dr`` (``(E + W) dr``, ``W a = Omega x a``), ``Omega`` and
    ``E`` unchanged; exact in a linear flow. Shapes as :class:`FlowAtCentres`.
    """
    u, om, e_rate = flow
    return FlowAtCentres(u + _matvec(e_rate, dr) + np.cross(om, dr), om, e_rate)


def _step_extrapolated(
    fibers: FiberSet,
    flow_at_centres: tuple[ArrayLike, ArrayLike, ArrayLike],
    dt: float,
    options: Options,
    fluid: Fluid,
    sample: FlowSampler | None,
) -> tuple[FiberSet, StepDiagnostics]:
    """Second-order step: Richardson extrapolation of the projected step (section 7.1).

    ``a`` = two projected half steps (the second with the flow at the centres
    after the first), ``b`` = one projected full step, both from ``fibers``;
    ``2 a - b`` for the angular velocities, the axes (then normalised), the
    frames (then orthonormalised), the centre of mass and its velocity (free
    start); the chain and its velocities are rebuilt from the combined axes
    and angular velocities as in section 7 (from ``P_0`` pinned, segment 0
    kept clamped). Joint forces and moments: ``2 X_a - X_b`` with ``X_a`` of
    the second half step. Reynolds numbers: those of the old state. A fibre for
    which ``|z_a - z_b|`` or ``dt |w_a - w_b|`` exceeds ``EXTRAPOLATION_LIMIT`` at
    a segment (the step does not resolve its rotation) takes ``a``.
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    u0 = np.asarray(flow_at_centres[0], dtype=np.float64)
    om0 = np.asarray(flow_at_centres[1], dtype=np.float64)
    e0 = np.asarray(flow_at_centres[2], dtype=np.float64)
    flow0 = (u0, om0, e0)
    half = 0.5 * dt
    a1, d1 = _step_single(fibers, flow0, half, options, fluid)
    flow_mid = _taylor_flow(flow0, a1.r - fibers.r) if sample is None else sample(a1.r)
    a, da = _step_single(a1, flow_mid, half, options, fluid)
    b, db = _step_single(fibers, flow0, dt, options, fluid)

    l = fibers.l  # noqa: E741
    m = fibers.mass
    half_l = 0.5 * l
    start = options.start_end
    w_new = 2.0 * a.w - b.w
    z_new = 2.0 * a.z - b.z
    z_new = z_new / _norm(z_new)[..., None]
    y_new = None
    if a.y is not None and b.y is not None:
        y_new = orthonormalised(2.0 * a.y - b.y, z_new)
    if start == "clamped":  # segment 0 stays, to the last bit
        z_new[:, 0] = fibers.z[:, 0]
        if y_new is not None and fibers.y is not None:
            y_new[:, 0] = fibers.y[:, 0]
    p = _joint_velocities(w_new, z_new, l)
    if start == "free":
        c_new = 2.0 * _mass_average(m, a.r) - _mass_average(m, b.r)
        r_new = _chain(z_new, l, c_new, m)
        v_bar = 2.0 * _mass_average(m, a.v) - _mass_average(m, b.v)
        v_new = p + (v_bar - _mass_average(m, p))[:, None, :]
    elif start == "pinned":  # the start point P_0 stays, at rest
        anchor = fibers.r[:, 0] - half_l[:, 0, None] * fibers.z[:, 0]
        r_new = _anchored_chain(z_new, l, anchor + half_l[:, 0, None] * z_new[:, 0])
        v_new = p + (half_l[:, 0, None] * np.cross(w_new[:, 0], z_new[:, 0]))[:, None, :]
    else:
        r_new = _anchored_chain(z_new, l, fibers.r[:, 0])
        v_new = p + (2.0 * a.v[:, 0] - b.v[:, 0])[:, None, :]
    moments = None
    if da.joint_moments is not None and db.joint_moments is not None:
        moments = 2.0 * da.joint_moments - db.joint_moments
    solved = None
    if da.solved_velocity is not None and db.solved_velocity is not None:
        solved = 2.0 * da.solved_velocity - db.solved_velocity
    forces = 2.0 * da.joint_forces - db.joint_forces

    # Safeguard, per fibre: a step that does not resolve the rotation keeps a
    # (the two half steps)
    gap_f = np.maximum(np.max(_norm(a.z - b.z), axis=1), dt * np.max(_norm(a.w - b.w), axis=1))
    keep = ~(gap_f <= EXTRAPOLATION_LIMIT)
    if keep.any():
        r_new[keep], z_new[keep], v_new[keep], w_new[keep] = (
            a.r[keep], a.z[keep], a.v[keep], a.w[keep]
        )
        if y_new is not None and a.y is not None:
            y_new[keep] = a.y[keep]
        forces[keep] = da.joint_forces[keep]
        if moments is not None and da.joint_moments is not None:
            moments[keep] = da.joint_moments[keep]
        if solved is not None and da.solved_velocity is not None:
            solved[keep] = da.solved_velocity[keep]
    new = FiberSet._trusted(r_new, z_new, v_new, w_new, fibers, y_new)

    axis_err, gap, reynolds = _invariants(
        r_new, z_new, half_l, fibers.d, u0, fibers.v, fluid
    )
    residual = max(
        d1.max_constraint_residual, da.max_constraint_residual, db.max_constraint_residual
    )
    return new, StepDiagnostics(
        axis_err,
        gap,
        residual,
        reynolds,
        forces,
        _frame_error(y_new, z_new),
        moments,
        solved,
    )


def run(
    fibers: FiberSet,
    flow: LinearFlow,
    dt: float,
    n_steps: int,
    options: Options,
    fluid: Fluid,
    *,
    callback: Callable[[int, FiberSet, StepDiagnostics], None] | None = None,
) -> tuple[FiberSet, list[StepDiagnostics]]:
    """Advance ``n_steps`` steps in a linear flow evaluated at the current centres.

    Parameters
    ----------
    fibers : FiberSet
        Initial state.
    flow : LinearFlow
        Imposed flow, evaluated at ``fibers.r`` before every step.
    dt : float
        Time step [s].
    n_steps : int
        Number of steps.
    options : Options
        Model options.
    fluid : Fluid
        Fluid properties.
    callback : callable, optional
        Called as ``callback(k, state, diagnostics)`` after step ``k = 1..n_steps``.

    Returns
    -------
    final : FiberSet
        State after ``n_steps`` steps.
    diagnostics : list of StepDiagnostics
        One entry per step.

    """
    state = fibers
    history: list[StepDiagnostics] = []
    for k in range(1, n_steps + 1):
        state, diag = step(state, flow.at(state.r), dt, options, fluid, sample=flow.at)
        history.append(diag)
        if callback is not None:
            callback(k, state, diag)
    return state, history


def energies(fibers: FiberSet, options: Options, fluid: Fluid) -> Energies:
    """Kinetic and potential energies per segment.

    Parameters
    ----------
    fibers : FiberSet
        State.
    options : Options
        Supplies the inertia model, gravity and external force.
    fluid : Fluid
        Supplies the fluid density for buoyancy.

    Returns
    -------
    Energies
        ``translational, rotational, gravitational, external``, each (F, N) [J].

    """
    m = fibers.mass
    e_t = 0.5 * m * _dot(fibers.v, fibers.v)
    inertia = inertia_tensor(fibers, options.rotational_inertia)
    if inertia is None:
        e_r = np.zeros(m.shape)
    else:
        e_r = 0.5 * _dot(fibers.w, _matvec(inertia, fibers.w))
    if options.gravity is None:
        e_g = np.zeros(m.shape)
    else:
        e_g = -(m - fluid.rho_f * fibers.volume) * (fibers.r @ options.gravity)
    if options.external_force is None:
        e_x = np.zeros(m.shape)
    else:
        e_x = -_dot(options.external_force, fibers.r)
    return Energies(e_t, e_r, e_g, e_x)


def relative_rotations(fibers: FiberSet) -> FloatArray:
    """Rotation vectors of the joints, ``theta_j = log(R_{j-1}^T R_j)`` (section 9).

    Parameters
    ----------
    fibers : FiberSet
        State with frames (``fibers.y``; untwisted frames from :func:`with_frames`
        are used if it has none).

    Returns
    -------
    ndarray, shape (F, N-1, 3)
        ``theta_j`` in the material frame of segment ``j-1`` [rad]; pass it as
        ``Elasticity(equilibrium=...)`` to make the current shape the equilibrium.

    """
    fib = fibers if fibers.y is not None else with_frames(fibers)
    assert fib.y is not None
    state = elastic_joint_state(fib.y, fib.z, fib.d, fib.l, Elasticity(young_modulus=0.0))
    return state.theta


def elastic_energy(fibers: FiberSet, options: Options) -> FloatArray:
    """Elastic energy of the joints, ``1/2 dtheta^T K dtheta`` (section 9).

    Parameters
    ----------
    fibers : FiberSet
        State with frames (untwisted frames from :func:`with_frames` if it has none).
    options : Options
        Supplies ``options.elastic``.

    Returns
    -------
    ndarray, shape (F, N-1)
        Energy per joint [J] (zeros without elastic joints).

    """
    n_f, n_s = fibers.n_fibers, fibers.n_segments
    if options.elastic is None or n_s < 2:
        return np.zeros((n_f, max(n_s - 1, 0)))
    fib = fibers if fibers.y is not None else with_frames(fibers)
    assert fib.y is not None
    return elastic_joint_state(fib.y, fib.z, fib.d, fib.l, options.elastic).energy
