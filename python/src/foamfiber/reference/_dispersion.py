"""Stochastic eddy-interaction dispersion of whole fibres (docs/model.md section 15).

The numpy/Python reference of ``src/fiberCloud/fiberMath/turbulentDispersion.hpp``
(the core only: the cloud does not call it yet). One eddy at a time per fibre,
coherent over the fibre: velocity ``u' = sqrt(2k/3) xi`` (``xi`` three standard
normals), lifetime ``~ Exp(T_L)`` with ``T_L = C_T k / epsilon``; the remaining life
is carried across steps and a step gets the time mean of the eddies it spans, so a
fibre that follows the eddies has the diffusivity ``D = (2k/3) T_L`` per component
at any ``dt``. Eddy ``n`` of fibre ``id`` draws from a counter-based generator keyed
by ``(seed, id, n)`` (SplitMix64), the same numbers as the C++ core.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["C_T", "EddyState", "advance_eddies", "draw_eddy", "eddy_uniform"]

#: Default ``C_T`` of ``T_L = C_T k / epsilon`` [-]
C_T: float = 0.3

_MASK = (1 << 64) - 1


def _mix64(z: int) -> int:
    """SplitMix64 finaliser (Steele, Lea & Flood 2014) on 64-bit integers."""
    z = (z + 0x9E3779B97F4A7C15) & _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def eddy_uniform(seed: int, fibre_id: int, n: int, j: int) -> float:
    """Return uniform number ``j`` in (0, 1) of eddy ``n`` of fibre ``fibre_id``.

    Parameters
    ----------
    seed, fibre_id, n, j : int
        Seed, global fibre id, eddy number, index of the number (0-4), >= 0.

    Returns
    -------
    float
        ``((h >> 11) + 1/2) / 2^53`` of the 64-bit hash ``h`` of the key.

    """
    h = _mix64(_mix64(_mix64(_mix64(seed) ^ fibre_id) ^ n) ^ j)
    return ((h >> 11) + 0.5) * (1.0 / 9007199254740992.0)


def draw_eddy(
    seed: int, fibre_id: int, n: int, *, k: float, epsilon: float, c_t: float = C_T
) -> tuple[tuple[float, float, float], float]:
    """Return the velocity [m/s] and lifetime [s] of eddy ``n`` of a fibre.

    Parameters
    ----------
    seed, fibre_id, n : int
        Seed, global fibre id, eddy number.
    k, epsilon : float
        Turbulent kinetic energy [m^2/s^2] and dissipation rate [m^2/s^3], > 0.
    c_t : float
        ``T_L = c_t k / epsilon``.

    Returns
    -------
    u, life : tuple of 3 floats, float
        ``sqrt(2k/3) xi`` (Box-Muller) and ``-T_L ln(c)``.

    """
    sigma = math.sqrt(2.0 * k / 3.0)
    r0 = math.sqrt(-2.0 * math.log(eddy_uniform(seed, fibre_id, n, 0)))
    a0 = 2.0 * math.pi * eddy_uniform(seed, fibre_id, n, 1)
    r1 = math.sqrt(-2.0 * math.log(eddy_uniform(seed, fibre_id, n, 2)))
    a1 = 2.0 * math.pi * eddy_uniform(seed, fibre_id, n, 3)
    u = (sigma * r0 * math.cos(a0), sigma * r0 * math.sin(a0), sigma * r1 * math.cos(a1))
    t_l = c_t * k / epsilon if epsilon > 0 else 0.0
    return u, -t_l * math.log(eddy_uniform(seed, fibre_id, n, 4))


@dataclass
class EddyState:
    """The current eddy of a fibre: velocity [m/s], remaining life [s], eddies drawn."""

    u: tuple[float, float, float] = (0.0, 0.0, 0.0)
    life: float = 0.0
    n: int = 0


def advance_eddies(
    seed: int,
    fibre_id: int,
    state: EddyState,
    *,
    k: float,
    epsilon: float,
    dt: float,
    c_t: float = C_T,
) -> tuple[float, float, float]:
    """Advance a fibre's eddies over a step and return their time mean [m/s].

    Parameters
    ----------
    seed, fibre_id : int
        Seed and global fibre id.
    state : EddyState
        The fibre's eddy, updated in place.
    k, epsilon : float
        Turbulence at the fibre [m^2/s^2], [m^2/s^3]; <= 0: no dispersion.
    dt : float
        Step [s].
    c_t : float
        ``T_L = c_t k / epsilon``.

    Returns
    -------
    tuple of 3 floats
        ``(1/dt) sum_k u'_k dt_k`` over the eddies the step spans.

    """
    if not (k > 0 and epsilon > 0 and dt > 0):
        return (0.0, 0.0, 0.0)
    left = dt
    acc = [0.0, 0.0, 0.0]
    while True:
        if state.life <= 0:
            state.u, state.life = draw_eddy(seed, fibre_id, state.n, k=k, epsilon=epsilon, c_t=c_t)
            state.n += 1
        part = state.life if state.life < left else left
        for c in range(3):
            acc[c] += state.u[c] * part
        state.life -= part
        left -= part
        if not left > 0:
            break
    return (acc[0] / dt, acc[1] / dt, acc[2] / dt)
