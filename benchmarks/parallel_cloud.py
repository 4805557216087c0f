#!/usr/bin/env python3
"""Parallel fibre cloud: strong scaling of fiberIcoFoam 1 -> 2 ranks on the 200x200 cavity.

What is measured: the whole solver (``fiberIcoFoam``, flow solved, fibres
one-way coupled) serially and under ``mpirun -np 2 fiberIcoFoam -parallel``
after ``decomposePar -force`` (method simple, ``n (2 1 1)``: two slabs in x,
equal cell counts; the mesh is graded, so the interface lies at x = 69.2 mm,
not in the middle). The case is the cavity tutorial (tutorials/cavity) refined
to 200x200 cells, its flow time step halved to 2 ms (maximum Courant number
about 0.8 as in the tutorial) and spun up by icoFoam from rest to 0.5 s, so
that the fibres move (about a cell per step in the middle). Fibres of the
tutorial's kind: straight, 7 segments, d 50 um, l 1 mm, 1380 kg/m3, along
(1 1 0), ``placement box`` (uniform random centres of mass in a box of the
mid-plane), the flow velocity at the start:

- ``balanced``: x within +-20 mm of the interface (shifted by 2.1 mm so that
  the segments 0, which decide the owner, split 50/50), y in [20, 80] mm;
- ``middle``: the middle 60 % of the cavity, [20, 80]^2 mm (the box of
  docs/parallel.md section 9): 86 % of the fibres start on rank 0, since
  decomposePar balances cells, not fibres (1e5 fibres only).

Per run: ``W`` warm-up flow steps, ``M`` measured ones and a last step that
writes the state (not measured; from it the owner split at the end is counted:
the segments 0 in each processor's folder). Columns, medians over the measured
steps, then over the repeats: the fibre step ``T`` of the fiberCloud log line
(wall time of the master, all of ``fiberCloud::evolve``: carrier-flow update,
sample, core, locate with migration, sort) and its sample/core/locate parts;
the whole flow step from OpenFOAM's ``ExecutionTime`` differences (CPU time of
the master, which includes Open MPI's busy waiting) and from the arrival times
of those lines (wall); speed-up T1/T2 and efficiency T1/(2 T2) of both; the
remote share of the samples, the kB (1024 bytes) received per flow step over
all processors and the bytes per remote segment and step. Each repeat runs
every (placement, fibres) pair serially and in parallel one after the other,
the order alternating between repeats, so that the load of the shared machine
hits both alike.

    .venv/bin/python benchmarks/parallel_cloud.py [--quick] [--repeats R]

About 4 minutes on the 2 cores when quiet, up to twice that under load
(``--quick``: 1e4 balanced fibres, one repeat, a short spin-up, under 20 s).
Not part of the test suite.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cavity as K  # noqa: E402
import _common as C  # noqa: E402

from foamfiber._results import read_field  # noqa: E402

N_CELLS = 200              # cells per direction (the tutorial: 100)
GRADING = 0.2              # the tutorial's simpleGrading in x and y
SIDE = 0.1                 # cavity side [m]
DT = 0.002                 # flow time step [s] (the tutorial's 4 ms, halved with the cells)
N_SEG, D, L, RHO = 7, 50e-6, 1e-3, 1380.0   # the tutorial's fibres
Z_MID = 0.005              # mid-plane of the one-cell-deep mesh [m]
SIZES = (10_000, 100_000)
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]

#: for run_all.py's targets row: {"derived": {(placement, fibres): {...}}, "quick": bool}
RESULTS: dict[str, object] = {}

_REMOTE = re.compile(r"remote samples ([0-9.eE+-]+) %, received ([0-9.eE+-]+) kB")
_FIBRES = re.compile(r"fiberCloud: fibres (\d+) \(removed (\d+), escaped (\d+), stuck (\d+)\)")
_STARTUP = re.compile(
    r"fiberCloud start-up: sets ([0-9.eE+-]+) s, locate ([0-9.eE+-]+) s, "
    r"flow and initial velocities ([0-9.eE+-]+) s"
)
_EXEC = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s")


def interface_x() -> float:
    """x [m] of the face between cells 100 and 101 of the graded 200 cells: the
    interface of the two slabs of ``simple (2 1 1)`` (equal cell counts)."""
    r = GRADING ** (1 / (N_CELLS - 1))     # ratio of neighbouring cell sizes
    return float(SIDE * (1 - r ** (N_CELLS // 2)) / (1 - r ** N_CELLS))


def boxes() -> dict[str, tuple[tuple[float, float], tuple[float, float]]]:
    """Placement boxes of the fibres' centres of mass: name -> ((xmin, xmax), (ymin, ymax)) [m]."""
    # segment 0 of a straight fibre along (1 1 0) lies 3 l / sqrt(2) below its centre in x
    x0 = interface_x() + 3 * L / math.sqrt(2)
    return {
        "balanced": ((x0 - 0.02, x0 + 0.02), (0.02, 0.08)),
        "middle": ((0.02, 0.08), (0.02, 0.08)),
    }


