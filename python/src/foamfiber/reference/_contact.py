"""Contact geometry of fibre segments: capsule gaps, brute-force contacts, excluded volume.

The specification of ``docs/model.md`` section 12.1-12.2 in numpy, written independently
of the C++ core (``src/fiberCloud/fiberMath/contact``): the C++ solves the clamped
closest-point problem by Ericson's case analysis and searches a uniform grid; here the
minimum is taken over the interior stationary point and the four edges of the parameter
square, and every pair is tried (O(n^2), for small tests).

Each segment is a capsule (spherocylinder) of length ``l`` and diameter ``d`` about its
axis segment ``[r - (l/2) z, r + (l/2) z]``; the gap of two segments is the closest
distance of their axis segments minus ``(d_a + d_b)/2``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ContactLaw",
    "capsule_excluded_volume",
    "closest_parameters",
    "contact_forces",
    "contacts_brute_force",
    "segment_distance",
    "segment_triangle_closest",
]

FloatArray = NDArray[np.float64]


def _clamp01(x: FloatArray) -> FloatArray:
    return np.clip(x, 0.0, 1.0)


def segment_distance(a0: ArrayLike, a1: ArrayLike, b0: ArrayLike, b1: ArrayLike) -> FloatArray:
    """Closest distance of the segments ``[a0, a1]`` and ``[b0, b1]``.

    Parameters
    ----------
    a0, a1, b0, b1 : array_like of shape (..., 3)
        End points [m]; broadcast against each other.

    Returns
    -------
    ndarray of shape (...)
        ``min over s, t in [0, 1] of |a0 + s (a1 - a0) - b0 - t (b1 - b0)|`` [m]: the
        smallest of the interior stationary point (where it lies inside the square)
        and the four edges ``s = 0, s = 1, t = 0, t = 1`` (on each edge the other
        parameter is the clamped projection, exact for a convex quadratic).

    """
    a0_, a1_, b0_, b1_ = (np.asarray(x, dtype=float) for x in (a0, a1, b0, b1))
    da = a1_ - a0_
    db = b1_ - b0_
    r = a0_ - b0_
    aa = np.einsum("...i,...i", da, da)
    ee = np.einsum("...i,...i", db, db)
    bb = np.einsum("...i,...i", da, db)
    cc = np.einsum("...i,...i", da, r)
    ff = np.einsum("...i,...i", db, r)

    def dist(s: FloatArray, t: FloatArray) -> FloatArray:
        v = r + s[..., None] * da - t[..., None] * db
        out: FloatArray = np.sqrt(np.einsum("...i,...i", v, v))
        return out

    def t_of(s: FloatArray) -> FloatArray:
        out: FloatArray = np.where(ee > 0, _clamp01((bb * s + ff) / ee), 0.0)
        return out

    def s_of(t: FloatArray) -> FloatArray:
        out: FloatArray = np.where(aa > 0, _clamp01((bb * t - cc) / aa), 0.0)
        return out

    with np.errstate(divide="ignore", invalid="ignore"):
        # edges: s fixed -> t = clamp((B s + F)/E); t fixed -> s = clamp((B t - C)/A)
        zero = np.zeros_like(aa)
        one = np.ones_like(aa)
        cand = [
            dist(zero, t_of(zero)),
            dist(one, t_of(one)),
            dist(s_of(zero), zero),
            dist(s_of(one), one),
        ]
        # interior stationary point of |r + s da - t db|^2 (a 2x2 linear system)
        den = aa * ee - bb * bb
        s_in = (bb * ff - cc * ee) / den
        t_in = (aa * ff - bb * cc) / den
        inside = (den > 1e-14 * aa * ee) & (s_in >= 0) & (s_in <= 1) & (t_in >= 0) & (t_in <= 1)
        d_in = np.where(inside, dist(np.where(inside, s_in, 0), np.where(inside, t_in, 0)), np.inf)
    out: FloatArray = np.minimum.reduce([*cand, d_in])
    return out


def contacts_brute_force(
    r: ArrayLike,
    z: ArrayLike,
    length: ArrayLike,
    d: ArrayLike,
    fibre: ArrayLike,
    index: ArrayLike,
    contact_range: float,
) -> tuple[NDArray[np.int64], FloatArray]:
    """Every pair of segments whose capsule gap is below ``contact_range`` (O(n^2)).

    Parameters
    ----------
    r, z : array_like of shape (n, 3)
        Segment centres [m] and unit axes.
    length, d : array_like of shape (n,)
        Segment lengths and diameters [m].
    fibre, index : array_like of shape (n,)
        The fibre of each segment and its index in the fibre: segments of one fibre
        less than two apart (neighbours at a joint) are never in contact.
    contact_range : float
        Gap below which a pair counts [m] (0: overlapping capsules only).

    Returns
    -------
    pairs : ndarray of shape (m, 2)
        The pairs ``a < b``, sorted.
    gaps : ndarray of shape (m,)
        Their gaps [m] (negative: overlap).

    """
    r_ = np.asarray(r, dtype=float)
    z_ = np.asarray(z, dtype=float)
    half = 0.5 * np.asarray(length, dtype=float)
    d_ = np.asarray(d, dtype=float)
    fib = np.asarray(fibre)
    idx = np.asarray(index)
    n = len(r_)
    a, b = np.triu_indices(n, k=1)
    keep = ~((fib[a] == fib[b]) & (np.abs(idx[a] - idx[b]) < 2))
    a, b = a[keep], b[keep]
    e0 = r_ - half[:, None] * z_
    e1 = r_ + half[:, None] * z_
    gap = segment_distance(e0[a], e1[a], e0[b], e1[b]) - 0.5 * (d_[a] + d_[b])
    sel = gap < contact_range
    return np.stack([a[sel], b[sel]], axis=1).astype(np.int64), gap[sel]


def capsule_excluded_volume(length: float, d: float) -> float:
    """Orientation-averaged excluded volume of two equal capsules (Onsager 1949).

    Parameters
    ----------
    length : float
        Cylinder length ``L`` of the capsule [m] (the axis segment; hemispherical caps
        of diameter ``d`` beyond it).
    d : float
        Diameter [m].

    Returns
    -------
    float
        ``<V_ex> = (pi/2) d L^2 + 2 pi d^2 L + (4 pi/3) d^3`` [m^3]: two capsules of
        isotropic independent orientations overlap (axis distance < d) when the centre
        of one lies in a volume ``<V_ex>`` about the other (Onsager's
        ``2 L^2 d |sin gamma| + 2 pi d^2 L + (4 pi/3) d^3`` with
        ``<|sin gamma|> = pi/4``). At random placement of number density ``n`` the
        number of capsules one overlaps is Poisson of mean ``n <V_ex>``.

    """
    return (math.pi / 2) * d * length**2 + 2 * math.pi * d**2 * length + (4 * math.pi / 3) * d**3


def closest_parameters(
    a0: ArrayLike, a1: ArrayLike, b0: ArrayLike, b1: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Parameters of the closest points of two segments, and their distance.

    Parameters
    ----------
    a0, a1, b0, b1 : array_like of shape (..., 3)
        End points [m].

    Returns
    -------
    s, t, distance : ndarray of shape (...)
        ``p = a0 + s (a1 - a0)``, ``q = b0 + t (b1 - b0)`` closest, ``s, t`` in [0, 1];
        the candidate of least distance among the interior stationary point and the
        four edges (unique where the segments are not parallel). Parallel segments
        (``sin^2`` of their angle below 1e-12): ``s`` at the middle of the overlap of
        b's projection on a with [0, 1] (or a's end nearest to it) and ``t`` the clamped
        projection of that point, as docs/model.md 12.1 specifies.

    """
    a0_, a1_, b0_, b1_ = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (a0, a1, b0, b1))
    da, db, r = a1_ - a0_, b1_ - b0_, a0_ - b0_
    aa = np.einsum("...i,...i", da, da)
    ee = np.einsum("...i,...i", db, db)
    bb = np.einsum("...i,...i", da, db)
    cc = np.einsum("...i,...i", da, r)
    ff = np.einsum("...i,...i", db, r)

    def dist(s: FloatArray, t: FloatArray) -> FloatArray:
        v = r + s[..., None] * da - t[..., None] * db
        out: FloatArray = np.sqrt(np.einsum("...i,...i", v, v))
        return out

    with np.errstate(divide="ignore", invalid="ignore"):
        zero, one = np.zeros_like(aa), np.ones_like(aa)
        t0 = np.where(ee > 0, _clamp01(ff / ee), 0.0)
        t1 = np.where(ee > 0, _clamp01((bb + ff) / ee), 0.0)
        s0 = np.where(aa > 0, _clamp01(-cc / aa), 0.0)
        s1 = np.where(aa > 0, _clamp01((bb - cc) / aa), 0.0)
        den = aa * ee - bb * bb
        s_in = np.where(den > 0, (bb * ff - cc * ee) / den, -1.0)
        t_in = np.where(den > 0, (aa * ff - bb * cc) / den, -1.0)
        inside = (s_in >= 0) & (s_in <= 1) & (t_in >= 0) & (t_in <= 1)
        ss = np.stack([zero, one, s0, s1, np.where(inside, s_in, 0.0)])
        tt = np.stack([t0, t1, zero, one, np.where(inside, t_in, 0.0)])
        dd = np.stack([dist(ss[k], tt[k]) for k in range(5)])
        dd[4] = np.where(inside, dd[4], np.inf)
        k = np.argmin(dd, axis=0)
        s = np.take_along_axis(ss, k[None], 0)[0]
        t = np.take_along_axis(tt, k[None], 0)[0]
        # parallel: the middle of the overlap
        par = (aa > 0) & (ee > 0) & ~(den > 1e-12 * aa * ee)
        if par.any():
            p0 = -cc / aa
            p1 = np.einsum("...i,...i", b1_ - a0_, da) / aa
            lo = np.maximum(0.0, np.minimum(p0, p1))
            hi = np.minimum(1.0, np.maximum(p0, p1))
            sp = np.where(lo <= hi, 0.5 * (lo + hi), np.where(np.maximum(p0, p1) < 0, 0.0, 1.0))
            pt = a0_ + sp[..., None] * da
            tp = _clamp01(np.einsum("...i,...i", pt - b0_, db) / ee)
            s = np.where(par, sp, s)
            t = np.where(par, tp, t)
    return s, t, dist(s, t)


