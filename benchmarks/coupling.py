"""Cost of two-way coupling (issue 22): the fibre step and the flow step, one-way and two-way.

The 100x100 cavity of tutorials/cavity (fiberIcoFoam, the flow solved, spun up to 0.5 s by
icoFoam: _cavity.py), thesis fibres of 7 segments (d = 50 um, l = 1 mm) placed `box` in the
mid-plane at the fluid velocity, one fibre step per flow step of 4 ms. The same case runs
with ``coupling { type none; }`` (one-way), ``twoWay`` semi-implicit (``implicit yes``, the
default) and ``twoWay`` explicit (``implicit no``), interleaved over the repeats. 1e4 fibres
are 1.9e-4 kg, 1.6 times the air in the cavity (mass loading 1.6; 3e4: 4.8).

Per run, from the ``fiberCloud: fibres ...`` log line of every flow step: the fibre step's
wall time per segment-step, which holds all of the coupling's work (of it the core phase,
with the deposit and the prediction, and the rest outside the sample, core and locate
phases, with the source's start and end, are shown too); and the
whole flow step's wall time, between the arrivals of consecutive ``ExecutionTime`` lines
(the flow solve with the source, the fibres, the rest). Medians over the flow steps after
the first three (start-up); the ratios two-way over one-way per repeat, then their median.
Target: the two-way fibre step at most 1.2 times the one-way one.

    .venv/bin/python benchmarks/coupling.py [--quick] [--repeats R]

prints a Markdown section (wall times: the machine is shared; the variants run one after
the other within each repeat).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cavity as K  # noqa: E402
import _common as C  # noqa: E402
import numpy as np  # noqa: E402

VARIANTS = {
    "one-way": "",
    "two-way semi-implicit": "coupling { type twoWay; implicit yes; }",
    "two-way explicit": "coupling { type twoWay; implicit no; }",
}
SKIP = 3  # flow steps left out at the start
FORCE = re.compile(r"coupling: force of the fibres on the fluid \(([^)]*)\) N")


def measure(
    base: Path, root: Path, n_fibres: int, coupling: str, steps: int
) -> tuple[float, float, float, float]:
    """(fibre step us per segment-step, flow step ms, core phase and the rest outside the
    sample/core/locate phases us per segment-step), medians over the steps after SKIP."""
    case = K.new_case(base, root / "case", steps)
    K.write_fibres(case, n_fibres, frozen=False)
    props = case / "constant" / "fiberCloudProperties"
    props.write_text(props.read_text().replace("fiberSets", f"{coupling}\nfiberSets", 1))
    lines = C.run_timestamped(["fiberIcoFoam", "-case", str(case)])
    log = "\n".join(ln for _, ln in lines)
    fibre = C.fiber_log_lines(log)
    arrivals = [t for t, ln in lines if ln.startswith("ExecutionTime")]
    if len(fibre) != steps or len(arrivals) != steps:
        raise RuntimeError(f"{len(fibre)} fibre lines, {len(arrivals)} steps:\n{log[-2000:]}")
    if bool(coupling) != bool(FORCE.search(log)):
        raise RuntimeError(f"coupling lines do not match the variant {coupling!r}")
    nseg = n_fibres * K.N_SEG
    step_us = C.median(f[0] / nseg * 1e6 for f in fibre[SKIP:])
    flow_ms = C.median(np.diff(arrivals)[SKIP - 1 :] * 1e3)
    core_us = C.median(f[2] / nseg * 1e6 for f in fibre[SKIP:])
    rest_us = C.median((f[0] - f[1] - f[2] - f[3]) / nseg * 1e6 for f in fibre[SKIP:])
    return step_us, flow_ms, core_us, rest_us


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    counts = (10000,) if args.quick else (10000, 30000)
    steps = 15 if args.quick else 25
    res: dict[tuple[int, str], list[tuple[float, float, float, float]]] = {}
    with tempfile.TemporaryDirectory(prefix="ff-coupling-") as tmp:
        root = Path(tmp)
        base = K.spin_up(root, 0.2 if args.quick else 0.5)
        for _ in range(args.repeats):
            for n in counts:
                for name, coupling in VARIANTS.items():
                    res.setdefault((n, name), []).append(measure(base, root, n, coupling, steps))

    print("## Two-way coupling: cost per step (benchmarks/coupling.py)\n")
    print(
        f"100x100 cavity, flow solved, fibres of {K.N_SEG} segments, {steps} flow steps of"
        f" {K.DT * 1e3:g} ms (the first {SKIP} left out), {args.repeats} interleaved"
        " repeats; wall times, medians; ratios against one-way per repeat:\n"
    )
    rows = []
    for n in counts:
        one = res[(n, "one-way")]
        for name in VARIANTS:
            xs = res[(n, name)]
            r_step = [x[0] / o[0] for x, o in zip(xs, one, strict=True)]
            r_flow = [x[1] / o[1] for x, o in zip(xs, one, strict=True)]
            rows.append(
                [
                    str(n),
                    name,
                    C.fmt(float(np.median([x[0] for x in xs]))),
                    C.fmt(float(np.median(r_step))),
                    f"{min(r_step):.3g}-{max(r_step):.3g}",
                    C.fmt(float(np.median([x[1] for x in xs]))),
                    C.fmt(float(np.median(r_flow))),
                    C.fmt(float(np.median([x[2] for x in xs]))),
                    C.fmt(float(np.median([x[3] for x in xs]))),
                ]
            )
    print(
        C.table(
            [
                "fibres",
                "coupling",
                "fibre step us/seg-step",
                "ratio",
                "ratio range",
                "flow step ms",
                "ratio",
                "core us",
                "rest us",
            ],
            rows,
        )
    )
    worst = max(
        float(
            np.median([x[0] / o[0] for x, o in zip(res[(n, v)], res[(n, "one-way")], strict=True)])
        )
        for n in counts
        for v in VARIANTS
        if v != "one-way"
    )
    verdict = "met" if worst <= 1.2 else "not met"
    print(
        f"\nTarget (two-way fibre step <= 1.2x one-way): {verdict}, largest median ratio"
        f" {worst:.3g}.\n"
    )
    print(C.stamp(C.command_line()))


if __name__ == "__main__":
    main()