def make_case(tmp: Path, t_spin: float) -> Path:
    """The 200x200 cavity, spun up by icoFoam to ``t_spin`` (its time 0), decomposed."""
    case = K.spin_up(tmp, t_spin, cells=N_CELLS, delta_t=DT, name="cavity200")
    (case / "system" / "decomposeParDict").write_text(
        C.foam_header("dictionary", "decomposeParDict")
        + "numberOfSubdomains 2;\nmethod simple;\n"
        "simpleCoeffs { n (2 1 1); delta 0.001; }\n"
    )
    C.run(["decomposePar", "-force", "-case", str(case)])
    # the interface of the slabs where interface_x() puts it (points of processor 1)
    pts = read_field(case / "processor1" / "constant" / "polyMesh" / "points")
    if abs(float(pts[:, 0].min()) - interface_x()) > 1e-9:
        raise RuntimeError(f"processor 1 starts at x = {pts[:, 0].min()}, "
                           f"not at {interface_x()}")
    return case


def set_run(case: Path, n_steps: int) -> None:
    """controlDict: from 0, ``n_steps`` flow steps, a write at the last one only."""
    cd = case / "system" / "controlDict"
    for k, v in (("application", "fiberIcoFoam"), ("startFrom", "startTime"),
                 ("startTime", "0"), ("endTime", f"{n_steps * DT:.10g}"),
                 ("writeControl", "timeStep"), ("writeInterval", str(n_steps))):
        C.set_foam_entry(cd, k, v)


def write_fibres(case: Path, n_fibres: int, box: tuple[tuple[float, float], tuple[float, float]]
                 ) -> None:
    """constant/fiberCloudProperties: ``n_fibres`` of the tutorial's kind in ``box``."""
    (x0, x1), (y0, y1) = box
    props = C.foam_header("dictionary", "fiberCloudProperties", "constant") + f"""
rhoFluid        1.2;
flow {{ type interpolated; interpolationSchemes {{ U cellPoint; }} }}
timeStep {{ type flow; }}
wallInteraction rebound;
output {{ vtk false; log true; }}
fiberSets
{{
    fibres
    {{
        segments {N_SEG}; d {D}; l {L}; rho {RHO};
        forces (viscousDrag dynamicDrag strainTorque); cD 1; rotationalInertia cylinder;
        initialVelocity fluid;
        shape straight; direction (1 1 0);
        placement
        {{
            type box; count {n_fibres}; seed 1;
            min ({x0:.6g} {y0:.6g} {Z_MID}); max ({x1:.6g} {y1:.6g} {Z_MID});
        }}
    }}
}}
"""
    (case / "constant" / "fiberCloudProperties").write_text(props)


@dataclass
class Result:
    """Medians over the measured steps of one run (seconds; remote in %, kB per step)."""

    fibre: float
    sample: float
    core: float
    locate: float
    cpu: float
    wall: float
    remote: float
    kb: float
    n_sub: int
    startup: float
    share0: float                       # fraction of the fibres owned by rank 0 at the end
    counts: tuple[int, int, int, int]   # last log line: fibres, removed, escaped, stuck


def _clean(case: Path) -> None:
    """Remove what a run wrote (times other than 0, in the case and the processors)."""
    for base in (case, *case.glob("processor*")):
        for p in base.iterdir():
            if p.is_dir() and p.name not in ("0", "constant", "system") \
                    and not p.name.startswith("processor"):
                shutil.rmtree(p)


