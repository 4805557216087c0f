"""Equivalent spheroid and Stokes resistance functions of a fibre segment.

A cylindrical segment of length ``l`` and diameter ``d`` (aspect ratio
``r_c = l/d``) is given the Stokes resistance of the prolate spheroid that Cox
(1971) found hydrodynamically equivalent to it (thesis eqs. 2.7-2.8, with the
square root that the extraction of 2.7 lost, see ``docs/model.md`` section 3)::

    r_e = 1.24 r_c / sqrt(ln r_c),    a = l/2,  b = a/r_e,
    e   = sqrt(1 - 1/r_e^2)           (eccentricity, 1 - e^2 = 1/r_e^2).

Cox's relation is not monotonic below ``r_c = exp(1/2)`` and makes the spheroid
*more* slender than the cylinder below ``r_c = exp(1.24^2) = 4.6534``; such
segments are rejected (:func:`check_cox_validity`).

The five Kim & Karrila resistance functions of section 2.3.1 of the thesis,
printed there as ratios of ``e^3`` to combinations of ``e`` and
``L = ln((1+e)/(1-e))`` (with a sign typo in ``Y^C``), are evaluated after
dividing numerator and denominator by ``e^3``::

    a1 = atanh(e)/e,   g = (atanh(e) - e)/e^3
    X^A = (4/3) / (g + a1)           Y^A = (8/3) / (3 a1 - g)
    X^C = (2/3) (1 - e^2) / (a1 - g)
    Y^C = (2/3) (2 - e^2) / (g + a1)  Y^H = (2/3) e^2 / (g + a1)

For ``e <= 0.5`` the series ``g = sum_k e^(2k)/(2k+3)`` and ``a1 = 1 + e^2 g``
have no cancellation; for ``e > 0.5`` ``atanh(e)`` is taken directly (from
``e``) or as ``ln((1+e) r_e)`` (from ``r_e``, exact as ``e -> 1``). The result is
accurate to a few units of round-off on all of ``0 <= e < 1``; at ``e = 0``
(a sphere) the functions are 1, 1, 1, 1, 0. Jeffery's shape factor is
``Y^H/Y^C = e^2/(2 - e^2) = (r_e^2 - 1)/(r_e^2 + 1)``.

The dimensional tensors built from them (thesis 2.11-2.12) are
``A^v = 3 pi eta l [Y^A I + (X^A - Y^A) zz]`` and
``C^v = pi eta l^3 [Y^C I + (X^C - Y^C) zz]``; the strain-rate torque is
``pi eta l^3 Y^H z x (E z)``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "COX_MIN_ASPECT_RATIO",
    "ResistanceFunctions",
    "check_cox_validity",
    "cox_aspect_ratio",
    "eccentricity",
    "jeffery_shape_factor",
    "resistance_from_aspect_ratio",
    "resistance_from_eccentricity",
    "segment_resistance",
]

#: Smallest cylinder aspect ratio ``l/d`` accepted by the Cox relation,
#: ``exp(1.24**2) = 4.6534...``; below it ``r_e > r_c``.
COX_MIN_ASPECT_RATIO: float = math.exp(1.24**2)

# Number of series terms: for e^2 <= 1/4 the k-th term is below 4^-k/(2k+3), so
# 30 terms leave a truncation error below 1e-19 relative to g >= 1/3.
_SERIES_TERMS = 30
_SERIES_COEFFS = 1.0 / (2.0 * np.arange(_SERIES_TERMS) + 3.0)


class ResistanceFunctions(NamedTuple):
    """The five dimensionless Kim & Karrila resistance functions.

    Attributes
    ----------
    XA, YA : ndarray
        Translational resistance along and across the axis (thesis 2.11).
    XC, YC : ndarray
        Rotational resistance about and across the axis (thesis 2.12).
    YH : ndarray
        Strain-rate (``H``) resistance (thesis 2.13).

    All have the shape of the input; each equals 1 (``YH`` 0) for a sphere.

    """

    XA: NDArray[np.float64]
    YA: NDArray[np.float64]
    XC: NDArray[np.float64]
    YC: NDArray[np.float64]
    YH: NDArray[np.float64]


def check_cox_validity(r_c: ArrayLike) -> NDArray[np.float64]:
    """Reject cylinder aspect ratios for which the Cox relation is meaningless.

    Parameters
    ----------
    r_c : array_like
        Cylinder aspect ratio(s) ``l/d`` [-], any shape.

    Returns
    -------
    ndarray
        ``r_c`` as a float array (same shape).

    Raises
    ------
    ValueError
        If any ``r_c < exp(1.24**2) = 4.6534`` (or is not finite); the message
        names the offending value and the limit.

    """
    rc = np.asarray(r_c, dtype=np.float64)
    bad = ~(rc >= COX_MIN_ASPECT_RATIO)  # also catches NaN
    if np.any(bad):
        worst = float(np.min(np.where(np.isnan(rc), -np.inf, rc)))
        if np.any(np.isnan(rc)):
            worst = float("nan")
        raise ValueError(
            f"segment aspect ratio l/d = {worst!r} is below the validity limit of the "
            f"Cox equivalent spheroid, exp(1.24**2) = {COX_MIN_ASPECT_RATIO:.6g}: "
            "below it r_e = 1.24 r_c/sqrt(ln r_c) exceeds r_c (docs/model.md section 3)"
        )
    return rc


def cox_aspect_ratio(r_c: ArrayLike, *, check: bool = True) -> NDArray[np.float64]:
    """Aspect ratio of the Cox equivalent prolate spheroid (thesis 2.7-2.8).

    Parameters
    ----------
    r_c : array_like
        Cylinder aspect ratio ``l/d`` [-], any shape.
    check : bool, optional
        Apply :func:`check_cox_validity` first (default ``True``).

    Returns
    -------
    ndarray
        ``r_e = 1.24 r_c / sqrt(ln r_c)`` [-], shape of ``r_c``.

    """
    rc = check_cox_validity(r_c) if check else np.asarray(r_c, dtype=np.float64)
    return 1.24 * rc / np.sqrt(np.log(rc))


def eccentricity(r_e: ArrayLike) -> NDArray[np.float64]:
    """Eccentricity ``e = sqrt(1 - 1/r_e^2)`` of a prolate spheroid.

    Parameters
    ----------
    r_e : array_like
        Spheroid aspect ratio ``a/b >= 1`` [-], any shape.

    Returns
    -------
    ndarray
        ``e`` in ``[0, 1)``, computed as ``sqrt((r_e - 1)(r_e + 1))/r_e`` (``r_e - 1``
        is exact, so ``e`` keeps full relative accuracy as ``r_e -> 1``).

    """
    re = np.asarray(r_e, dtype=np.float64)
    return np.sqrt((re - 1.0) * (re + 1.0)) / re


def _series_g(e2: NDArray[np.float64]) -> NDArray[np.float64]:
    """``g = sum_k e^(2k)/(2k+3)`` by Horner's rule in ``e^2`` (for ``e <= 0.5``)."""
    acc = np.full_like(e2, _SERIES_COEFFS[-1])
    for c in _SERIES_COEFFS[-2::-1]:
        acc = acc * e2 + c
    return acc


