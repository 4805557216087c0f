"""Fibre sets as numpy arrays, at one time and at every time, with derived quantities.

:class:`FiberSetState` (one time), :class:`FiberSetSeries` and :class:`Results`
(every time), :func:`assemble_series`.

The data classes that :mod:`foamfiber._results` fills from the solver's files
(and :mod:`foamfiber._refcase` from the reference run); nothing here reads a
file. ``F`` is the union of the fibre identifiers over the times; a fibre
absent at a time (removed, escaped) is NaN there, ``status`` -1, ``present``
False (python/README.md, "Results"). SI units, angles in radians.
"""

from __future__ import annotations

from collections.abc import ItemsView, Iterator, KeysView, Sequence, ValuesView
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CONTACT_FIELDS",
    "OPTIONAL_FIELDS",
    "REQUIRED_FIELDS",
    "FiberSetSeries",
    "FiberSetState",
    "Results",
    "assemble_series",
]

#: Lagrangian fields read for every set, by :class:`FiberSetState` attribute
#: (the others are read from them: ``setId``, ``fiberId``, ``segmentId``, ``status``)
REQUIRED_FIELDS: tuple[str, ...] = (
    "centre",
    "axis",
    "U",
    "omega",
    "jointForce",
    "setId",
    "fiberId",
    "segmentId",
    "status",
    "d",
    "l",
    "Re",
)


#: Lagrangian fields written for sets with elastic joints only, and the
#: :class:`FiberSetState` attribute each is read into
OPTIONAL_FIELDS: dict[str, str] = {
    "y": "frame_y",
    "jointMoment": "joint_moment",
    "theta0": "theta0",
    "anchorForce": "anchor_force",
}


#: The contact outputs (``output { fields (...); }``, docs/model.md 12.5), read
#: into :class:`FiberSetState` and :class:`FiberSetSeries`, and the attribute
#: each is read into
CONTACT_FIELDS: dict[str, str] = {
    "contacts": "contacts",
    "contactsSelf": "contacts_self",
    "contactForce": "contact_force",
    "contactFibers": "contact_fibers",
}


#: Per-segment vector attributes of :class:`FiberSetState` and :class:`FiberSetSeries`
_SEGMENT_VECTORS = ("centre", "axis", "velocity", "omega", "joint_force")


