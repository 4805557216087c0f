"""Stability of two-way coupling at a mass loading of 10: semi-implicit against explicit.

The periodic box of tests/test_coupling.py (``_periodic_box``: 2 x 2 x 0.2 cm of air,
periodic in x and y, 10 x 10 x 1 cells, no walls, no gravity), 506 thesis fibres (d = 50 um,
l = 1 mm, 7 segments, 1380 kg/m3) at rest along x, uniform in y in the columns x = 1-12 mm:
mass loading phi = M/(rho V) = 10; the air at U0 = 0.1 m/s. Drag is the only force and
momentum is conserved, so the analytical end state is the common velocity U0/(1 + phi).
The fibres' translational response time is tau = m/a = 33 ms; fibre sub-steps of 0.2 tau
(``timeStep responseTime``), the same in every run.

For flow steps DT from 2 to 50 ms, each over 0.2 s (at least 4 steps), with
``coupling { type twoWay; implicit yes; }`` and ``implicit no``: did the run finish, and is
the mean fluid x-velocity of the fibres' cells (the columns x = 2-12 mm) free of
oscillation (its step-to-step change turns sign at most once: the fall, then the slow
recovery as the air between the fibre columns gives up momentum; turns counted where the
change exceeds 1e-3 of the whole fall U0 - U0/(1 + phi): the semi-implicit runs wiggle by
1e-5 of it on the plateau, the mixing with the air between the columns and the solver),
and never below the common velocity by more than 0.1 %? The largest DT passing per
variant; the one-cell model of docs/model.md 13.3 puts the explicit source's limit near
DT = 0.2 tau = 6.6 ms at phi = 10.
A plot (``--plot PATH``) of that velocity against time: one-way (the air keeps U0), the
semi-implicit source at 20 ms and the explicit source at 2, 5 and 10 ms.

    .venv/bin/python benchmarks/coupling_stability.py [--quick] [--plot PATH]

prints a Markdown section. ``--quick``: DT 2, 5, 10, 20, 50 ms only.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT / "tests"))

import _common as C  # noqa: E402
import numpy as np  # noqa: E402
from test_coupling import BOX, U0, _fibre_mass, _is_time, _periodic_box  # noqa: E402

from foamfiber._results import read_field  # noqa: E402

N_FIBRES = 506
T_END = 0.2
TAU = 0.033  # the fibres' translational response time m/a [s] (docs/model.md 13.3)


def near_fibres(case: Path) -> tuple[list[float], list[float], list[float]]:
    """Times [s], the mean fluid u_x of the columns x = 2-12 mm [m/s] and the fibres' mean
    v_x [m/s] (0 at t = 0) per written time."""
    import foamlib

    times, fluid, fibres = [], [], []
    for t in sorted((p for p in case.iterdir() if _is_time(p.name)), key=lambda p: float(p.name)):
        U = np.broadcast_to(np.asarray(foamlib.FoamFieldFile(t / "U").internal_field), (100, 3))
        ux = U[:, 0].reshape(10, 10)  # (y, x): blockMesh numbers x fastest
        times.append(float(t.name))
        fluid.append(float(ux[:, 1:6].mean()))
        lag = t / "lagrangian" / "fiberCloud" / "U"
        v = np.asarray(read_field(lag), dtype=float) if lag.exists() else np.zeros((1, 3))
        fibres.append(float(v[:, 0].mean()) if v.size else float("nan"))
    return times, fluid, fibres


def one_run(root: Path, implicit: str, dt: float, env: dict[str, str]) -> dict[str, object]:
    steps = max(4, round(T_END / dt))
    name = f"{implicit}-{dt * 1e3:g}ms"
    coupling = f"coupling {{ type twoWay; implicit {implicit}; }}" if implicit else ""
    case = _periodic_box(root, name, n_fibres=N_FIBRES, coupling=coupling, delta_t=dt, steps=steps)
    C.run(["blockMesh", "-case", str(case)], env=env)
    r = C.run(["fiberIcoFoam", "-case", str(case)], env=env, check=False)
    times, fluid, fibres = near_fibres(case)
    common = U0 / (1 + _fibre_mass(N_FIBRES) / (1.2 * BOX[0] * BOX[1] * BOX[2]))
    finished = r.returncode == 0
    # Oscillation: the step-to-step change of the fluid velocity changing sign more than
    # once (a fall and then the slow recovery of the fibres' cells from the air between
    # the fibre columns is one change)
    inc = np.diff(fluid)
    inc = inc[np.abs(inc) > 1e-3 * (U0 - common)]
    turns = int(np.count_nonzero(np.diff(np.sign(inc)) != 0))
    monotone = finished and turns <= 1 and min(fluid) >= common * 0.999
    return {
        "dt": dt,
        "finished": finished,
        "monotone": monotone,
        "times": times,
        "turns": turns,
        "fluid": fluid,
        "fibres": fibres,
        "common": common,
        "why": ""
        if finished
        else ("non-physical" if "non-physical" in r.stdout + r.stderr else f"exit {r.returncode}"),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--plot", type=Path, default=None)
    args = ap.parse_args()
    dts = (
        (0.002, 0.005, 0.01, 0.02, 0.05)
        if args.quick
        else (0.002, 0.003, 0.004, 0.005, 0.0066, 0.008, 0.01, 0.014, 0.02, 0.03, 0.05)
    )
    env = C.foam_env()
    res: dict[tuple[str, float], dict[str, object]] = {}
    with tempfile.TemporaryDirectory(prefix="ff-coupling-stab-") as tmp:
        root = Path(tmp)
        for dt in dts:
            for implicit in ("yes", "no"):
                res[(implicit, dt)] = one_run(root, implicit, dt, env)
        oneway = one_run(root, "", 0.02, env)

    phi = _fibre_mass(N_FIBRES) / (1.2 * BOX[0] * BOX[1] * BOX[2])
    print(
        "## Two-way coupling: stability at a mass loading of 10"
        " (benchmarks/coupling_stability.py)\n"
    )
    print(
        f"Periodic box, {N_FIBRES} thesis fibres, phi = {phi:.3g}, tau = {TAU * 1e3:g} ms, to"
        f" {T_END:g} s; common velocity U0/(1 + phi) = {U0 / (1 + phi):.5g} m/s. Fluid: mean"
        " u_x of the fibres' cells; no oscillation = its step-to-step change turns sign at most"
        " once (turns: how often) and it never falls 0.1 % below the common velocity; min and"
        " end: fluid and fibres over the common velocity.\n"
    )
    rows = []
    for dt in dts:
        for implicit, label in (("yes", "semi-implicit"), ("no", "explicit")):
            x = res[(implicit, dt)]
            fluid, fibres = x["fluid"], x["fibres"]
            assert isinstance(fluid, list) and isinstance(fibres, list)
            common = float(x["common"])  # type: ignore[arg-type]
            rows.append(
                [
                    f"{dt * 1e3:g}",
                    f"{dt / TAU:.2g}",
                    label,
                    "yes" if x["finished"] else f"no ({x['why']})",
                    "yes" if x["monotone"] else "no",
                    str(x["turns"]),
                    C.fmt(min(fluid) / common) if x["finished"] else "-",
                    C.fmt(fluid[-1] / common) if x["finished"] else "-",
                    C.fmt(fibres[-1] / common) if x["finished"] else "-",
                ]
            )
    print(
        C.table(
            [
                "DT ms",
                "DT/tau",
                "source",
                "finished",
                "no oscillation",
                "turns",
                "min fluid",
                "end fluid",
                "end fibres",
            ],
            rows,
        )
    )
    for implicit, label in (("yes", "semi-implicit"), ("no", "explicit")):
        ok = [dt for dt in dts if res[(implicit, dt)]["monotone"]]
        largest = f"{max(ok) * 1e3:g} ms ({max(ok) / TAU:.2g} tau)" if ok else "none"
        print(f"\nLargest DT passing, {label}: {largest} (of {dts[-1] * 1e3:g} ms tried)")
    print()
    print(C.stamp(C.command_line()))

    if args.plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(oneway["times"], oneway["fluid"], "k-", label="one-way (20 ms)")  # type: ignore[arg-type]
        curves = [("yes", 0.02, "semi-implicit 20 ms")] + [
            ("no", dt, f"explicit {dt * 1e3:g} ms") for dt in (0.002, 0.005, 0.01) if dt in dts
        ]
        for implicit, dt, label in curves:
            x = res[(implicit, dt)]
            ax.plot(x["times"], x["fluid"], ".-", label=label)  # type: ignore[arg-type]
        ax.axhline(U0 / (1 + phi), color="grey", ls=":", label="U0/(1 + phi)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("mean fluid $u_x$ in the fibres' cells [m/s]")
        ax.set_ylim(-0.05, 0.12)
        ax.set_title(f"mass loading {phi:.3g}, thesis fibres in air, tau = {TAU * 1e3:g} ms")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
