"""Parallel exchange layer: strong scaling 1 -> 2 ranks on the 200x200 cavity (issue 14).

What is measured: ``fiberParallelTest`` (applications/test/fiberParallelTest),
the exchange layer the fibre cloud will use under domain decomposition
(docs/parallel.md), on the cavity mesh of tutorials/cavity refined to 200x200
cells (graded), decomposed in two slabs (simple, x). Straight fibres of 7
segments of 1 mm (the benchmark cavity's fibres) are placed at random in the
middle 60 % of the cavity and translated K times by about one cell
(0.5 mm in x, 0.36 mm in y); after each move every segment is located (the
walk of fiberCloud::locate, continued across processor faces), fibres whose
segment 0 changed processor migrate whole, and the flow (u, Omega, E, cellPoint
of the project's interpolatedFlow) is sampled at every segment, remote
segments on the processor holding them.

Columns: the per-move wall time of locate, migrate and sample (the slowest
rank), their sum (the exchange-layer part of a fibre step), the parallel
efficiency of that sum t1 / (2 t2), the fraction of samples that are remote,
and the bytes received per move over all ranks (PstreamBuffers' receive
sizes). The fibre core's own step (stepBlock) is not in it: it is per fibre,
without any exchange, so it scales with the fibres per rank. np 1 and np 2 are
run side by side for each size, on this 2-core shared machine.

    .venv/bin/python benchmarks/parallel.py [--quick]
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402

SIZES = (10_000, 100_000)
N_SEG = 7
SEG_L = 1e-3 / 0.1  # 1 mm of the 0.1 m cavity
MOVE = 0.5e-3 / 0.1  # about one cell of the 200x200 mesh

_MOVE_LINE = re.compile(
    r"per move: locate (\S+) s, migrate (\S+) s, sample (\S+) s, remote samples (\S+), "
    r"bytes (\S+)"
)


def make_case(tmp: Path) -> Path:
    """The 200x200 cavity mesh, decomposed in two slabs."""
    case = tmp / "cavity200"
    shutil.copytree(C.CAVITY / "system", case / "system")
    (case / "constant").mkdir(parents=True)
    bmd = case / "system" / "blockMeshDict"
    bmd.write_text(bmd.read_text().replace("(100 100 1)", "(200 200 1)"))
    (case / "system" / "decomposeParDict").write_text(
        C.foam_header("dictionary", "decomposeParDict")
        + "numberOfSubdomains 2;\nmethod simple;\n"
        "simpleCoeffs { n (2 1 1); delta 0.001; }\n"
    )
    C.run(["blockMesh", "-case", str(case)])
    C.run(["decomposePar", "-force", "-case", str(case)])
    return case


def measure(case: Path, n_fibres: int, np_: int, moves: int) -> dict[str, float]:
    """One run of fiberParallelTest on np_ ranks; the per-move numbers."""
    cmd = [
        "fiberParallelTest", "-case", str(case), "-fibers", str(n_fibres),
        "-segments", str(N_SEG), "-moves", str(moves), "-length", f"{SEG_L:g}",
        "-move", f"{MOVE:g}", "-noWrite", "-sampleEveryMove",
    ]
    if np_ > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(np_), *cmd, "-parallel"]
    out = C.run(cmd).stdout
    m = _MOVE_LINE.search(out)
    if m is None:
        raise RuntimeError(f"no timing line in the output of {' '.join(cmd)}:\n{out[-2000:]}")
    locate, migrate, sample, remote, nbytes = (float(x) for x in m.groups())
    return {
        "locate": locate, "migrate": migrate, "sample": sample,
        "total": locate + migrate + sample, "remote": remote, "bytes": nbytes,
    }


def main(argv: list[str] | None = None) -> str:
    """Run the benchmark; return the Markdown section."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="fewer moves, 1e4 fibres only")
    args = p.parse_args(argv)
    moves = 3 if args.quick else 10
    sizes = SIZES[:1] if args.quick else SIZES
    rows = []
    with tempfile.TemporaryDirectory(prefix="foamfiber-parallel-") as tmp:
        case = make_case(Path(tmp))
        for n in sizes:
            one = measure(case, n, 1, moves)
            two = measure(case, n, 2, moves)
            eff = one["total"] / (2 * two["total"])
            for np_, r in ((1, one), (2, two)):
                rows.append([
                    f"{n:.0e}", np_, C.fmt(r["locate"]), C.fmt(r["migrate"]),
                    C.fmt(r["sample"]), C.fmt(r["total"]),
                    "" if np_ == 1 else f"{eff:.2f}",
                    f"{100 * r['remote']:.2f} %", f"{r['bytes'] / 1e3:.1f}",
                ])
    text = (
        "## Parallel exchange layer: 1 -> 2 ranks, 200x200 cavity\n\n"
        + C.table(
            ["fibres", "ranks", "locate [s/move]", "migrate [s/move]", "sample [s/move]",
             "exchange-layer step [s/move]", "efficiency", "remote samples",
             "kB received/move"],
            rows,
        )
        + "\n\n" + C.stamp(C.command_line()) + "\n"
    )
    print(text)
    return text


if __name__ == "__main__":
    main()