def _owner_share(case: Path, np_: int, n_fibres: int) -> float:
    """Fraction of the fibres whose segment 0 lies in rank 0's part at the written time."""
    per = []
    for p in range(np_):
        base = case / f"processor{p}" if np_ > 1 else case
        times = [d for d in base.iterdir() if d.is_dir()
                 and d.name not in ("0", "constant", "system")
                 and not d.name.startswith("processor")]
        if len(times) != 1:
            raise RuntimeError(f"{base}: expected one written time, found {times}")
        seg = read_field(times[0] / "lagrangian" / "fiberCloud" / "segmentId")
        per.append(int((seg == 0).sum()))
    if sum(per) != n_fibres:
        raise RuntimeError(f"segments 0 written per processor {per}: {sum(per)} fibres, "
                           f"not {n_fibres}")
    return per[0] / n_fibres


def measure(case: Path, n_fibres: int, np_: int, warm: int, steps: int) -> Result:
    """One run of fiberIcoFoam (serial or on ``np_`` ranks); the medians of its measured steps."""
    _clean(case)
    cmd = ["fiberIcoFoam", "-case", str(case)]
    if np_ > 1:
        cmd = [*MPIRUN, "-np", str(np_), *cmd, "-parallel"]
    lines = C.run_timestamped(cmd)
    log = "\n".join(ln for _, ln in lines)
    if np_ > 1 and f"nProcs : {np_}" not in log:
        raise RuntimeError(f"{' '.join(cmd)}: not on {np_} processors")
    fib = C.fiber_log_lines(log)
    rem = [(float(a), float(b)) for a, b in _REMOTE.findall(log)]
    nsub = [int(m[1]) for m in C.FIBER_LINE.findall(log)]
    execs = [(t, float(m[1])) for t, ln in lines if (m := _EXEC.match(ln))]
    total = warm + steps + 1
    if len(fib) != total or len(execs) != total or (np_ > 1 and len(rem) != total):
        raise RuntimeError(f"{' '.join(cmd)}: {len(fib)} fibre lines, {len(execs)} "
                           f"ExecutionTime lines, {len(rem)} remote lines, not {total}")
    cnt = _FIBRES.findall(log)[-1]
    su = _STARTUP.search(log)
    # measured steps warm .. warm+steps-1 (0-based); the last one (a write) is not
    idx = range(warm, warm + steps)
    res = Result(
        fibre=C.median(fib[i][0] for i in idx),
        sample=C.median(fib[i][1] for i in idx),
        core=C.median(fib[i][2] for i in idx),
        locate=C.median(fib[i][3] for i in idx),
        # ExecutionTime has 10 ms resolution: the mean over the measured steps
        cpu=(execs[warm + steps - 1][1] - execs[warm - 1][1]) / steps,
        wall=C.median(execs[i][0] - execs[i - 1][0] for i in idx),
        remote=C.median(rem[i][0] for i in idx) if rem else 0.0,
        kb=C.median(rem[i][1] for i in idx) if rem else 0.0,
        n_sub=max(nsub),
        startup=sum(float(x) for x in su.groups()) if su else math.nan,
        share0=_owner_share(case, np_, n_fibres),
        counts=(int(cnt[0]), int(cnt[1]), int(cnt[2]), int(cnt[3])),
    )
    _clean(case)
    return res


def _med(rs: list[Result], attr: str) -> float:
    return C.median(float(getattr(r, attr)) for r in rs)


def _su(v: dict[str, float], a: str) -> str:
    """Speed-up of quantity ``a``: its serial value over its 2-rank value."""
    return f"{v[a + '1'] / v[a + '2']:.2f}"


def _ef(v: dict[str, float], a: str) -> str:
    """Parallel efficiency of quantity ``a`` at 2 ranks."""
    return f"{v[a + '1'] / (2 * v[a + '2']):.2f}"


