"""Regime table and pictures of the flexibleShear run (docs/model.md 9.10).

Reads the fibre states fiberIcoFoam wrote (foamfiber.read_results), computes per
fibre set R/L(t) (end-to-end over contour length), its minimum, the strain at
the minimum and R/L at the end, classifies the flip (rigid rotation: min R/L >=
0.99; springy rotation: 0.7 .. 0.99; snake turn: below), runs the numpy
reference foamfiber.reference.forgacs_mason_study for the same S values and run
length, and writes

- regimes.md: the table, fiberIcoFoam and the reference side by side;
- images/endToEnd.png: R/L against gammadot t for every S (matplotlib);
- images/shapes.png: the fibre shapes at several gammadot t for one rigid, one
  springy and one snake case, each about its centre, with a scale bar
  (matplotlib).

Usage: python plotRegimes.py [CASE]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from foamfiber import read_results
from foamfiber import reference as ref
from foamfiber._case import read_dictionary
from foamfiber._regimes_post import SetRegime, case_regimes, regime_table

SHAPE_STRAINS = (0.0, 3.5, 4.5, 5.0, 5.5, 6.5, 12.0)  # gammadot t of the shape panel
REGIMES = ("rigid rotation", "springy rotation", "snake turn")


def _examples(regimes: list[SetRegime]) -> list[SetRegime]:
    """One set per regime: the middle one (by S) of the sets in that regime."""
    out = []
    for kind in REGIMES:
        sets = [g for g in regimes if g.regime == kind]
        if sets:
            out.append(sets[(len(sets) - 1) // 2])
    return out


def plot_end_to_end(regimes: list[SetRegime], path: Path) -> None:
    """R/L against gammadot t, one line per S."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5), dpi=120, layout="constrained")
    cmap = plt.get_cmap("viridis")
    for k, g in enumerate(regimes):
        ax.plot(
            g.strain,
            g.end_to_end,
            color=cmap(k / max(1, len(regimes) - 1)),
            label=f"S = {g.stiffness_ratio:.2g} ({g.regime.split()[0]})",
        )
    # the regime limits of docs/model.md 9.10
    ax.axhline(0.99, color="0.4", lw=0.8, ls="--")
    ax.axhline(0.7, color="0.4", lw=0.8, ls=":")
    ax.text(
        11.9, 0.985, "rigid / springy limit 0.99", ha="right", va="top", fontsize=8, color="0.3"
    )
    ax.text(11.9, 0.69, "springy / snake limit 0.7", ha="right", va="top", fontsize=8, color="0.3")
    ax.set_xlabel(r"$\dot\gamma t$")
    ax.set_ylabel("R / L")
    ax.set_title("End-to-end length over one flip (fiberIcoFoam)")
    ax.set_ylim(0.0, 1.05)
    ax.legend(fontsize=8, loc="lower left", ncol=2, title="bending ratio S (regime)")
    ax.grid(alpha=0.3)
    fig.savefig(path)
    plt.close(fig)


