"""Cost of the contacts (issue 21): the interaction phase against the rest of the fibre step.

The imposedShear box (10^3 cells of 1 cm) with the linear shear u = 10 (y - 0.05) e_x,
fibres of three 1 mm segments (d = 50 um, L/d = 60) placed at random in a cube about the
box centre, a third along x, y and z, at the crowding factor
N = (2/3) C_v (L/d)^2 = (pi/6) n L^3 (Kerekes), n the number density: the cube's side
follows from the fibre count and N. Frictional contacts (kn 1e-3 N/m, range 1 um, mu 0.3;
the law's step limit 0.36 ms), fibre sub-steps of 0.1 ms, 10 per flow step of 1 ms, 6
flow steps; the first is left out (start-up). From the fiberCloud log line of each flow
step: the fibre step's wall time and its contacts part (gather, exchange, search, law),
per segment-step, median over the steps.

(a) the same placement with ``contacts { type none; }`` and ``frictional``, interleaved,
    at N = 1, 16, 60, 100 (1e4 fibres): the step with contacts over the step without
    (target at N = 60: at most 2);
(b) N = 16 at 1e4, 3e4, 1e5 fibres (``--quick``: 3e3, 1e4): the contact phase per
    segment-step against the smallest count (target: within 1.2x, linear in the count);
(c) 1 and 2 ranks (simple 2x1 decomposition, cut through the cube) at N = 16 with 3e4
    fibres (``--quick``: 1e4): the fibre step's wall time, serial over parallel.

    .venv/bin/python benchmarks/contacts.py [--quick] [--repeats R]

prints a Markdown section (the machine is shared: ratios are measured side by side, in
one run, interleaved over the repeats).
"""

from __future__ import annotations

import argparse
import math
import re
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
import numpy as np  # noqa: E402

L, D, SEG = 3e-3, 50e-6, 3
CENTRE = 0.05
STEPS = 6
LINE = re.compile(
    r"fibre step ([0-9.eE+-]+) s \((\d+) x [0-9.eE+-]+ s; sample [0-9.eE+-]+, "
    r"core [0-9.eE+-]+, locate [0-9.eE+-]+(?:, contacts ([0-9.eE+-]+))?\)"
)
CONTACTS = (
    "contacts { type frictional; kn 1e-3; range 1e-6; restitution 0.5; muStatic 0.3; }"
)
DECOMPOSE = """FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 2;
method simple;
simpleCoeffs { n (2 1 1); delta 0.001; }
"""


def side(n_fibres: int, crowding: float) -> float:
    """Side [m] of the cube holding n_fibres at the crowding factor N = (pi/6) n L^3."""
    n = 6 * crowding / (math.pi * L**3)
    return float((n_fibres / n) ** (1 / 3))


def properties(n_fibres: int, crowding: float, contacts: bool) -> str:
    a = side(n_fibres, crowding)
    lo, hi = CENTRE - a / 2, CENTRE + a / 2
    sets = []
    for k, direction in enumerate(("(1 0 0)", "(0 1 0)", "(0 0 1)")):
        count = n_fibres // 3 + (1 if k < n_fibres % 3 else 0)
        sets.append(
            f"""    s{k}
    {{
        shape straight; direction {direction};
        placement {{ type box; count {count}; min ({lo:.9g} {lo:.9g} {lo:.9g});
            max ({hi:.9g} {hi:.9g} {hi:.9g}); seed {k + 1}; }}
    }}
"""
        )
    return (
        C.foam_header("dictionary", "fiberCloudProperties")
        + f"""
rhoFluid 1.2;
flow {{ type linear; U0 (-0.5 0 0); G (0 10 0 0 0 0 0 0 0); }}
timeStep {{ type fixed; deltaT 1e-4; maxSubSteps 100; }}
wallInteraction rebound;
output {{ vtk false; log true; }}
{CONTACTS if contacts else ""}
fiberDefaults
{{
    segments {SEG}; d {D:g}; l {L / SEG:g}; rho 1380;
    forces (viscousDrag dynamicDrag strainTorque);
    rotationalInertia cylinder; initialVelocity fluid;
}}
fiberSets
{{
{"".join(sets)}}}
"""
    )


def new_case(root: Path, name: str) -> Path:
    case = root / name
    shutil.copytree(C.ROOT / "tutorials" / "imposedShear", case)
    if (case / "0.orig").is_dir() and not (case / "0").exists():
        shutil.copytree(case / "0.orig", case / "0")
    cd = case / "system" / "controlDict"
    for key, value in (
        ("endTime", f"{STEPS * 1e-3:g}"), ("deltaT", "1e-3"), ("writeInterval", "1000"),
    ):
        C.set_foam_entry(cd, key, value)
    C.run(["blockMesh", "-case", str(case)])
    return case