def main(argv: list[str] | None = None) -> str:
    """Run the benchmark; return the Markdown section."""
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="1e4 balanced fibres, 1 repeat, short spin-up and run (< 1 min)")
    p.add_argument("--repeats", type=int, default=None, help="repeats (default 5, quick 1)")
    args = p.parse_args(argv)
    quick = bool(args.quick)
    # 5: one run disturbed by another job does not move the median
    repeats = args.repeats or (1 if quick else 5)
    t_spin, warm, steps = (0.05, 2, 4) if quick else (0.5, 3, 15)
    pairs = [("balanced", n) for n in (SIZES[:1] if quick else SIZES)]
    if not quick:
        pairs.append(("middle", SIZES[-1]))
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    runs: dict[tuple[str, int, int], list[Result]] = {}
    with tempfile.TemporaryDirectory(prefix="foamfiber-parallel-cloud-") as tmp:
        case = make_case(Path(tmp), t_spin)
        set_run(case, warm + steps + 1)
        for rep in range(repeats):
            for place, n in pairs:
                write_fibres(case, n, boxes()[place])
                order = (1, 2) if rep % 2 == 0 else (2, 1)
                for np_ in order:
                    r = measure(case, n, np_, warm, steps)
                    runs.setdefault((place, n, np_), []).append(r)
                    print(f"parallel_cloud: {place} {n:.0e} np {np_} repeat {rep + 1}: fibre "
                          f"step {C.fmt(r.fibre)} s, whole {C.fmt(r.cpu)} s CPU", file=sys.stderr,
                          flush=True)
    elapsed = time.perf_counter() - t0

    derived: dict[tuple[str, int], dict[str, float]] = {}
    checks: list[str] = []
    times_rows, scaling_rows = [], []
    for place, n in pairs:
        one, two = runs[(place, n, 1)], runs[(place, n, 2)]
        v = {f"{a}{k}": _med(rs, attr) for k, rs in (("1", one), ("2", two))
             for a, attr in (("f", "fibre"), ("s", "sample"), ("k", "core"), ("l", "locate"),
                             ("c", "cpu"), ("w", "wall"), ("u", "startup"))}
        v["remote"], v["kb"], v["share"] = _med(two, "remote"), _med(two, "kb"), \
            _med(two, "share0")
        n_sub = max(r.n_sub for r in two)
        # remote samples per flow step, over all ranks
        v["n_remote"] = v["remote"] / 100 * n * N_SEG * n_sub
        v["bps"] = v["kb"] * 1024 / v["n_remote"] if v["n_remote"] > 0 else math.nan
        # time of the parallel fibre step beyond a perfect halving, per remote sample of a
        # rank (half of them); lumps the exchanges, the waits and any imbalance
        v["excess"] = (v["f2"] - v["f1"] / 2) / (v["n_remote"] / 2) if v["n_remote"] > 0 \
            else math.nan
        derived[(place, n)] = v
        for np_, rs in ((1, one), (2, two)):
            if {r.counts for r in rs} != {one[0].counts}:
                checks.append(f"{place} {n:.0e} np {np_}: end counts {[r.counts for r in rs]} "
                              f"differ from the serial {one[0].counts}")
            k = str(np_)
            times_rows.append([
                place, f"{n:.0e}", np_, f"{100 * _med(rs, 'share0'):.0f} %",
                C.fmt(v["f" + k]), C.fmt(v["s" + k]), C.fmt(v["k" + k]), C.fmt(v["l" + k]),
                C.fmt(v["f" + k] - v["s" + k] - v["k" + k] - v["l" + k]),
                C.fmt(v["c" + k]), C.fmt(v["w" + k]), C.fmt(v["u" + k]),
            ])
        scaling_rows.append([
            place, f"{n:.0e}", _su(v, "f"), _ef(v, "f"), _su(v, "c"), _ef(v, "c"),
            _su(v, "w"), _ef(v, "w"), _su(v, "s"), _su(v, "k"), _su(v, "l"),
            f"{v['remote']:.2f} %", f"{v['kb']:.0f}",
            C.fmt(v["bps"]), C.fmt(1e6 * v["excess"]),
        ])
    RESULTS["derived"] = derived
    RESULTS["quick"] = quick
    t_times = C.table(
        ["placement", "fibres", "ranks", "fibres owned by rank 0 (end)", "fibre step T [s]",
         "sample [s]", "core [s]", "locate [s]", "other [s]", "whole step CPU [s]",
         "whole step wall [s]", "fibre start-up [s]"],
        times_rows,
    )
    t_scaling = C.table(
        ["placement", "fibres", "fibre step speed-up", "efficiency", "whole step (CPU) "
         "speed-up", "efficiency", "whole step (wall) speed-up", "efficiency",
         "sample speed-up", "core speed-up", "locate speed-up", "remote samples",
         "kB received/step", "bytes/remote segment", "excess per remote segment [us]"],
        scaling_rows,
    )
    text = (
        "## 10. Parallel fibre cloud: strong scaling 1 -> 2 ranks, 200x200 cavity\n\n"
        + setup_text(repeats, warm, steps, t_spin) + "\n\n"
        + "Per flow step (medians; other = T - sample - core - locate: the carrier-flow "
        "update and the sort):\n\n" + t_times + "\n\n"
        + "2 ranks against 1 (speed-up T1/T2, efficiency T1/(2 T2)); traffic of the parallel "
        "runs:\n\n" + t_scaling + "\n\n"
        + f"*Load average {load0:.2f} at the start; {elapsed:.0f} s in all.* "
        + C.stamp(C.command_line()) + "\n\n"
        + ("*Checks failed:* " + "; ".join(checks) + "\n\n" if checks else "")
        + analysis(derived, quick) + "\n"
    )
    print(text)
    return text


