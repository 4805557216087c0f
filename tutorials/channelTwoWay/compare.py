#!/usr/bin/env python3
"""One-way against two-way coupling in the channelTwoWay tutorial.

Reads ``runs/oneWay`` and ``runs/twoWay`` (made by ``Allrun``) and writes

``images/U_oneWay_twoWay_t<time>.png``
    |U| [m/s] of both runs at each written time, on one colour scale, with the
    fibres' segment centres over it, and their difference (two-way less one-way).
``images/pressureDrop.png``
    The pressure drop, inlet mean less outlet mean of the kinematic pressure
    [m2/s2] (the surfaceFieldValue function objects of ``system/controlDict``,
    every step) of both runs against time; below, the x-force of the fibres on the
    fluid and of the fluid on the fibres from the two-way log's ``coupling:`` lines
    [N], and the extra pressure drop that carries the first, ``-F_x/(rho A)``.
``pressureDrop.dat``
    The same, every 10 steps: time [s], the pressure drops [m2/s2] and their
    difference, ``-F_x/(rho A)`` [m2/s2], the two forces and their sum [N].

Usage: ``python compare.py [CASE]`` (default: this folder).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

RHO = 1.2  #: air [kg/m3] (constant/fiberCloudProperties rhoFluid)
AREA = 0.02 * 0.002  #: channel cross-section [m2]
NX, NY = 100, 10  #: cells per block (two blocks, lower and upper half)
LENGTH, HEIGHT = 0.2, 0.02  #: [m]

FORCE = re.compile(
    r"coupling: force of the fibres on the fluid \(([^)]*)\) N, of the fluid on the fibres"
    r" \(([^)]*)\) N \(sum \(([^)]*)\)\)"
)


def pressure_drop(run: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the times [s], shape (T,), and the pressure drop [m2/s2], shape (T,).

    The pressure drop is the inlet's area mean less the outlet's of the kinematic pressure.
    """
    cols = {}
    for name in ("pInlet", "pInletFibres", "pOutlet"):
        data = np.loadtxt(run / "postProcessing" / name / "0" / "surfaceFieldValue.dat")
        cols[name] = np.atleast_2d(data)
    t = cols["pOutlet"][:, 0]
    # The two halves of the inlet have the same area: their mean is the inlet's
    p_in = 0.5 * (cols["pInlet"][:, 1] + cols["pInletFibres"][:, 1])
    return t, p_in - cols["pOutlet"][:, 1]


def forces(run: Path) -> NDArray[np.float64]:
    """Return the coupling forces per flow step, shape (T, 3, 3) [N].

    Per step: the force of the fibres on the fluid, that of the fluid on the fibres and
    their sum as the cloud formed it (no rows without coupling lines).
    """
    text = (run / "log.fiberIcoFoam").read_text()
    rows = [[[float(x) for x in g.split()] for g in groups] for groups in FORCE.findall(text)]
    return np.array(rows, dtype=float).reshape(-1, 3, 3)


def speed(run: Path, time: str) -> NDArray[np.float64]:
    """Return |U| [m/s] on the cells, shape (2 NY, NX), row 0 at the bottom wall."""
    import foamlib

    U = np.asarray(foamlib.FoamFieldFile(run / time / "U").internal_field, dtype=float)
    mag = np.linalg.norm(np.broadcast_to(U, (2 * NX * NY, 3)), axis=1)
    return np.vstack([mag[: NX * NY].reshape(NY, NX), mag[NX * NY :].reshape(NY, NX)])