def _segment_ends(
    centre: NDArray[np.float64], axis: NDArray[np.float64], length: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    half = 0.5 * length[:, None] * axis
    return centre - half, centre + half


def _joints(start: NDArray[np.float64], end: NDArray[np.float64]) -> NDArray[np.float64]:
    inner = 0.5 * (end[..., :-1, :] + start[..., 1:, :])
    return np.concatenate([start[..., :1, :], inner, end[..., -1:, :]], axis=-2)


def _joint_gaps(start: NDArray[np.float64], end: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.linalg.norm(start[..., 1:, :] - end[..., :-1, :], axis=-1))


@dataclass(frozen=True, repr=False)
class FiberSetState:
    """State of one fibre set at one time (``F`` fibres of ``N`` segments).

    Attributes
    ----------
    name : str
        Set name (its keyword in ``fiberSets``).
    fiber_id, status : ndarray of int, shape (F,)
        Fibre identifiers; 0 free, 1 stuck at a wall.
    centre, axis : ndarray, shape (F, N, 3)
        Segment centres of mass [m]; unit axes, start to end point [-].
    velocity, omega : ndarray, shape (F, N, 3)
        Segment velocities [m/s] (field ``U``); angular velocities [1/s].
    joint_force : ndarray, shape (F, N, 3)
        Connectivity force at each segment's end point [N] (zero on the last).
    reynolds : ndarray, shape (F, N)
        Segment Reynolds number of the last step [-].
    d, length : ndarray, shape (N,)
        Segment diameters and lengths [m].
    frame_y : ndarray, shape (F, N, 3), or None
        Second frame axis ``y`` of each segment (docs/model.md 9.1) [-].
    joint_moment : ndarray, shape (F, N, 3), or None
        Elastic moment ``Y_j`` of joint ``j`` (``+Y_j`` on segment ``j-1``,
        ``-Y_j`` on ``j``), stored on segment ``j``, zero on 0 [N m].
    theta0 : ndarray, shape (F, N, 3), or None
        Equilibrium rotation ``theta0_j`` in the frame of segment ``j-1``
        (``equilibrium initial``), stored on segment ``j`` [rad].
    anchor_force : ndarray, shape (F, N, 3), or None
        Reaction ``X_0`` at a pinned start, on segment 0 [N].
    contacts, contacts_self : ndarray of int, shape (F, N), or None
        Contacts of each segment in the last step with segments of other fibres
        and of its own fibre (output fields ``contacts``, ``contactsSelf``;
        docs/model.md 12.5).
    contact_force : ndarray, shape (F, N, 3), or None
        Summed contact force on each segment in the last step [N]
        (``contactForce``).
    contact_fibers : ndarray of int, shape (F,), or None
        Other fibres each fibre touches (``contactFibers``).
    n_removed, n_escaped : int
        Fibres removed at walls and escaped through open boundaries up to
        this time (``nRemoved``, ``nEscaped`` of the state dictionary).
    patch_counts : dict of str to dict of str to int, or None
        With ``patchInteraction`` (docs/model.md section 11): per patch, the
        fibres that ``escaped``, were ``removed``, ``stuck`` or made a
        ``rebound`` there up to this time (``patches`` of the set's state).

    The optional fields are None when not written (sets without elastic joints).

    """

    name: str
    fiber_id: NDArray[np.int64]
    status: NDArray[np.int64]
    centre: NDArray[np.float64]
    axis: NDArray[np.float64]
    velocity: NDArray[np.float64]
    omega: NDArray[np.float64]
    joint_force: NDArray[np.float64]
    reynolds: NDArray[np.float64]
    d: NDArray[np.float64]
    length: NDArray[np.float64]
    frame_y: NDArray[np.float64] | None = None
    joint_moment: NDArray[np.float64] | None = None
    theta0: NDArray[np.float64] | None = None
    anchor_force: NDArray[np.float64] | None = None
    n_removed: int = 0
    n_escaped: int = 0
    patch_counts: dict[str, dict[str, int]] | None = None
    # int64 counts, float64 forces (typed Any: the readers pass the optional
    # blocks by keyword)
    contacts: NDArray[Any] | None = None
    contacts_self: NDArray[Any] | None = None
    contact_force: NDArray[Any] | None = None
    contact_fibers: NDArray[Any] | None = None

    def __repr__(self) -> str:
        """Name and shapes (no array values)."""
        extra = [a for a in OPTIONAL_FIELDS.values() if getattr(self, a) is not None]
        return (
            f"FiberSetState('{self.name}', {self.n_fibers} fibres x {self.n_segments} "
            f"segments; (F, N, 3): {', '.join([*_SEGMENT_VECTORS, *extra])}; "
            f"(F, N): reynolds)"
        )

    @property
    def n_fibers(self) -> int:
        """Number of fibres ``F``."""
        return int(self.centre.shape[0])

    @property
    def n_segments(self) -> int:
        """Segments per fibre ``N``."""
        return int(self.centre.shape[1])

    def joints(self) -> NDArray[np.float64]:
        """Joint points along each fibre [m], ``(F, N + 1, 3)`` (:meth:`FiberSetSeries.joints`)."""
        return _joints(*self.segment_ends())

    def segment_ends(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Start and end point of every segment, ``r -/+ l z / 2`` [m], each ``(F, N, 3)``."""
        return _segment_ends(self.centre, self.axis, self.length)

    def joint_gaps(self) -> NDArray[np.float64]:
        """Joint gaps ``|P_{i+1} - E_i|`` [m], shape ``(F, N - 1)``."""
        return _joint_gaps(*self.segment_ends())

    def end_to_end(self) -> NDArray[np.float64]:
        """End-to-end length of each fibre [m], shape ``(F,)``."""
        j = self.joints()
        return np.asarray(np.linalg.norm(j[:, -1] - j[:, 0], axis=-1))


@dataclass(frozen=True, eq=False, repr=False)
class FiberSetSeries:
    """State of one fibre set at every written time, with derived quantities.

    ``T`` written times, ``F`` fibres (every one present at some time), ``N``
    segments. The per-segment arrays are those of :class:`FiberSetState` with
    a leading time axis, NaN where a fibre is absent.

    Attributes
    ----------
    name : str
        Set name.
    times : ndarray, shape (T,)
        Written times [s]; ``time_names`` the folder names.
    fiber_id : ndarray of int, shape (F,)
        Fibre identifiers, sorted.
    present : ndarray of bool, shape (T, F)
        Whether fibre ``f`` exists at time ``t``.
    status : ndarray of int, shape (T, F)
        0 free, 1 stuck, -1 absent.
    centre, axis, velocity, omega, joint_force : ndarray, shape (T, F, N, 3)
        [m], [-], [m/s], [1/s], [N] (joint force and ``reynolds`` zero at the
        initial state).
    reynolds : ndarray, shape (T, F, N)
        Segment Reynolds number ``d |u - v| / nu`` [-].
    d, length : ndarray, shape (N,)
        Segment diameters and lengths [m].
    rho : ndarray, shape (N,), or None
        Segment densities [kg/m^3] (from ``constant/fiberCloudProperties``).
    rho_fluid : float or None
        Fluid density [kg/m^3] (buoyancy).
    gravity : ndarray, shape (3,), or None
        [m/s^2] when the set selects ``gravity``.
    rotational_inertia : str
        The set's inertia model (``cylinder``, ``thinRod``, ``none``).
    frame_y, joint_moment, theta0, anchor_force : ndarray, shape (T, F, N, 3), or None
        As in :class:`FiberSetState`; None unless written at every time.
    n_removed, n_escaped : ndarray of int, shape (T,), or None
        The counters of :class:`FiberSetState` at each time.
    contacts, contacts_self : ndarray, shape (T, F, N), or None
        The contact counts of :class:`FiberSetState` (float, NaN where a fibre is
        absent); None unless written at every time (docs/model.md 12.5).
    contact_force : ndarray, shape (T, F, N, 3), or None
        Summed contact force on each segment [N].
    contact_fibers : ndarray, shape (T, F), or None
        Other fibres each fibre touches (float, NaN where absent).

    """

    name: str
    times: NDArray[np.float64]
    time_names: tuple[str, ...]
    fiber_id: NDArray[np.int64]
    present: NDArray[np.bool_]
    status: NDArray[np.int64]
    centre: NDArray[np.float64]
    axis: NDArray[np.float64]
    velocity: NDArray[np.float64]
    omega: NDArray[np.float64]
    joint_force: NDArray[np.float64]
    reynolds: NDArray[np.float64]
    d: NDArray[np.float64]
    length: NDArray[np.float64]
    rho: NDArray[np.float64] | None = None
    rho_fluid: float | None = None
    gravity: NDArray[np.float64] | None = None
    rotational_inertia: str = "cylinder"
    frame_y: NDArray[np.float64] | None = None
    joint_moment: NDArray[np.float64] | None = None
    theta0: NDArray[np.float64] | None = None
    anchor_force: NDArray[np.float64] | None = None
    n_removed: NDArray[np.int64] | None = None
    n_escaped: NDArray[np.int64] | None = None
    contacts: NDArray[np.float64] | None = None
    contacts_self: NDArray[np.float64] | None = None
    contact_force: NDArray[np.float64] | None = None
    contact_fibers: NDArray[np.float64] | None = None

    def __repr__(self) -> str:
        """Name, times and shapes (no array values)."""
        t = self.times
        span = f"{t[0]:g} .. {t[-1]:g} s" if t.size else "none"
        extra = [a for a in OPTIONAL_FIELDS.values() if getattr(self, a) is not None]
        return (
            f"FiberSetSeries('{self.name}', {t.size} times {span}, {self.n_fibers} fibres "
            f"x {self.n_segments} segments; (T, F, N, 3): "
            f"{', '.join([*_SEGMENT_VECTORS, *extra])}; (T, F, N): reynolds)"
        )

    @property
    def n_times(self) -> int:
        """Number of written times ``T``."""
        return int(self.times.shape[0])

    @property
    def n_fibers(self) -> int:
        """Number of fibres ``F`` (present at any time)."""
        return int(self.fiber_id.shape[0])

    @property
    def n_segments(self) -> int:
        """Segments per fibre ``N``."""
        return int(self.d.shape[0])

    @property
    def volume(self) -> NDArray[np.float64]:
        """Segment volumes ``pi d^2 l / 4`` [m^3], shape ``(N,)``."""
        return np.pi * self.d * self.d * self.length / 4.0

    @property
    def mass(self) -> NDArray[np.float64]:
        """Segment masses ``rho pi d^2 l / 4`` [kg], shape ``(N,)``.

        Raises
        ------
        ValueError
            If the densities are unknown.

        """
        if self.rho is None:
            raise ValueError(
                f"fibre set {self.name}: densities unknown (no constant/fiberCloudProperties)"
            )
        return self.rho * self.volume

    @property
    def contour_length(self) -> float:
        """Length of a fibre along its segments, ``sum l`` [m]."""
        return float(self.length.sum())

    def state(self, index: int) -> FiberSetState:
        """Return the state at time index ``index``, present fibres only."""
        sel = self.present[index]
        per_segment = (*_SEGMENT_VECTORS, "reynolds", "status", *OPTIONAL_FIELDS.values())
        at: dict[str, Any] = {
            a: None if (v := getattr(self, a)) is None else v[index, sel] for a in per_segment
        }
        counts: dict[str, Any] = {}
        for attr in CONTACT_FIELDS.values():
            v = getattr(self, attr)
            if v is not None:
                at_t = v[index, sel]
                counts[attr] = at_t if attr == "contact_force" else at_t.astype(np.int64)
        return FiberSetState(
            name=self.name,
            fiber_id=self.fiber_id[sel],
            d=self.d,
            length=self.length,
            n_removed=0 if self.n_removed is None else int(self.n_removed[index]),
            n_escaped=0 if self.n_escaped is None else int(self.n_escaped[index]),
            **at,
            **counts,
        )

    def _ends(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return _segment_ends(self.centre, self.axis, self.length)

    def joints(self) -> NDArray[np.float64]:
        """Points along each fibre [m], shape ``(T, F, N + 1, 3)``.

        Point 0 is the start of segment 0, point ``N`` the end of segment
        ``N-1``, inner points the mid-points of the end of segment ``i-1`` and
        the start of segment ``i``.
        """
        return _joints(*self._ends())

    def joint_gaps(self) -> NDArray[np.float64]:
        """Joint gaps ``|P_{i+1} - E_i|`` [m], shape ``(T, F, N - 1)``."""
        return _joint_gaps(*self._ends())

    def end_to_end_vector(self) -> NDArray[np.float64]:
        """Vector from the start of segment 0 to the end of segment ``N-1`` [m], ``(T, F, 3)``."""
        start, end = self._ends()
        return end[..., -1, :] - start[..., 0, :]

    def end_to_end(self) -> NDArray[np.float64]:
        """End-to-end length of each fibre [m], shape ``(T, F)``."""
        return np.asarray(np.linalg.norm(self.end_to_end_vector(), axis=-1))

    def orientation_angle(self) -> NDArray[np.float64]:
        """Angle of the end-to-end vector in the xy plane [rad], shape ``(T, F)``.

        ``atan2(e_y, e_x)`` in ``(-pi, pi]``, measured from the x axis towards y
        (a rotation of the fibre about z). Use ``numpy.unwrap(a, axis=0)`` to
        follow a tumbling fibre through more than half a turn.
        """
        e = self.end_to_end_vector()
        return np.arctan2(e[..., 1], e[..., 0])

    def orientation_tensor(self) -> NDArray[np.float64]:
        """Second-order orientation tensor of the set, ``A = <p p>`` [-], shape ``(T, 3, 3)``.

        ``p`` is the unit end-to-end vector of a fibre, ``<>`` the mean over the
        fibres present at each time (NaN where none is). ``A`` is symmetric with
        trace 1; ``A_xx`` is the mean ``cos^2`` of the angle to x (1: every fibre
        along x, 1/3 each for an isotropic 3D set, 1/2 each of ``A_xx``, ``A_yy``
        for an isotropic set in the xy plane). The tensor of Advani and Tucker
        (J. Rheol. 31, 1987), here of the end-to-end direction of a chain.
        """
        e = self.end_to_end_vector()
        n = np.linalg.norm(e, axis=-1, keepdims=True)
        ok = self.present & (n[..., 0] > 0)
        p = np.where(ok[..., None], e / np.where(n > 0, n, 1.0), 0.0)
        count = ok.sum(axis=1)
        pp = np.einsum("tfi,tfj->tij", p, p)
        with np.errstate(invalid="ignore", divide="ignore"):
            out = pp / count[:, None, None]
        return np.where(count[:, None, None] > 0, out, np.nan)

    def mean_axis(self) -> NDArray[np.float64]:
        """Length-weighted mean segment axis, normalised [-], shape ``(T, F, 3)``.

        The direction of the fibre as a whole (for a straight fibre its axis,
        for a zigzag fibre the direction it extends in).
        """
        a = (self.length[:, None] * self.axis).sum(axis=-2)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.asarray(a / np.linalg.norm(a, axis=-1, keepdims=True))

    def translational_energy(self) -> NDArray[np.float64]:
        """Return the translational kinetic energy per fibre [J], shape ``(T, F)``.

        ``sum_i m_i |v_i|^2 / 2``.
        """
        v2 = np.einsum("tfna,tfna->tfn", self.velocity, self.velocity)
        return np.asarray(0.5 * (self.mass * v2).sum(axis=-1))

    def rotational_energy(self) -> NDArray[np.float64]:
        """Return the rotational kinetic energy per fibre [J], shape ``(T, F)``.

        ``sum_i w_i . I_i w_i / 2``.

        With the set's inertia model (docs/model.md section 5): ``cylinder``
        ``I = m(l^2 + 3R^2)/12 (I - zz) + m R^2/2 zz``, ``R = d/2`` (the default),
        ``thinRod`` ``I = m l^2/12``, ``none`` zero.
        """
        m = self.mass
        w2 = np.einsum("tfna,tfna->tfn", self.omega, self.omega)
        if self.rotational_inertia == "none":
            return np.where(self.present, 0.0, np.nan)
        if self.rotational_inertia == "thinRod":
            return np.asarray(0.5 * (m * self.length**2 / 12.0 * w2).sum(axis=-1))
        r2 = 0.25 * self.d * self.d
        i_perp = m * (self.length**2 + 3.0 * r2) / 12.0
        i_ax = 0.5 * m * r2
        wz = np.einsum("tfna,tfna->tfn", self.omega, self.axis)
        return np.asarray(0.5 * (i_perp * w2 + (i_ax - i_perp) * wz * wz).sum(axis=-1))

    def kinetic_energy(self) -> NDArray[np.float64]:
        """Return the translational plus rotational kinetic energy per fibre [J], ``(T, F)``."""
        return self.translational_energy() + self.rotational_energy()

    def potential_energy(self) -> NDArray[np.float64]:
        """Return the gravitational potential energy per fibre [J], shape ``(T, F)``.

        ``-sum_i (m_i - rho_f V_i) g . r_i`` (buoyancy included, zero at the
        origin), zero when the set does not select ``gravity``.
        """
        if self.gravity is None:
            return np.where(self.present, 0.0, np.nan)
        rho_f = self.rho_fluid or 0.0
        weight = self.mass - rho_f * self.volume
        return np.asarray(-(weight * (self.centre @ self.gravity)).sum(axis=-1))


@dataclass(frozen=True, eq=False, repr=False)
class Results:
    """Fibre results of a case at every written time.

    Attributes
    ----------
    case : Path
        The case folder.
    times : ndarray, shape (T,)
        Written times [s]; ``time_names`` the folder names.
    sets : dict of str to FiberSetSeries
        One per fibre set, in the order of ``fiberSets``.

    """

    case: Path
    times: NDArray[np.float64]
    time_names: tuple[str, ...]
    sets: dict[str, FiberSetSeries]

    def __getitem__(self, name: str) -> FiberSetSeries:
        """Return the series of fibre set ``name``."""
        try:
            return self.sets[name]
        except KeyError:
            raise KeyError(f"no fibre set '{name}' (sets: {', '.join(self.sets)})") from None

    def __iter__(self) -> Iterator[FiberSetSeries]:
        """Iterate over the fibre sets' series (:meth:`keys` gives their names)."""
        return iter(self.sets.values())

    def __len__(self) -> int:
        """Return the number of fibre sets."""
        return len(self.sets)

    def __contains__(self, name: object) -> bool:
        """Whether a fibre set of that name is in the results."""
        return name in self.sets

    def keys(self) -> KeysView[str]:
        """Names of the fibre sets, in the order of ``fiberSets``."""
        return self.sets.keys()

    def values(self) -> ValuesView[FiberSetSeries]:
        """Series of the fibre sets, in the order of ``fiberSets``."""
        return self.sets.values()

    def items(self) -> ItemsView[str, FiberSetSeries]:
        """(name, series) of the fibre sets, in the order of ``fiberSets``."""
        return self.sets.items()

    def __repr__(self) -> str:
        """Case, times, and per set its shape and fields (no array values)."""
        t = self.times
        span = f"{t[0]:g} .. {t[-1]:g} s" if t.size else "none"
        sets = ", ".join(f"{s.name} (F={s.n_fibers}, N={s.n_segments})" for s in self)
        return (
            f"Results(case='{self.case}', {t.size} times {span}, sets: {sets or 'none'}; "
            f"per set (T, F, N, 3): {', '.join(_SEGMENT_VECTORS)}; "
            f"(T, F, N): reynolds; (T, F): present, status)"
        )


def assemble_series(
    name: str,
    time_names: Sequence[str],
    states: Sequence[FiberSetState],
    **metadata: Any,
) -> FiberSetSeries:
    """Stack the states of one fibre set at several times into a series.

    Parameters
    ----------
    name
        Set name.
    time_names
        Time folder names, ``T`` of them.
    states
        The state at each time.
    **metadata
        ``rho``, ``rho_fluid``, ``gravity``, ``rotational_inertia`` of
        :class:`FiberSetSeries`.

    Returns
    -------
    FiberSetSeries
        Fibres by sorted identifier, NaN-padded where absent.

    """
    ids = np.unique(np.concatenate([s.fiber_id for s in states] or [np.zeros(0, np.int64)]))
    with_fibres = [s for s in states if s.n_fibers]
    first = with_fibres[0] if with_fibres else None
    n_seg = first.n_segments if first else 0
    n_t, n_f = len(states), ids.size
    present = np.zeros((n_t, n_f), bool)
    status = np.full((n_t, n_f), -1, np.int64)
    # per-segment arrays, NaN where absent; optional ones where every state with fibres has them
    arrays: dict[str, Any] = {a: np.full((n_t, n_f, n_seg, 3), np.nan) for a in _SEGMENT_VECTORS}
    arrays["reynolds"] = np.full((n_t, n_f, n_seg), np.nan)
    for attr in OPTIONAL_FIELDS.values():
        if with_fibres and all(getattr(s, attr) is not None for s in with_fibres):
            arrays[attr] = np.full((n_t, n_f, n_seg, 3), np.nan)
    # the contact outputs (12.5): (T, F, N), (T, F, N, 3) for the force, (T, F) per fibre
    contact_shape = {
        "contacts": (n_seg,),
        "contacts_self": (n_seg,),
        "contact_force": (n_seg, 3),
        "contact_fibers": (),
    }
    contact: dict[str, Any] = {}
    for attr, shape in contact_shape.items():
        if with_fibres and all(getattr(s, attr) is not None for s in with_fibres):
            contact[attr] = np.full((n_t, n_f, *shape), np.nan)
    for k, s in enumerate(states):
        if not s.n_fibers:
            continue
        idx = np.searchsorted(ids, s.fiber_id)
        present[k, idx] = True
        status[k, idx] = s.status
        for attr, arr in (*arrays.items(), *contact.items()):
            arr[k, idx] = getattr(s, attr)
    per_segment: dict[str, Any] = {
        a: arrays.get(a) for a in (*_SEGMENT_VECTORS, "reynolds", *OPTIONAL_FIELDS.values())
    }
    rho = metadata.get("rho")
    if rho is not None and np.shape(rho) != (n_seg,):
        rho = None
    return FiberSetSeries(
        name=name,
        times=np.array([float(t) for t in time_names]),
        time_names=tuple(time_names),
        fiber_id=ids.astype(np.int64),
        present=present,
        status=status,
        d=np.asarray(first.d if first else np.zeros(0), dtype=float),
        length=np.asarray(first.length if first else np.zeros(0), dtype=float),
        rho=None if rho is None else np.asarray(rho, dtype=float),
        rho_fluid=metadata.get("rho_fluid"),
        gravity=metadata.get("gravity"),
        rotational_inertia=str(metadata.get("rotational_inertia", "cylinder")),
        n_removed=np.array([st.n_removed for st in states], dtype=np.int64),
        n_escaped=np.array([st.n_escaped for st in states], dtype=np.int64),
        **per_segment,
        **contact,
    )