def plot_shapes(
    case: Path, examples: list[SetRegime], path: Path, *, shear: float, start: float
) -> None:
    """Fibre shapes over time: a row per example set, a column per gammadot t (matplotlib).

    Each shape is drawn about its own centre (the mean of its joints) at the
    same scale in every panel, with a 5 mm scale bar in the first.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = read_results(case, initial=True)
    colours = {"rigid rotation": "#0072b2", "springy rotation": "#e69f00", "snake turn": "#d55e00"}
    n_rows, n_cols = len(examples), len(SHAPE_STRAINS)
    fig, axes = plt.subplots(
        n_rows,
        n_cols,
        figsize=(1.6 * n_cols + 1.2, 1.7 * n_rows + 0.6),
        dpi=150,
        squeeze=False,
        layout="constrained",
    )
    half = 11e-3  # [m] half width of a panel (the fibre is 20 mm long)
    for row, g in enumerate(examples):
        s = res[g.name]
        joints = s.joints()[:, 0]  # (T, N + 1, 3)
        strain = shear * (s.times - start)
        for col, gt in enumerate(SHAPE_STRAINS):
            ax = axes[row, col]
            ax.set_xlim(-half, half)
            ax.set_ylim(-half, half)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for side in ax.spines.values():
                side.set_color("0.8")
            if row == 0:
                ax.set_title(rf"$\dot\gamma t = {gt:g}$", fontsize=10)
            if col == 0:
                ax.set_ylabel(f"S = {g.stiffness_ratio:.2g}\n{g.regime}", fontsize=9)
            if gt > strain[-1] + 1e-6:
                continue
            k = int(np.argmin(np.abs(strain - gt)))
            p = joints[k, :, :2] - joints[k, :, :2].mean(axis=0)
            ax.plot(p[:, 0], p[:, 1], "-", color=colours[g.regime], lw=2.5, solid_capstyle="round")
    # scale bar: 5 mm in the first panel
    ax = axes[-1, 0]
    x0, y0 = -0.8 * half, -0.85 * half
    ax.plot([x0, x0 + 5e-3], [y0, y0], "k-", lw=2)
    ax.text(x0 + 2.5e-3, y0 + 0.06 * half, "5 mm", ha="center", va="bottom", fontsize=8)
    fig.suptitle("Fibre shapes over one flip in simple shear (each about its centre)", fontsize=11)
    fig.savefig(path)
    plt.close(fig)


def main(case: Path) -> int:
    """Write regimes.md and the pictures; print the table."""
    t0 = time.perf_counter()
    regimes = case_regimes(case)
    control = read_dictionary(case / "system" / "controlDict")
    props = read_dictionary(case / "constant" / "fiberCloudProperties")
    shear = float(np.asarray(props["flow"]["G"], dtype=float)[1])
    strain_step = shear * float(control["deltaT"])
    strain = regimes[0].strain[-1]
    t1 = time.perf_counter()
    rows = ref.forgacs_mason_study(
        [g.stiffness_ratio for g in regimes], strain=strain, strain_step=strain_step
    )
    t2 = time.perf_counter()
    write_every = regimes[0].strain[1] - regimes[0].strain[0] if regimes[0].strain.size > 1 else 0
    critical = ref.forgacs_mason_critical_ratio(20e-3 / 50e-6)
    text = (
        "# Forgacs-Mason regimes (tutorials/flexibleShear)\n\n"
        f"One flip in simple shear, gammadot t = 0 .. {strain:.3g}, gammadot dt = "
        f"{strain_step:.3g}. fiberIcoFoam: R/L at the write times (every gammadot t = "
        f"{write_every:.3g}); reference: foamfiber.reference.forgacs_mason_study, the numpy "
        "model, R/L after every step. Rigid rotation: min R/L >= 0.99; springy rotation: "
        "0.7 <= min R/L < 0.99; snake turn: below (docs/model.md 9.10). gammadot t at min: "
        "'-' for min R/L >= 0.9995 (no distinct minimum).\n\n"
        + regime_table(regimes, rows)
        + f"\nForgacs-Mason buckling threshold S_c = pi/(32 (ln(2 r_p) - 1.75)) = {critical:.3g} "
        "for r_p = 400.\n"
    )
    (case / "regimes.md").write_text(text)
    print(text)
    images = case / "images"
    images.mkdir(exist_ok=True)
    plot_end_to_end(regimes, images / "endToEnd.png")
    plot_shapes(
        case,
        _examples(regimes),
        images / "shapes.png",
        shear=shear,
        start=float(control.get("startTime", 0.0)),
    )
    t3 = time.perf_counter()
    print(
        f"times: results {t1 - t0:.1f} s, reference study {t2 - t1:.1f} s, pictures {t3 - t2:.1f} s"
    )
    agree = all(r.regime == g.regime for r, g in zip(rows, regimes, strict=True))
    print("regimes agree with the reference" if agree else "REGIMES DIFFER from the reference")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()))
