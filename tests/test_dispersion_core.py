"""Turbulent dispersion, the core model (docs/model.md section 15;
src/fiberCloud/fiberMath/turbulentDispersion.hpp through ``fiberCoreDriver
--dispersion``; numpy reference foamfiber.reference._dispersion). These tests check
the eddy sequence a fibre that follows the eddies sees; the cloud's use of it (the
``dispersion`` entry) is tested in tests/test_dispersion_cloud.py.

References:
- diffusivity (Taylor 1921): eddy velocities u' with <u'_i^2> = 2k/3 per
  component and exponentially distributed lifetimes of mean T_L = C_T k/epsilon
  have the autocorrelation (2k/3) exp(-s/T_L), so the mean-square displacement per
  component is 2 (2k/3) T_L^2 (t/T_L - 1 + exp(-t/T_L)) -> 2 D t, D = (2k/3) T_L;
  2000 fibres to t = 100 T_L, within 10 % (the sampling error is about 2 %), at
  dt = T_L/10 and dt = 2 T_L;
- independence of dt: the displacement of every fibre is the same at both steps
  to round-off (1e-12 relative), since the eddies are keyed by their number, not
  by the step (OpenFOAM's StochasticDispersionRAS zeroes the fluctuation at
  dt >= tau: its spread would vanish at dt = 2 T_L);
- reproducibility: a fibre's displacement depends only on (seed, global id), so
  the fibres 5-9 of a run from id 0 equal those of a run from id 5 (as a parallel
  run or a restart would see them), and another seed gives other numbers;
- C++ = numpy reference (an independent implementation of the same generator)
  within 1e-12.
"""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

from foamfiber.reference._dispersion import EddyState, advance_eddies

pytestmark = pytest.mark.solver

K, EPS, CT = 1.0, 1.0, 0.3
TL = CT * K / EPS


def _cpp(env: dict[str, str], seed: int, first: int, n: int, dt: float, steps: int) -> np.ndarray:
    proc = subprocess.run(
        [
            "fiberCoreDriver",
            "--dispersion",
            str(seed),
            str(first),
            str(n),
            str(K),
            str(EPS),
            str(CT),
            repr(dt),
            str(steps),
        ],
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return np.loadtxt(proc.stdout.splitlines(), ndmin=2)


def _msd_exact(t: float) -> float:
    return 2.0 * (2.0 * K / 3.0) * TL**2 * (t / TL - 1.0 + math.exp(-t / TL))


def test_diffusivity_at_small_and_large_steps(foam_env: dict[str, str]) -> None:
    t = 100 * TL
    runs = {}
    for dt in (TL / 10, 2 * TL):
        x = _cpp(foam_env, 7, 0, 2000, dt, round(t / dt))[:, :3]
        msd = float((x**2).mean())
        assert msd == pytest.approx(_msd_exact(t), rel=0.10), (dt, msd)
        runs[dt] = x
    a, b = runs[TL / 10], runs[2 * TL]
    assert float(np.abs(a - b).max()) < 1e-12 * float(np.abs(a).max())
    # The spread is not that of the mean flow alone (zero) and not a zeroed model
    assert float((b**2).mean()) > 0.8 * _msd_exact(t)


def test_reproducible_by_global_id_and_seed(foam_env: dict[str, str]) -> None:
    whole = _cpp(foam_env, 3, 0, 10, 0.05, 40)
    part = _cpp(foam_env, 3, 5, 5, 0.05, 40)
    assert np.array_equal(whole[5:], part)
    other = _cpp(foam_env, 4, 0, 10, 0.05, 40)
    assert not np.any(other[:, :3] == whole[:, :3])


def test_cpp_equals_numpy_reference(foam_env: dict[str, str]) -> None:
    dt, steps = 0.07, 30
    cpp = _cpp(foam_env, 11, 100, 4, dt, steps)
    for f in range(4):
        st = EddyState()
        x = np.zeros(3)
        for _ in range(steps):
            x += np.array(advance_eddies(11, 100 + f, st, k=K, epsilon=EPS, dt=dt, c_t=CT)) * dt
        np.testing.assert_allclose(cpp[f, :3], x, rtol=1e-12, atol=1e-15)
        assert int(cpp[f, 3]) == st.n
