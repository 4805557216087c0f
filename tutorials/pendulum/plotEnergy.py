"""Energies and period of the two-rod pendulum (thesis chapter 4, Figs. 4.3-4.4).

Reads the rod states that fiberIcoFoam wrote at every write time, preceded by
the initial state that ``checkFiberCloud -writeInitialState`` writes (the
solver writes nothing at the start time; without it the series starts at the
first written time and theta0 is taken there), computes per
rod the potential energy E_p = m g l/2 (1 - cos theta) (eq. 4.12), the
translational and rotational kinetic energies E_kt = m v^2/2, E_kr = I w^2/2
(eqs. 4.13-4.14, I = m l^2/12) and their sum (4.15), and the period from the
zero crossings of theta; writes images/positions.png (Fig. 4.2),
images/energy.png (Fig. 4.3),
images/kineticEnergy.png (Fig. 4.4) and prints the period against the exact
finite-amplitude period of a rod pivoted at its end,
T = 4 sqrt(2 l / (3 g)) K(sin(theta0/2)) (appendix E, without the small-angle
approximation).

Usage: python plotEnergy.py [CASE]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from foamfiber import read_results

M, L, G = 1.0, 1.0, 9.81
INERTIA = M * L * L / 12.0


def ellipk(k: float) -> float:
    """Complete elliptic integral of the first kind K(k), by the AGM."""
    a, b = 1.0, math.sqrt(1.0 - k * k)
    while abs(a - b) > 1e-16 * a:
        a, b = 0.5 * (a + b), math.sqrt(a * b)
    return math.pi / (2.0 * a)


def main(case: Path) -> int:
    """Write the pictures of the case and print its period and energy drift."""
    res = read_results(case, initial=True)
    rods = res["rods"]
    t = rods.times
    if t[0] > 0:
        print(f"no initial state (run checkFiberCloud -writeInitialState): from t = {t[0]:g} s")
    z = rods.axis[:, 0]  # (T, 2, 3)
    v = rods.velocity[:, 0]
    w = rods.omega[:, 0]
    joints = rods.joints()[:, 0]  # (T, 3, 3): pivot end, joint, free end
    theta = np.arctan2(z[:, :, 0], -z[:, :, 1])  # angle from -y, per rod
    e_p = M * G * L / 2 * (1 - np.cos(theta))
    e_kt = 0.5 * M * np.sum(v * v, axis=-1)
    e_kr = 0.5 * INERTIA * np.sum(w * w, axis=-1)
    e_tot = e_p + e_kt + e_kr

    # Period from downward zero crossings of theta (rod 2), interpolated
    th = theta[:, 1]
    idx = np.flatnonzero((th[:-1] > 0) & (th[1:] <= 0))
    crossings = t[idx] - th[idx] * (t[idx + 1] - t[idx]) / (th[idx + 1] - th[idx])
    theta0 = abs(theta[0, 1])
    exact = 4 * math.sqrt(2 * L / (3 * G)) * ellipk(math.sin(theta0 / 2))
    small = 2 * math.pi * math.sqrt(2 * L / (3 * G))

    out = case / "images"
    out.mkdir(exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    # the rods stay on one line through the pivot with the same energies: rod 2's
    # curves lie on rod 1's, so rod 1 is drawn wide and pale, rod 2 thin and dashed on top
    e_k = e_kt + e_kr
    rod_diff = max(float(np.abs(e[:, 1] - e[:, 0]).max()) for e in (e_p, e_k, e_tot))
    for rod, style in ((0, {"ls": "-", "lw": 5, "alpha": 0.35}), (1, {"ls": "--", "lw": 1.2})):
        for c, e, name in (("C0", e_p, "E_p"), ("C1", e_k, "E_k"), ("C2", e_tot, "E_{tot}")):
            ax.plot(t, e[:, rod], color=c, zorder=2 + rod, label=f"${name}$ rod {rod + 1}", **style)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3)
    ax.set_title(
        "Two-rod pendulum: energy of each rod (thesis Fig. 4.3)\n"
        f"rod 2 (dashed) on rod 1 (wide): they differ by at most {rod_diff:.2g} J",
        fontsize=11,
    )
    fig.legend(loc="outside lower center", ncol=6, fontsize=8, frameon=False)
    fig.savefig(out / "energy.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    ax.plot(t, e_kt[:, 1], label="$E_{kt}$ (translational)")
    ax.plot(t, e_kr[:, 1], label="$E_{kr}$ (rotational)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3)
    ax.set_title("Rod 2: translational and rotational kinetic energy (thesis Fig. 4.4)")
    ax.legend(loc="upper right", framealpha=1.0)
    fig.savefig(out / "kineticEnergy.png", dpi=120)
    plt.close(fig)

    # Thesis Fig. 4.2: the rods at t = 0, 0.23, ..., 1.64 s
    fig, axes = plt.subplots(1, 8, figsize=(12, 3.2), sharey=True, layout="constrained")
    for ax, tf in zip(axes, np.linspace(0.0, 1.64, 8), strict=True):
        k = int(np.argmin(np.abs(t - tf)))
        j = joints[k]
        ax.plot(j[:, 0], j[:, 1], "k-o", ms=3)
        ax.plot([0], [0], "r+", ms=10)
        ax.set_title(f"t = {t[k]:.2f} s", fontsize=9)
        ax.set_xlim(-0.6, 0.6)
        ax.set_ylim(-1.1, 1.1)
        ax.set_aspect("equal")
        ax.set_xticks([-0.5, 0.0, 0.5])
        ax.tick_params(labelsize=8)
        ax.set_xlabel("x [m]", fontsize=9)
    axes[0].set_ylabel("y [m]")
    fig.suptitle("Two-rod system (thesis Fig. 4.2); + marks the pivot O", fontsize=10)
    fig.savefig(out / "positions.png", dpi=120)
    plt.close(fig)

    drift = np.abs(e_tot.sum(axis=1) - e_tot[0].sum()).max() / e_tot[0].sum()
    print(f"theta0 = {theta0:.6f} rad at t = {t[0]:g} s, {len(t)} times up to t = {t[-1]:g} s")
    if len(crossings) >= 2:
        period = float(np.mean(np.diff(crossings)))
        print(
            f"period: numerical {period:.6f} s, exact {exact:.6f} s "
            f"(error {100 * (period / exact - 1):+.2e} %), small-angle {small:.6f} s"
        )
    print(f"total energy: largest relative change {100 * drift:.4f} %")
    gap = np.linalg.norm(joints[:, 1], axis=1).max()
    print(f"pivot: largest distance of the joint from O {gap:.2e} m")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")))