def _combine(
    e2: NDArray[np.float64],
    one_minus_e2: NDArray[np.float64],
    a1: NDArray[np.float64],
    g: NDArray[np.float64],
) -> ResistanceFunctions:
    ga = g + a1
    return ResistanceFunctions(
        XA=(4.0 / 3.0) / ga,
        YA=(8.0 / 3.0) / (3.0 * a1 - g),
        XC=(2.0 / 3.0) * one_minus_e2 / (a1 - g),
        YC=(2.0 / 3.0) * (1.0 + one_minus_e2) / ga,
        YH=(2.0 / 3.0) * e2 / ga,
    )


def resistance_from_eccentricity(e: ArrayLike) -> ResistanceFunctions:
    """Kim & Karrila resistance functions of a prolate spheroid of eccentricity ``e``.

    Parameters
    ----------
    e : array_like
        Eccentricity in ``[0, 1)`` [-], any shape.

    Returns
    -------
    ResistanceFunctions
        ``XA, YA, XC, YC, YH`` [-], each of the shape of ``e``.

    Raises
    ------
    ValueError
        If any ``e`` is outside ``[0, 1)``.

    Notes
    -----
    Near ``e = 1`` the information is limited by ``e`` itself (``1 - e`` has
    only ``-log10(1 - e)`` correct digits fewer); prefer
    :func:`resistance_from_aspect_ratio` when ``r_e`` is known.

    """
    ev = np.asarray(e, dtype=np.float64)
    if np.any(~((ev >= 0.0) & (ev < 1.0))):
        raise ValueError("eccentricity must lie in [0, 1)")
    e2 = ev * ev
    one_minus_e2 = (1.0 - ev) * (1.0 + ev)
    small = ev <= 0.5
    g = np.empty_like(ev)
    a1 = np.empty_like(ev)
    if np.any(small):
        gs = _series_g(e2[small])
        g[small] = gs
        a1[small] = 1.0 + e2[small] * gs
    big = ~small
    if np.any(big):
        eb = ev[big]
        at = np.arctanh(eb)
        a1[big] = at / eb
        g[big] = (at - eb) / (eb * e2[big])
    return _combine(e2, one_minus_e2, a1, g)


