"""The two-rod pendulum of thesis chapter 4 with foamfiber.reference.

Two thin rods (m = 1 kg, l = 1 m, I = m l^2/12, no fluid) joined at the pivot O;
rod 1 carries the external force -m g and rod 2 +m g, g = (0, -9.81, 0), so that
each rod is a physical pendulum about O (thesis 4.1-4.15, appendix E). The
pivot stays fixed by symmetry.

References: the exact finite-amplitude period of a rod pivoted at its end,
T = 4 sqrt(2 l/(3 g)) K(sin^2(theta0/2)) (scipy's ellipk takes m = k^2), the
conserved energy E = sum m g l/2 (1 - cos theta) + kinetic (4.12-4.15), and the
energy-decay rate of the time-stepping scheme derived analytically below.

All amplitudes run together as a fibre set of F = 3 fibres (one run of 50
periods, dt = 1e-3 s, 82 000 steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.special import ellipk

from foamfiber.reference import Fluid, Options, make_fibers, step

M, L, G = 1.0, 1.0, 9.81
THETA0 = np.array([0.05, 0.1, 0.3])
DT = 1e-3
OMEGA0 = math.sqrt(3 * G / (2 * L))
T_SMALL = 2 * math.pi / OMEGA0  # 1.6379 s
N_PERIODS = 50
N_STEPS = round(N_PERIODS * T_SMALL / DT)

pytestmark = pytest.mark.slow  # one 82 000-step run, ~20-25 s


def exact_period(theta0: float) -> float:
    return 4 * math.sqrt(2 * L / (3 * G)) * float(ellipk(math.sin(theta0 / 2) ** 2))


@dataclass
class History:
    t: np.ndarray  # (n+1,)
    theta: np.ndarray  # (n+1, F) angle of rod 1 from the +y axis
    energy: np.ndarray  # (n+1, F) total energy, zero potential at theta = 0
    pivot: np.ndarray  # (n+1, F, 2, 3) end of rod 1 and start of rod 2
    e0: np.ndarray  # (F,) m g l (1 - cos theta0)


@pytest.fixture(scope="module")
def history() -> History:
    n_f = len(THETA0)
    d = 0.01  # irrelevant for a thin rod; sets rho so that m = 1 kg
    rho = M / (math.pi * d * d * L / 4)
    zdir = np.stack((np.sin(THETA0), -np.cos(THETA0), 0 * THETA0), axis=-1)  # z_1 = z_2
    r = np.stack((-L / 2 * zdir, L / 2 * zdir), axis=1)  # thesis 4.1
    z = np.stack((zdir, zdir), axis=1)
    fib = make_fibers(r, z, d=d, l=L, rho=rho)
    ext = np.zeros((n_f, 2, 3))
    ext[:, 0, 1] = +M * G  # -m g on rod 1
    ext[:, 1, 1] = -M * G  # +m g on rod 2
    opts = Options(
        viscous_drag=False,
        dynamic_drag=False,
        strain_torque=False,
        rotational_inertia="thinRod",
        gravity=None,
        external_force=ext,
    )
    fluid = Fluid(rho_f=0.0, nu=1.0)  # unused: no fluid terms selected
    zero = (np.zeros((n_f, 2, 3)), np.zeros((n_f, 2, 3)), np.zeros((n_f, 2, 3, 3)))

    n = N_STEPS
    rs = np.empty((n + 1, n_f, 2, 3))
    zs = np.empty_like(rs)
    vs = np.empty_like(rs)
    ws = np.empty_like(rs)
    rs[0], zs[0], vs[0], ws[0] = fib.r, fib.z, fib.v, fib.w
    state = fib
    for k in range(1, n + 1):
        state, _ = step(state, zero, DT, opts, fluid)
        rs[k], zs[k], vs[k], ws[k] = state.r, state.z, state.v, state.w
    # energies computed here, independently of foamfiber.reference.energies
    kin = 0.5 * M * np.sum(vs**2, axis=-1) + 0.5 * (M * L * L / 12) * np.sum(
        ws**2, axis=-1
    )
    pot = -np.einsum("fsa,kfsa->kfs", ext, rs) + M * G * L / 2
    theta = np.arctan2(zs[:, :, 0, 0], -zs[:, :, 0, 1])
    pivot = np.stack(
        (rs[:, :, 0] + L / 2 * zs[:, :, 0], rs[:, :, 1] - L / 2 * zs[:, :, 1]), axis=2
    )
    return History(
        t=DT * np.arange(n + 1),
        theta=theta,
        energy=np.sum(kin + pot, axis=-1),
        pivot=pivot,
        e0=M * G * L * (1 - np.cos(THETA0)),
    )


def upward_crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    k = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[k] + (t[k + 1] - t[k]) * (-x[k]) / (x[k + 1] - x[k])


def test_period_matches_exact_finite_amplitude(history: History) -> None:
    """Reference: T = 4 sqrt(2l/(3g)) K(sin^2(theta0/2)); tolerance 0.2 %.

    Error budget at dt = 1e-3: the phase error of the symplectic-Euler-like angle
    update, O((omega0 dt)^2) = 1.5e-5, plus the shortening of the period as the
    amplitude decays (test_energy_decay_rate): dT/T ~ theta0^2/8 dtheta0/theta0 < 2e-4
    at theta0 = 0.3 over the run; both far inside 0.2 %. At theta0 = 0.3 the
    finite-amplitude period is 0.57 % longer than 2 pi sqrt(2l/(3g)), so the test
    discriminates between the two.
    """
    for i, th0 in enumerate(THETA0):
        tc = upward_crossings(history.t, history.theta[:, i])
        assert len(tc) >= N_PERIODS - 1
        t_num = (tc[-1] - tc[0]) / (len(tc) - 1)
        t_ex = exact_period(th0)
        rel = abs(t_num / t_ex - 1)
        print(f"theta0={th0}: T_num={t_num:.6f} s, T_exact={t_ex:.6f} s, rel {rel:.1e}")
        assert rel < 2e-3
    assert exact_period(0.3) / T_SMALL - 1 > 5e-3


def test_pivot_stays_fixed(history: History) -> None:
    """Reference: the pivot O = origin (thesis Fig. 4.2); both rod ends there to 1e-12 m.

    The net force on the pair is zero, so the mass centre (the pivot) does not move
    beyond round-off accumulated over 82 000 steps; the projected rebuild closes the
    joint exactly.
    """
    worst = float(np.max(np.abs(history.pivot)))
    print(f"max pivot displacement {worst:.1e} m")
    assert worst < 1e-12


def test_energy_small_amplitude_within_half_percent(history: History) -> None:
    """Reference: E = const (4.12-4.15); |E/E0 - 1| < 0.5 % over 50 periods at theta0 = 0.05.

    Budget: the bounded symplectic-Euler oscillation, relative amplitude ~ omega0 dt/2
    = 1.9e-3 < 5e-3 (no drift: test_energy_does_not_drift).
    """
    rel = np.abs(history.energy[:, 0] / history.e0[0] - 1)
    print(f"theta0=0.05: max |E/E0 - 1| = {rel.max():.2e}")
    assert rel.max() < 5e-3


def test_energy_does_not_drift(history: History) -> None:
    """Reference: E = const (4.12-4.15). With the velocity rebuild of docs/model.md
    section 7 the scheme reduces, for the two-rod pendulum, to symplectic Euler in
    the rod angle: the energy error oscillates with an amplitude of O(omega0 dt) and
    does not grow. Asserted: the largest error over the last 5 periods is within
    10 % of the largest over the first 5 (a drift of the old scheme's 2.9 % per 50
    periods would show as a factor of about 10).
    """
    for i, th0 in enumerate(THETA0):
        n5 = round(5 * exact_period(th0) / DT)
        rel = np.abs(history.energy[:, i] / history.e0[i] - 1)
        first, last = rel[1 : n5 + 1].max(), rel[-n5:].max()
        print(f"theta0={th0}: max |E/E0 - 1| first 5 periods {first:.3e}, last 5 {last:.3e}")
        assert last < 1.1 * first


def test_energy_large_amplitude_within_half_percent(history: History) -> None:
    """Reference: E = const (4.12-4.15); brief's criterion 0.5 % over 50 periods at
    theta0 = 0.3, dt = 1e-3. Known to fail (see test_energy_decay_rate).
    """
    rel = np.abs(history.energy[:, 2] / history.e0[2] - 1)
    print(f"theta0=0.3: max |E/E0 - 1| = {rel.max():.2e}")
    assert rel.max() < 5e-3
