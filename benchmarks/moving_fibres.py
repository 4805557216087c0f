"""Cost per step of many moving fibres, early and late in a run (issue 13).

The 100x100 cavity with the frozen flow of tutorials/cavity at t = 1 s (the
vortex carries the fibres round the cavity and mixes them), F straight fibres
of 7 segments placed `box` in the mid-plane (benchmarks/_cavity.py), wall
rebound, cellPoint U and grad(U); fiberIcoFoam runs S steps and writes
nothing. Per step: the wall time of the fiberCloud log line ("fibre step X
s", sample + core + locate), median over a window of steps around step 10 and
around the last step. Two runs side by side: the solver as built (fibres put
in mesh order every fiberCloud::sortInterval flow steps) and with
FOAMFIBER_NO_SORT set (memory order of the placement kept, as before issue
13). Target: the per-step cost at step 1000 within 1.2x of step 10.

    .venv/bin/python benchmarks/moving_fibres.py [--quick]

(full: 1e5 fibres, 1000 steps, about 8 minutes on 2 cores; --quick: 2e4
fibres, 200 steps) prints a Markdown section.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cavity as K  # noqa: E402
import _common as C  # noqa: E402
import numpy as np  # noqa: E402

WINDOW = 10     # steps in each median window


def run_case(base: Path, case: Path, n_fibres: int, n_steps: int,
             sort: bool) -> np.ndarray:
    """(total, sample, core, locate) wall seconds of every step's log line."""
    K.new_case(base, case, n_steps)
    K.write_fibres(case, n_fibres, frozen=True)
    env = dict(C.foam_env())
    if not sort:
        env["FOAMFIBER_NO_SORT"] = "1"
    else:
        env.pop("FOAMFIBER_NO_SORT", None)
    res = C.run(["fiberIcoFoam", "-case", str(case)], env=env)
    lines = np.array(C.fiber_log_lines(res.stdout))
    shutil.rmtree(case)
    if len(lines) != n_steps:
        raise RuntimeError(f"{len(lines)} fibre log lines for {n_steps} steps")
    return lines


def window(lines: np.ndarray, step: int) -> np.ndarray:
    """Median of each phase over WINDOW steps ending at `step` (1-based)."""
    lo = max(0, step - WINDOW)
    return np.median(lines[lo:step], axis=0)


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2e4 fibres, 200 steps")
    args = ap.parse_args(argv)
    cmd = C.command_line()
    n_fibres, n_steps = (20000, 200) if args.quick else (100000, 1000)
    early = 10 + WINDOW // 2
    rows = []
    res: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="ff-moving-") as tmpd:
        tmp = Path(tmpd)
        base = K.spin_up(tmp, 1.0)
        for label, sort in (("mesh order (sorted)", True),
                            ("placement order (FOAMFIBER_NO_SORT)", False)):
            lines = run_case(base, tmp / "moving", n_fibres, n_steps, sort)
            a, b = window(lines, early), window(lines, n_steps)
            res[label] = dict(early=a[0], late=b[0], ratio=b[0] / a[0])
            for name, i in (("step", 0), ("sample", 1), ("core", 2), ("locate", 3)):
                rows.append((label, name, a[i], b[i], b[i] / a[i] if a[i] > 0 else ""))
    sorted_ratio = res["mesh order (sorted)"]["ratio"]
    out = ["## 8. Moving fibres: cost per step over a run\n"]
    out.append(
        f"The 100x100 cavity with the frozen flow of t = 1 s, {n_fibres} fibres of "
        f"{K.N_SEG} segments ({n_fibres * K.N_SEG} segments) placed `box` in the "
        f"mid-plane, {n_steps} steps of {K.DT:g} s, wall rebound, cellPoint U and "
        "grad(U). Wall seconds per step from the fiberCloud log line, median over "
        f"{WINDOW} steps ending at step {early} (\"early\") and at step {n_steps} "
        "(\"late\"); the same case run as built (fibres sorted into mesh order every "
        "fiberCloud::sortInterval flow steps, back in fibre-id order at write times) "
        "and with FOAMFIBER_NO_SORT (placement order kept), one after the other. "
        f"Target: late/early <= 1.2 as built: **{C.fmt(sorted_ratio)}**.\n")
    out.append(C.table(["memory order", "phase", "early [s/step]", f"step {n_steps} [s/step]",
                        "late / early"], rows))
    out.append("\n" + C.stamp(cmd) + "\n")
    RESULTS.update(res=res, ratio=sorted_ratio, quick=args.quick)
    return "\n".join(out)


RESULTS: dict = {}

if __name__ == "__main__":
    if os.environ.get("FOAMFIBER_NO_SORT"):
        sys.exit("moving_fibres.py: unset FOAMFIBER_NO_SORT (the script sets it per run)")
    print(main())