def resistance_from_aspect_ratio(r_e: ArrayLike) -> ResistanceFunctions:
    """Kim & Karrila resistance functions of a prolate spheroid of aspect ratio ``r_e``.

    Parameters
    ----------
    r_e : array_like
        Spheroid aspect ratio ``a/b >= 1`` [-], any shape (``r_e = 1``: sphere).

    Returns
    -------
    ResistanceFunctions
        ``XA, YA, XC, YC, YH`` [-], each of the shape of ``r_e``; accurate to
        round-off for every ``r_e >= 1`` (``1 - e^2 = 1/r_e^2`` and
        ``atanh(e) = ln((1+e) r_e)`` are used directly).

    Raises
    ------
    ValueError
        If any ``r_e < 1`` or is not finite.

    """
    re = np.asarray(r_e, dtype=np.float64)
    if np.any(~((re >= 1.0) & np.isfinite(re))):
        raise ValueError("spheroid aspect ratio r_e must be finite and >= 1")
    q = 1.0 / re
    one_minus_e2 = q * q
    e2 = (re - 1.0) * (re + 1.0) * one_minus_e2  # r_e - 1 is exact: no cancellation
    ev = np.sqrt(e2)
    small = ev <= 0.5
    g = np.empty_like(re)
    a1 = np.empty_like(re)
    if np.any(small):
        gs = _series_g(e2[small])
        g[small] = gs
        a1[small] = 1.0 + e2[small] * gs
    big = ~small
    if np.any(big):
        eb = ev[big]
        at = np.log((1.0 + eb) * re[big])
        a1[big] = at / eb
        g[big] = (at - eb) / (eb * e2[big])
    return _combine(e2, one_minus_e2, a1, g)


def jeffery_shape_factor(r_e: ArrayLike) -> NDArray[np.float64]:
    """Jeffery's shape factor ``lambda = (r_e^2 - 1)/(r_e^2 + 1) = Y^H/Y^C``.

    Parameters
    ----------
    r_e : array_like
        Spheroid aspect ratio [-], any shape.

    Returns
    -------
    ndarray
        ``lambda`` [-], shape of ``r_e``.

    """
    re = np.asarray(r_e, dtype=np.float64)
    return (re - 1.0) * (re + 1.0) / (re * re + 1.0)


def segment_resistance(l: ArrayLike, d: ArrayLike) -> ResistanceFunctions:  # noqa: E741
    """Resistance functions of cylindrical segments via the Cox equivalent spheroid.

    Parameters
    ----------
    l : array_like
        Segment lengths [m].
    d : array_like
        Segment diameters [m], broadcastable against ``l``.

    Returns
    -------
    ResistanceFunctions
        ``XA, YA, XC, YC, YH`` [-] of the broadcast shape.

    Raises
    ------
    ValueError
        If any ``l/d < exp(1.24**2)`` (see :func:`check_cox_validity`).

    """
    r_c = np.asarray(l, dtype=np.float64) / np.asarray(d, dtype=np.float64)
    return resistance_from_aspect_ratio(cox_aspect_ratio(r_c))