def centres(run: Path, time: str) -> NDArray[np.float64]:
    """Return the segment centres of the fibres in the channel, shape (F N, 3) [m]."""
    from foamfiber._results import read_state

    state = read_state(run, time)
    pts = [s.centre.reshape(-1, 3) for s in state.values()]
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def main(case: Path) -> None:
    """Write the pictures and the table of the module docstring."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    one, two = case / "runs" / "oneWay", case / "runs" / "twoWay"
    images = case / "images"
    images.mkdir(exist_ok=True)

    t1, dp1 = pressure_drop(one)
    t2, dp2 = pressure_drop(two)
    f = forces(two)
    n = min(len(t1), len(t2), len(f))
    t, dp1, dp2, f = t1[:n], dp1[:n], dp2[:n], f[:n]
    extra = -f[:, 0, 0] / (RHO * AREA)

    rows = [
        f"{t[i]:8.3f} {dp1[i]:10.5f} {dp2[i]:10.5f} {dp2[i] - dp1[i]:10.5f} {extra[i]:10.5f}"
        f" {f[i, 0, 0]:12.5e} {f[i, 1, 0]:12.5e} {f[i, 2, 0]:10.2e}"
        for i in range(min(9, n - 1), n, 10)
    ]
    header = (
        "# channelTwoWay: pressure drop (inlet mean - outlet mean of p/rho) [m2/s2] and the\n"
        "# x-forces of the two-way run's coupling log lines [N]; A = 4e-5 m2, rho = 1.2\n"
        "#   time    dp 1-way   dp 2-way       diff -Fx/(rho A)  Fx on fluid Fx on fibres"
        "        sum"
    )
    (case / "pressureDrop.dat").write_text(header + "\n" + "\n".join(rows) + "\n")

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    ax.plot(t, dp1, label="one-way")
    ax.plot(t, dp2, label="two-way")
    ax.plot(t, dp1 + extra, "k:", label="one-way + $-F_x/(\\rho A)$")
    ax.set_ylabel("pressure drop $\\Delta p/\\rho$ [m$^2$/s$^2$]")
    # The first step starts the air impulsively (U L/DT = 50 m2/s2): off the scale
    later = t > 0.005
    ax.set_ylim(0, 1.15 * float(max(dp1[later].max(), dp2[later].max())))
    ax.legend()
    ax.set_title("inlet mean less outlet mean of the kinematic pressure (first step off the scale)")
    bx.plot(t, f[:, 0, 0], label="fibres on fluid")
    bx.plot(t, f[:, 1, 0], "--", label="fluid on fibres")
    bx.set_xlabel("t [s]")
    bx.set_ylabel("$F_x$ [N]")
    bx.legend()
    fig.tight_layout()
    fig.savefig(images / "pressureDrop.png", dpi=110)
    plt.close(fig)

    times = sorted(
        (p.name for p in two.iterdir() if re.fullmatch(r"[0-9.e-]+", p.name) and p.name != "0"),
        key=float,
    )
    for time in times:
        s1, s2 = speed(one, time), speed(two, time)
        vmax = max(s1.max(), s2.max())
        fig, axes = plt.subplots(3, 1, figsize=(10, 6.5), sharex=True)
        extent = (0, LENGTH, 0, HEIGHT)
        for a, s, run, title in ((axes[0], s1, one, "one-way"), (axes[1], s2, two, "two-way")):
            im = a.imshow(s, origin="lower", extent=extent, vmin=0, vmax=vmax, aspect="auto")
            c = centres(run, time)
            a.plot(c[:, 0], c[:, 1], ".", color="w", ms=1.5)
            a.set_title(f"{title}: |U| [m/s] and the segment centres, t = {time} s")
            a.set_ylabel("y [m]")
            fig.colorbar(im, ax=a)
        diff = s2 - s1
        lim = float(np.abs(diff).max()) or 1.0
        im = axes[2].imshow(
            diff, origin="lower", extent=extent, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto"
        )
        axes[2].set_title("two-way less one-way |U| [m/s]")
        axes[2].set_xlabel("x [m]")
        axes[2].set_ylabel("y [m]")
        fig.colorbar(im, ax=axes[2])
        fig.tight_layout()
        fig.savefig(images / f"U_oneWay_twoWay_t{time}.png", dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)