def measure(case: Path, n_fibres: int, crowding: float, contacts: bool, np_: int = 1
            ) -> tuple[float, float]:
    """(fibre step, contact phase) wall us per segment-step, median over the flow steps
    after the first."""
    (case / "constant" / "fiberCloudProperties").write_text(
        properties(n_fibres, crowding, contacts)
    )
    for p in case.glob("processor*"):
        shutil.rmtree(p)
    if np_ == 1:
        out = C.run(["fiberIcoFoam", "-case", str(case)]).stdout
    else:
        (case / "system" / "decomposeParDict").write_text(DECOMPOSE)
        C.run(["decomposePar", "-force", "-case", str(case)])
        out = C.run(
            ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(np_),
             "fiberIcoFoam", "-parallel", "-case", str(case)]
        ).stdout
    rows = [(float(m[0]), int(m[1]), float(m[2] or 0)) for m in LINE.findall(out)][1:]
    if len(rows) < STEPS - 2:
        raise RuntimeError(f"{len(rows)} fibre log lines in {case}:\n{out[-2000:]}")
    nseg = n_fibres * SEG
    total = C.median(r[0] / (r[1] * nseg) for r in rows) * 1e6
    phase = C.median(r[2] / (r[1] * nseg) for r in rows) * 1e6
    return total, phase


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    n_a = 3000 if args.quick else 10000
    counts = (3000, 10000) if args.quick else (10000, 30000, 100000)
    n_c = 10000 if args.quick else 30000
    crowdings = (1.0, 16.0, 60.0, 100.0)

    with tempfile.TemporaryDirectory(prefix="ff-contacts-") as tmp:
        case = new_case(Path(tmp), "box")
        a: dict[tuple[float, bool], list[tuple[float, float]]] = {}
        b: dict[int, list[tuple[float, float]]] = {}
        c: dict[int, list[tuple[float, float]]] = {}
        for _ in range(args.repeats):
            for nc in crowdings:
                for on in (False, True):
                    a.setdefault((nc, on), []).append(measure(case, n_a, nc, on))
            for n in counts:
                b.setdefault(n, []).append(measure(case, n, 16.0, True))
            for np_ in (1, 2):
                c.setdefault(np_, []).append(measure(case, n_c, 16.0, True, np_))

    def med(xs: list[tuple[float, float]], i: int) -> float:
        return float(np.median([x[i] for x in xs]))

    print("## Contacts: cost of the interaction phase (benchmarks/contacts.py)\n")
    print(f"(a) {n_a} fibres of {SEG} segments, L/d = {L / D:g}, wall us per segment-step:\n")
    rows = []
    for nc in crowdings:
        off, on = a[(nc, False)], a[(nc, True)]
        ratios = [y[0] / x[0] for x, y in zip(off, on, strict=True)]
        rows.append([
            f"{nc:g}", C.fmt(med(off, 0)), C.fmt(med(on, 0)), C.fmt(med(on, 1)),
            C.fmt(float(np.median(ratios))),
        ])
    print(C.table(
        ["N", "step, no contacts", "step, contacts", "of which contacts", "ratio"], rows
    ))
    print(f"\n(b) N = 16, contact phase per segment-step against {counts[0]} fibres:\n")
    base = b[counts[0]]
    rows = []
    for n in counts:
        ratios = [y[1] / x[1] for x, y in zip(base, b[n], strict=True)]
        rows.append([str(n), C.fmt(med(b[n], 1)), C.fmt(med(b[n], 0)),
                     C.fmt(float(np.median(ratios)))])
    print(C.table(["fibres", "contacts us", "step us", "contacts / smallest"], rows))
    print(f"\n(c) N = 16, {n_c} fibres, 1 and 2 ranks (wall us per segment-step of the whole"
          " cloud, rank 0's clock):\n")
    speed = [x[0] / y[0] for x, y in zip(c[1], c[2], strict=True)]
    print(C.table(
        ["ranks", "step us", "contacts us"],
        [[str(k), C.fmt(med(c[k], 0)), C.fmt(med(c[k], 1))] for k in (1, 2)],
    ))
    print(f"\nspeed-up 1 -> 2 ranks: {C.fmt(float(np.median(speed)))} (median of "
          f"{args.repeats} interleaved repeats)\n")
    print(C.stamp(C.command_line()))


if __name__ == "__main__":
    main()
