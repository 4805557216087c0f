"""OpenFOAM v1912's ``Foam::Random``, bit for bit.

``fiberSet`` places the fibres of a ``placement { type box; }`` with
``Random rng(seed)`` and one ``rng.sample01<scalar>()`` per component. In v1912
(``src/OpenFOAM/primitives/random/Random``) that is

- ``Rand48``: the ``lrand48`` linear congruential engine
  ``x_{n+1} = (0x5DEECE66D x_n + 0xB) mod 2^48``, seeded with
  ``(seed << 16) | 0x330E``, returning ``x >> 17`` (31 bits, ``[0, 2^31)``);
- ``std::uniform_real_distribution<double>`` on ``[0, 1)`` which, in GCC's
  libstdc++ (Debian's build), is ``std::generate_canonical<double, 53>``: with a
  generator range ``R = 2^31`` it draws ``k = ceil(53/31) = 2`` numbers and
  returns ``(g0 + g1 R) / R^2`` in double arithmetic (the sum rounds to 53 bits),
  replaced by ``nextafter(1, 0)`` if it rounds to 1.

Python floats are IEEE doubles with round-to-nearest, so the same operations
give the same bits; ``tests/test_python_reference_case.py`` checks the
placement against the initial state fiberIcoFoam writes.
"""

from __future__ import annotations

import math

__all__ = ["OpenFOAMRandom"]

_A = 0x5DEECE66D
_C = 0xB
_MASK = (1 << 48) - 1
_R = float(1 << 31)


class OpenFOAMRandom:
    """The random number generator ``Foam::Random`` of OpenFOAM v1912.

    Parameters
    ----------
    seed
        The seed, as ``Random rng(seed)`` (an OpenFOAM ``label``, 32 bit).

    Examples
    --------
    >>> rng = OpenFOAMRandom(1)
    >>> x = rng.sample01()  # as rng.sample01<scalar>() in C++

    """

    def __init__(self, seed: int = 123456) -> None:
        self._seed = int(seed)
        self._state = (((self._seed & 0xFFFFFFFF) << 16) | 0x330E) & _MASK

    @property
    def seed(self) -> int:
        """The seed the generator was constructed with."""
        return self._seed

    def raw31(self) -> int:
        """Return the next number of ``Rand48`` (``lrand48``), in ``[0, 2^31)``."""
        self._state = (_A * self._state + _C) & _MASK
        return self._state >> 17

    def sample01(self) -> float:
        """Return the next ``sample01<scalar>()``: a double in ``[0, 1)``."""
        total = float(self.raw31())
        total += float(self.raw31()) * _R
        value = total / (_R * _R)
        if value >= 1.0:
            value = math.nextafter(1.0, 0.0)
        return value

    def position(self, start: float, end: float) -> float:
        """Return ``position<scalar>(start, end)``: ``start + sample01() (end - start)``."""
        return start + self.sample01() * (end - start)