@dataclass(frozen=True, kw_only=True)
class ContactLaw:
    """Parameters of the frictional contact law (docs/model.md 12.3).

    Parameters
    ----------
    kn : float
        Normal stiffness [N/m].
    contact_range : float
        Gap ``h0`` below which the repulsion acts [m].
    restitution : float
        Restitution ``e`` of a normal impact of two free segments, in (exp(-2), 1].
    kt_ratio : float
        ``k_t/k_n`` (also ``c_t/c_n``).
    mu_static, mu_kinetic : float
        Friction coefficients, ``0 <= mu_kinetic <= mu_static``.
    cohesion : float
        Constant attraction within the range [N].

    """

    kn: float
    contact_range: float
    restitution: float = 1.0
    kt_ratio: float = 2.0 / 7.0
    mu_static: float = 0.0
    mu_kinetic: float = 0.0
    cohesion: float = 0.0

    def damping_ratio(self) -> float:
        """Return the damping ratio ``zeta`` whose no-pull impact rebounds with ``e``.

        Returns
        -------
        float
            The root of ``e(zeta) = restitution`` with ``e(zeta) = exp(-zeta t_e)
            (zeta/w sin(w t_e) - cos(w t_e))``, ``w = sqrt(1 - zeta^2)``, ``t_e`` the
            first zero of the force ``x + 2 zeta x'`` after the impact (Schwager &
            Poeschel 2007), found here by bisection on [0, 1).

        """
        e = self.restitution
        if e >= 1:
            return 0.0

        def rest(z: float) -> float:
            w = math.sqrt(1 - z * z)
            # t_e: k x + c x' = 0 with x = exp(-z t) sin(w t)/w, as tan(w t) = -2 z w/(w^2 - z^2)
            te = (math.pi - math.atan2(2 * z * w, w * w - z * z)) / w
            return math.exp(-z * te) * (z / w * math.sin(w * te) - math.cos(w * te))

        lo, hi = 0.0, 1.0 - 1e-15
        for _ in range(300):
            mid = 0.5 * (lo + hi)
            if rest(mid) > e:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)


