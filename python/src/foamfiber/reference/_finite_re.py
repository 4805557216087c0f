"""Finite-Reynolds drag of a segment (``correlationDrag``, docs/model.md section 14).

The drag per unit length of a long circular cylinder, as the dimensionless
``g(Re) = f / (eta u) = Re C(Re) / 2`` (``f`` the force per unit length [N/m],
``u`` the speed of the slip component it opposes, ``C = f / (rho_f u^2 d / 2)``,
``Re = u d / nu``), and the segment's coefficients: per direction the larger of
the Stokes drag of the equivalent spheroid (``viscousDrag``) and the cylinder's,

    c_n = max(3 pi eta Y^A, eta g_n(Re_n)),  c_t = max(3 pi eta X^A, eta g_t(Re_t)),

with the rotation about the normal axes and the strain-rate torque scaled by
``f_n = c_n / (3 pi eta Y^A)``. A numpy implementation of the same model as the
C++ term (``src/fiberCloud/fiberMath/terms/correlationDrag.hxx``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "NORMAL_KAPLUN_MAX",
    "NORMAL_WHITE_MIN",
    "cylinder_normal_drag",
    "cylinder_tangential_drag",
    "finite_re_factors",
]

FloatArray = NDArray[np.float64]

#: Largest normal Reynolds number of Kaplun's expansion [-]
NORMAL_KAPLUN_MAX: float = 0.5
#: Smallest normal Reynolds number of White's curve fit [-]
NORMAL_WHITE_MIN: float = 1.0

_EULER_GAMMA = 0.57721566490153286


def _kaplun(re: FloatArray) -> FloatArray:
    """Kaplun (1957): ``g = 4 pi eps (1 - 0.87 eps^2)``, ``eps = 1/(1/2 - gamma - ln(Re/8))``."""
    out = np.zeros_like(re)
    pos = re > 0.0
    eps = 1.0 / (0.5 - _EULER_GAMMA - np.log(re[pos] / 8.0))
    out[pos] = 4.0 * math.pi * eps * (1.0 - 0.87 * eps * eps)
    return out


def _white(re: FloatArray) -> FloatArray:
    """White (1991): ``C = 1 + 10 Re^(-2/3)``, ``g = Re/2 + 5 Re^(1/3)``."""
    return 0.5 * re + 5.0 * np.cbrt(re)


def cylinder_normal_drag(re: ArrayLike) -> FloatArray:
    """Return the normal drag per unit length of a cylinder, ``g_n = f/(eta u)``.

    Parameters
    ----------
    re : array_like
        Normal Reynolds number ``|P_perp (u - v)| d / nu`` [-], >= 0, any shape.

    Returns
    -------
    numpy.ndarray
        ``g_n`` [-], the shape of ``re``: Kaplun's expansion for
        ``Re <= 0.5``, White's fit ``C_n = 1 + 10 Re^(-2/3)`` for ``Re >= 1`` and
        the power law through the two end values between.

    """
    r = np.asarray(re, dtype=np.float64)
    flat = np.atleast_1d(r).ravel()
    out = np.empty_like(flat)
    lo = flat <= NORMAL_KAPLUN_MAX
    hi = flat >= NORMAL_WHITE_MIN
    mid = ~(lo | hi)
    out[lo] = _kaplun(flat[lo])
    out[hi] = _white(flat[hi])
    g_a = float(_kaplun(np.array([NORMAL_KAPLUN_MAX]))[0])
    g_b = float(_white(np.array([NORMAL_WHITE_MIN]))[0])
    p = math.log(g_b / g_a) / math.log(NORMAL_WHITE_MIN / NORMAL_KAPLUN_MAX)
    out[mid] = g_a * (flat[mid] / NORMAL_KAPLUN_MAX) ** p
    return out.reshape(r.shape)


def cylinder_tangential_drag(re: ArrayLike) -> FloatArray:
    """Return the tangential drag per unit length, ``g_t = 2 Re^(1/2)`` (``C_t = 4 Re^(-1/2)``).

    Parameters
    ----------
    re : array_like
        Tangential Reynolds number ``|z . (u - v)| d / nu`` [-], >= 0, any shape.

    Returns
    -------
    numpy.ndarray
        ``g_t`` [-], the shape of ``re``.

    """
    r = np.asarray(re, dtype=np.float64)
    return 2.0 * np.sqrt(np.maximum(r, 0.0))


def finite_re_factors(
    rel: FloatArray,
    z: FloatArray,
    *,
    d: FloatArray,
    l: FloatArray,  # noqa: E741
    nu: float,
    eta: float,
    stokes_normal: FloatArray,
    stokes_tangential: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Return the segment's finite-Re drag coefficients.

    Parameters
    ----------
    rel : numpy.ndarray, shape (F, N, 3)
        Slip ``u - v`` at the segment centres [m/s] (the state at the step's start).
    z : numpy.ndarray, shape (F, N, 3)
        Unit axes.
    d, l : numpy.ndarray, shape (F, N)
        Diameters and lengths [m].
    nu, eta : float
        Kinematic [m^2/s] (> 0) and dynamic [Pa s] viscosity.
    stokes_normal, stokes_tangential : numpy.ndarray, shape (F, N)
        The Stokes drags of the segment, ``3 pi eta l Y^A`` and ``3 pi eta l X^A`` [kg/s].

    Returns
    -------
    c_n, c_t, f_n : numpy.ndarray, shape (F, N)
        Normal and tangential drag of the segment [kg/s] (``A = c_n I + (c_t - c_n) zz``)
        and the normal ratio ``f_n = c_n / stokes_normal`` [-].

    """
    rel_t = np.einsum("...k,...k->...", z, rel)
    rel_n = rel - rel_t[..., None] * z
    re_n = d * np.sqrt(np.einsum("...k,...k->...", rel_n, rel_n)) / nu
    re_t = d * np.abs(rel_t) / nu
    cyl_n = eta * l * cylinder_normal_drag(re_n)
    cyl_t = eta * l * cylinder_tangential_drag(re_t)
    f_n = np.where(cyl_n > stokes_normal, cyl_n / stokes_normal, 1.0)
    c_t = np.where(cyl_t > stokes_tangential, cyl_t, stokes_tangential)
    return f_n * stokes_normal, c_t, f_n