def start_share(box: tuple[tuple[float, float], tuple[float, float]]) -> float:
    """Fraction of the fibres whose segment 0 starts in rank 0's slab (x below the
    interface): segment 0 of a straight fibre along (1 1 0) lies 3 l / sqrt(2) below
    its centre of mass in x, and the centres are uniform in the box."""
    (x0, x1), _ = box
    xs = interface_x() + 3 * L / math.sqrt(2)
    return min(1.0, max(0.0, (xs - x0) / (x1 - x0)))


def setup_text(repeats: int, warm: int, steps: int, t_spin: float) -> str:
    """The paragraph above the tables: the case and what a number is."""
    b = boxes()
    return (
        f"`benchmarks/parallel_cloud.py`: `fiberIcoFoam` serially and under `mpirun -np 2 "
        f"fiberIcoFoam -parallel` after `decomposePar -force` (simple (2 1 1): two slabs of "
        f"equal cell counts; the mesh is graded, so the interface is at x = "
        f"{1e3 * interface_x():.1f} mm) on the cavity tutorial refined to 200x200 cells, "
        f"dt {1e3 * DT:g} ms, the flow spun up from rest to {t_spin:g} s by icoFoam and solved "
        "in the runs (whole step = flow + fibres). Fibres of the tutorial's kind (straight, 7 "
        "segments of 1 mm, d 50 um, 1380 kg/m3, along (1 1 0), initial velocity of the "
        "fluid), `placement box` in the mid-plane: *balanced*, x within +-20 mm of the "
        "interface (shifted so that the segments 0, which decide the owner, split "
        f"{100 * start_share(b['balanced']):.0f}/{100 - 100 * start_share(b['balanced']):.0f}"
        " at the start), y in [20, 80] mm; *middle*, the middle 60 % [20, 80]^2 mm of "
        f"docs/parallel.md section 9 ({100 * start_share(b['middle']):.0f} % of the fibres "
        f"start on rank 0). Medians over {steps} flow steps after {warm} warm-up steps (a last "
        f"step writes the state, from which the owner split at the end is counted; checked: "
        "every fibre is written once, and the fibre counts of the last log line, removed, "
        "escaped and stuck, are the serial run's), then "
        f"over {repeats} repeats; in each repeat the serial and the parallel run of a row "
        "follow each other, the order alternating. Fibre step T: the fiberCloud log line "
        "(wall time of the master, the whole of `evolve`); whole step: `ExecutionTime` "
        "differences (CPU time of the master, Open MPI's busy wait included; their mean over "
        "the measured steps, as ExecutionTime has a 10 ms resolution) and the arrival times "
        "of those lines (wall, median). Traffic: kB (1024 bytes, as the log) received per flow "
        "step by all ranks, and that over the remote samples of the step; the excess per "
        "remote segment is 2 (T2 - T1/2) / (remote samples per step): the time the 2-rank "
        "fibre step takes beyond a perfect halving, per remote segment of a rank (it lumps "
        "the exchanges, the processor-face hand-overs, waits for a core and any imbalance)."
    )