def contact_forces(
    r: ArrayLike,
    z: ArrayLike,
    length: ArrayLike,
    d: ArrayLike,
    fibre: ArrayLike,
    index: ArrayLike,
    v: ArrayLike,
    w: ArrayLike,
    m: ArrayLike,
    law: ContactLaw,
    dt: float,
    history: dict[tuple[int, int, int, int], FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray, dict[tuple[int, int, int, int], FloatArray]]:
    """Contact forces and torques on every segment (docs/model.md 12.3), brute force.

    Parameters
    ----------
    r, z : array_like of shape (n, 3)
        Centres [m] and unit axes.
    length, d : array_like of shape (n,)
        Lengths and diameters [m].
    fibre, index : array_like of shape (n,)
        Global fibre id and index in the fibre of each segment.
    v, w : array_like of shape (n, 3)
        Velocities [m/s] and angular velocities [1/s].
    m : array_like of shape (n,)
        Masses [kg].
    law : ContactLaw
        The law's parameters.
    dt : float
        Time step [s] (the tangential spring grows by ``v_t dt``).
    history : dict, optional
        Tangential elongations [m] by key ``(fibre_a, index_a, fibre_b, index_b)``,
        ``(fibre_a, index_a) < (fibre_b, index_b)``; missing: zero.

    Returns
    -------
    F, T : ndarray of shape (n, 3)
        Contact force [N] and torque about the centre [N m] on each segment.
    history : dict
        The elongations after the step, for the contacts within the range.

    """
    r_, z_, v_, w_ = (np.asarray(x, dtype=float) for x in (r, z, v, w))
    len_, d_, m_ = (np.asarray(x, dtype=float) for x in (length, d, m))
    fib = np.asarray(fibre).astype(np.int64)
    idx = np.asarray(index).astype(np.int64)
    old = history or {}
    n = len(r_)
    forces = np.zeros((n, 3))
    torques = np.zeros((n, 3))
    new: dict[tuple[int, int, int, int], FloatArray] = {}
    pairs, _ = contacts_brute_force(r_, z_, len_, d_, fib, idx, law.contact_range)
    zeta = law.damping_ratio()
    kt = law.kt_ratio * law.kn
    items = []
    for a, b in pairs:
        if (fib[b], idx[b]) < (fib[a], idx[a]):
            a, b = b, a
        items.append(((int(fib[a]), int(idx[a]), int(fib[b]), int(idx[b])), int(a), int(b)))
    for key, a, b in sorted(items):
        a0 = r_[a] - 0.5 * len_[a] * z_[a]
        b0 = r_[b] - 0.5 * len_[b] * z_[b]
        s, t, dist = (
            float(x[0])
            for x in closest_parameters(
                a0, r_[a] + 0.5 * len_[a] * z_[a], b0, r_[b] + 0.5 * len_[b] * z_[b]
            )
        )
        pa = a0 + s * len_[a] * z_[a]
        pb = b0 + t * len_[b] * z_[b]
        h = dist - 0.5 * (d_[a] + d_[b])
        if dist > 1e-12 * max(np.linalg.norm(pb - pa), np.linalg.norm(r_[b] - r_[a])):
            nrm = (pb - pa) / dist
        else:
            nrm = np.cross(z_[a], z_[b])
            nrm = nrm / np.linalg.norm(nrm)
            if nrm @ (r_[b] - r_[a]) < 0:
                nrm = -nrm
        cp = pa + (0.5 * d_[a] + 0.5 * h) * nrm
        ra, rb = cp - r_[a], cp - r_[b]
        v_rel = (v_[b] + np.cross(w_[b], rb)) - (v_[a] + np.cross(w_[a], ra))
        vn = float(nrm @ v_rel)
        vt = v_rel - vn * nrm
        m_eff = m_[a] * m_[b] / (m_[a] + m_[b])
        cn = 2 * zeta * math.sqrt(m_eff * law.kn)
        ct = law.kt_ratio * cn
        f_rep = max(0.0, law.kn * (law.contact_range - h) - cn * vn)
        fn = f_rep - law.cohesion
        xi = np.array(old.get(key, np.zeros(3)), dtype=float)
        length_before = np.linalg.norm(xi)
        xi = xi - (nrm @ xi) * nrm
        if np.linalg.norm(xi) > 0:
            xi *= length_before / np.linalg.norm(xi)
        xi = xi + dt * vt
        ft = -kt * xi - ct * vt
        if np.linalg.norm(ft) > law.mu_static * f_rep:
            ft = (
                ft * (law.mu_kinetic * f_rep / np.linalg.norm(ft)) if np.linalg.norm(ft) > 0 else ft
            )
            xi = -(ft + ct * vt) / kt if kt > 0 else np.zeros(3)
        f = fn * nrm + ft
        forces[b] += f
        forces[a] -= f
        torques[b] += np.cross(rb, f)
        torques[a] -= np.cross(ra, f)
        new[key] = xi
    return forces, torques, new


def segment_triangle_closest(
    a0: ArrayLike, a1: ArrayLike, p0: ArrayLike, p1: ArrayLike, p2: ArrayLike
) -> tuple[float, FloatArray, float]:
    """Closest points of a segment and a triangle by enumerating active sets (KKT).

    An algorithm independent of the C++ core's (which compares the piercing point,
    the two ends and the three edges, docs/model.md 11.2): the squared distance
    ``|a0 + s (a1 - a0) - p0 - u (p1 - p0) - v (p2 - p0)|^2`` is a convex quadratic
    of ``x = (s, u, v)`` on the prism ``0 <= s <= 1, u >= 0, v >= 0, u + v <= 1``.
    Its minimum is the stationary point of the quadratic restricted to some set of
    active constraints (at most three, as equalities); every such set is solved as
    an equality-constrained least-squares problem (a KKT system, by least squares
    where it is singular) and the feasible candidate of least distance kept.

    Parameters
    ----------
    a0, a1 : array_like of shape (3,)
        Ends of the segment [m].
    p0, p1, p2 : array_like of shape (3,)
        Vertices of the triangle [m].

    Returns
    -------
    s : float
        Parameter of the closest point on the segment, in [0, 1] (one of them where
        several are closest, e.g. a segment parallel to the triangle).
    q : ndarray of shape (3,)
        The closest point of the triangle [m].
    distance : float
        The least distance [m].

    """
    a0_, a1_, p0_, p1_, p2_ = (np.asarray(x, dtype=float) for x in (a0, a1, p0, p1, p2))
    # residual = M x + c with x = (s, u, v)
    mat = np.column_stack([a1_ - a0_, -(p1_ - p0_), -(p2_ - p0_)])
    c = a0_ - p0_
    # constraints g . x <= h: s >= 0, s <= 1, u >= 0, v >= 0, u + v <= 1
    g = np.array([[-1.0, 0, 0], [1, 0, 0], [0, -1, 0], [0, 0, -1], [0, 1, 1]])
    h = np.array([0.0, 1, 0, 0, 1])
    best: tuple[float, FloatArray, float] | None = None
    scale = max(float(np.abs(mat).max()), float(np.abs(c).max()), 1e-300)
    for k in range(4):
        for active in itertools.combinations(range(5), k):
            # minimise |M x + c|^2 subject to G_A x = h_A: KKT [[M^T M, G_A^T], [G_A, 0]]
            ga = g[list(active)]
            kkt = np.zeros((3 + k, 3 + k))
            kkt[:3, :3] = mat.T @ mat
            kkt[:3, 3:] = ga.T
            kkt[3:, :3] = ga
            rhs = np.concatenate([-mat.T @ c, h[list(active)]])
            sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
            x = sol[:3]
            if np.any(g @ x > h + 1e-12) or np.linalg.norm(ga @ x - h[list(active)]) > 1e-9:
                continue
            dist = float(np.linalg.norm(mat @ x + c))
            if best is None or dist < best[2] - 1e-15 * scale:
                xs = np.clip(x, 0.0, 1.0)
                q = p0_ + xs[1] * (p1_ - p0_) + xs[2] * (p2_ - p0_)
                best = (float(xs[0]), q, dist)
    assert best is not None  # the vertex sets always give a feasible point
    return best