def excess_fit(d: dict[tuple[str, int], dict[str, float]]) -> tuple[float, float]:
    """(A [s], B [s]) of T2 - T1/2 = A + B R/2 over the balanced rows (R: remote samples
    per flow step); one row: A = 0 and B its excess per remote segment."""
    pts = [(d[k]["n_remote"] / 2, d[k]["f2"] - d[k]["f1"] / 2)
           for k in sorted(d) if k[0] == "balanced" and d[k]["n_remote"] > 0]
    if len(pts) < 2:
        return 0.0, pts[0][1] / pts[0][0] if pts else math.nan
    xs, ys = [x for x, _ in pts], [y for _, y in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def analysis(d: dict[tuple[str, int], dict[str, float]], quick: bool) -> str:
    """The paragraphs under the tables: the phases, and what they predict for 1e7 on 64 ranks."""
    big = max((k for k in d if k[0] == "balanced"), key=lambda k: k[1])
    b = d[big]
    n = big[1]
    us_seg = b["f1"] / (n * N_SEG) * 1e6          # serial fibre step per segment-step [us]
    bps = b["bps"]
    a_fix, excess = excess_fit(d)
    per_rank = 1e7 * N_SEG / 64
    model = 3 * L * math.cos(math.pi / 4) / 0.04
    bal = sorted(k for k in d if k[0] == "balanced")
    out = [
        f"At {n:.0e} balanced fibres the fibre step went from {C.fmt(b['f1'])} s on 1 rank to "
        f"{C.fmt(b['f2'])} s on 2 (speed-up {b['f1'] / b['f2']:.2f}); per phase: sample "
        f"{C.fmt(b['s1'])} -> {C.fmt(b['s2'])} s, core {C.fmt(b['k1'])} -> "
        f"{C.fmt(b['k2'])} s, locate with migration {C.fmt(b['l1'])} -> {C.fmt(b['l2'])} s. "
        f"The core has no communication and each rank steps half the fibres, so its "
        f"speed-up ({b['k1'] / b['k2']:.2f}) is about what the two ranks got of two cores "
        "(2 with two free cores): the rest of the gap is the exchanges. The whole step went "
        f"from {C.fmt(b['c1'])} to {C.fmt(b['c2'])} s CPU of the master ({C.fmt(b['w1'])} to "
        f"{C.fmt(b['w2'])} s wall). Remote samples "
        + ", ".join(f"{d[k]['remote']:.2f} % ({k[1]:.0e})" for k in bal)
        + f": the model of docs/parallel.md section 9 (one interface across the 40 mm wide "
        f"region, every fibre along (1 1 0) at the start) gives 3 l cos 45 / 40 mm = "
        f"{100 * model:.1f} %. Traffic: "
        + (f"{C.fmt(bps)} bytes per remote segment and step in every row"
           if len({C.fmt(d[k]['bps']) for k in d}) == 1
           else ", ".join(f"{C.fmt(d[k]['bps'])} bytes ({k[0]}, {k[1]:.0e})" for k in sorted(d))
           + " per remote segment and step")
        + " (the sample request and its 15 doubles back, the "
        "locate hand-over, migrations): proportional to the remote segments, as designed. "
        "Excess per remote segment "
        + ", ".join(f"{C.fmt(1e6 * d[k]['excess'])} us ({k[1]:.0e})" for k in bal)
        + (f"; as a fixed part per step plus a part per remote segment of a rank (the "
           f"balanced rows, T2 - T1/2 = A + B R/2): A = {C.fmt(1e3 * a_fix)} ms, "
           f"B = {C.fmt(1e6 * excess)} us"
           + (" (A is zero within the noise: no fixed cost per step shows)" if a_fix <= 0
              else "") if len(bal) > 1 else "")
        + f". B is {C.fmt(excess * 1e6 / us_seg)} times the serial cost of a whole "
        f"segment-step ({C.fmt(us_seg)} us at {n:.0e} fibres) and "
        f"{C.fmt(excess / (bps / 1e9))} times the time its {C.fmt(bps)} bytes take at 1 GB/s. "
        f"By phase at {n:.0e} fibres, per remote segment of a rank: sample "
        f"{C.fmt(1e6 * (b['s2'] - b['s1'] / 2) / (b['n_remote'] / 2))} us, locate with "
        f"migration {C.fmt(1e6 * (b['l2'] - b['l1'] / 2) / (b['n_remote'] / 2))} us beyond "
        f"a halving (the core: {b['k1'] / b['k2']:.2f} x faster).",
    ]
    if ("middle", n) in d:
        m = d[("middle", n)]
        out.append(
            f"With the *middle* box rank 0 owns {100 * m['share']:.0f} % of the fibres at the "
            f"end, which alone bounds the fibre-step speed-up by "
            f"{1 / max(m['share'], 1 - m['share']):.2f}; measured {m['f1'] / m['f2']:.2f} "
            f"(balanced: {b['f1'] / b['f2']:.2f}). decomposePar balances cells, not fibres."
        )
    if b["u1"] > 0:
        out.append(
            f"Start-up of the fibres (the cloud's start-up line: placement, locate, flow and "
            f"initial velocities) at {n:.0e} fibres: {C.fmt(b['u1'])} s serially, "
            f"{C.fmt(b['u2'])} s on 2 ranks ({b['u2'] / b['u1']:.0f} x; it is once per run, "
            "not in the per-step numbers)."
        )
    step = per_rank * us_seg * 1e-6
    parts = []
    cpu_bound = True
    for a_mm in (25.0, 100.0):
        frac = 4.5 * L / (a_mm * 1e-3)
        mb = frac * per_rank * bps / 1e6
        extra = frac * per_rank * excess
        cpu_bound = cpu_bound and extra > mb / 1e3
        parts.append(
            f"for parts of side a = {a_mm:g} mm the remote fraction 4.5 l/a is "
            f"{100 * frac:.1f} %, {C.fmt(frac * per_rank)} remote segments and {C.fmt(mb)} MB "
            f"received per rank and step at the measured {C.fmt(bps)} bytes: "
            f"{C.fmt(mb / 3)}-{C.fmt(mb)} ms at 3-1 GB/s, {C.fmt(100 * mb / 3e3 / step)}-"
            f"{C.fmt(100 * mb / 1e3 / step)} % of the fibre step if only the bytes counted; "
            f"at the measured B = {C.fmt(1e6 * excess)} us per remote segment, "
            f"{C.fmt(extra)} s per rank and step, a fibre-step efficiency of about "
            f"{1 / (1 + extra / step):.2f} (A not counted)"
        )
    out.append(
        f"**1e7 fibres of 7 segments on 64 ranks** (4x4x4 cubic parts, balanced: "
        f"{per_rank:.3g} segments and, at the measured serial {C.fmt(us_seg)} us per "
        f"segment-step, a fibre step of {C.fmt(step)} s per rank): " + "; ".join(parts)
        + (". So the volume is not what limits the fibre step; the per-remote-segment cost "
           "of the exchange is (even at 1 GB/s), and it has to come down (or the parts be "
           "large against the fibre length) before 64 ranks pay off for the fibres."
           if cpu_bound else
           ". The volume at 1 GB/s costs as much as the measured per-remote-segment excess: "
           "both have to be watched.")
    )
    out.append(
        "What 2 shared cores can and cannot show: the remote fraction, the bytes per remote "
        "segment and the owner split do not depend on the load; the times do. With 2 ranks "
        "on 2 cores that other jobs share, a rank waiting for a core stalls the other at "
        "every exchange (the core's speed-up above says how much CPU the ranks got), so the "
        "speed-ups are lower and the excess per remote segment upper bounds of what 2 free "
        "cores give; the traffic goes through shared memory, not a network. Not measured: "
        "the latency of 64 ranks' exchanges (up to 26 neighbours each; per fibre step the "
        "sample round trip, the locate hand-overs until no walk is in transit, the "
        "migration), the fixed cost A at that scale, memory-bandwidth contention of many "
        "ranks on a node, and the fibre imbalance of a real 3D flow."
        + (" (Quick run: one repeat, few steps.)" if quick else "")
    )
    return "\n\n".join(out)


if __name__ == "__main__":
    main()
