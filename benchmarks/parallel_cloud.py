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
  docs/parallel.md section 9): 82 % of the fibres start on rank 0, since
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

About 5-8 minutes on the 2 shared cores (``--quick``: 1e4 balanced fibres,
one repeat, a short spin-up, under a minute). Not part of the test suite.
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
    case = tmp / "cavity200"
    shutil.copytree(C.CAVITY / "system", case / "system")
    shutil.copytree(C.CAVITY / "0.orig", case / "0")
    (case / "constant").mkdir()
    shutil.copy(C.CAVITY / "constant" / "transportProperties", case / "constant")
    bmd = case / "system" / "blockMeshDict"
    txt = bmd.read_text()
    if "(100 100 1)" not in txt:
        raise RuntimeError(f"{bmd}: no '(100 100 1)' cells entry to refine")
    bmd.write_text(txt.replace("(100 100 1)", f"({N_CELLS} {N_CELLS} 1)"))
    cd = case / "system" / "controlDict"
    for k, v in (("application", "icoFoam"), ("deltaT", f"{DT:g}"),
                 ("endTime", f"{t_spin:g}"), ("writeControl", "runTime"),
                 ("writeInterval", f"{t_spin:g}"), ("writeFormat", "binary"),
                 ("writePrecision", "17")):
        C.set_foam_entry(cd, k, v)
    C.run(["blockMesh", "-case", str(case)])
    C.run(["icoFoam", "-case", str(case)])
    spun = case / f"{t_spin:g}"
    shutil.rmtree(case / "0")
    (case / "0").mkdir()
    for f in ("U", "p"):
        raw = (spun / f).read_bytes()
        (case / "0" / f).write_bytes(raw.replace(f'location    "{t_spin:g}";'.encode(),
                                                 b'location    "0";'))
    shutil.rmtree(spun)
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
        cpu=C.median(execs[i][1] - execs[i - 1][1] for i in idx),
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


def main(argv: list[str] | None = None) -> str:
    """Run the benchmark; return the Markdown section."""
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="1e4 balanced fibres, 1 repeat, short spin-up and run (< 1 min)")
    p.add_argument("--repeats", type=int, default=None, help="repeats (default 3, quick 1)")
    args = p.parse_args(argv)
    quick = bool(args.quick)
    repeats = args.repeats or (1 if quick else 3)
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

    rows, checks = [], []
    derived: dict[tuple[str, int], dict[str, float]] = {}
    for place, n in pairs:
        one, two = runs[(place, n, 1)], runs[(place, n, 2)]
        f1, f2 = _med(one, "fibre"), _med(two, "fibre")
        c1, c2 = _med(one, "cpu"), _med(two, "cpu")
        w1, w2 = _med(one, "wall"), _med(two, "wall")
        remote, kb = _med(two, "remote"), _med(two, "kb")
        n_sub = max(r.n_sub for r in two)
        n_remote = remote / 100 * n * N_SEG * n_sub
        bps = kb * 1024 / n_remote if n_remote > 0 else math.nan
        derived[(place, n)] = {"f1": f1, "f2": f2, "c1": c1, "c2": c2, "w1": w1, "w2": w2,
                               "remote": remote, "kb": kb, "bps": bps,
                               "s1": _med(one, "sample"), "s2": _med(two, "sample"),
                               "k1": _med(one, "core"), "k2": _med(two, "core"),
                               "l1": _med(one, "locate"), "l2": _med(two, "locate"),
                               "share": _med(two, "share0"),
                               "u1": _med(one, "startup"), "u2": _med(two, "startup")}
        for np_, rs in ((1, one), (2, two)):
            if {r.counts for r in rs} != {one[0].counts}:
                checks.append(f"{place} {n:.0e} np {np_}: end counts {[r.counts for r in rs]} "
                              f"differ from the serial {one[0].counts}")
            rows.append([
                place, f"{n:.0e}", np_, f"{100 * _med(rs, 'share0'):.0f} %",
                C.fmt(_med(rs, "fibre")), C.fmt(_med(rs, "sample")), C.fmt(_med(rs, "core")),
                C.fmt(_med(rs, "locate")), C.fmt(_med(rs, "cpu")), C.fmt(_med(rs, "wall")),
                "" if np_ == 1 else f"{f1 / f2:.2f} / {f1 / (2 * f2):.2f}",
                "" if np_ == 1 else f"{c1 / c2:.2f} / {c1 / (2 * c2):.2f}",
                "" if np_ == 1 else f"{w1 / w2:.2f} / {w1 / (2 * w2):.2f}",
                "" if np_ == 1 else f"{remote:.2f} %",
                "" if np_ == 1 else f"{kb:.0f}",
                "" if np_ == 1 else C.fmt(bps),
                C.fmt(_med(rs, "startup")),
            ])
    RESULTS["derived"] = derived
    RESULTS["quick"] = quick
    table = C.table(
        ["placement", "fibres", "ranks", "owned by rank 0 (end)", "fibre step T [s]",
         "sample [s]", "core [s]", "locate [s]", "whole step CPU [s]", "whole step wall [s]",
         "fibre step speed-up / eff.", "whole CPU speed-up / eff.", "whole wall speed-up / eff.",
         "remote samples", "kB received/step", "bytes/remote segment", "fibre start-up [s]"],
        rows,
    )
    text = (
        "## 10. Parallel fibre cloud: strong scaling 1 -> 2 ranks, 200x200 cavity\n\n"
        + setup_text(repeats, warm, steps, t_spin) + "\n\n" + table + "\n\n"
        + f"*Load average {load0:.2f} at the start; {elapsed:.0f} s in all.* "
        + C.stamp(C.command_line()) + "\n\n"
        + ("*Checks failed:* " + "; ".join(checks) + "\n\n" if checks else "")
        + analysis(derived, quick) + "\n"
    )
    print(text)
    return text


def setup_text(repeats: int, warm: int, steps: int, t_spin: float) -> str:
    """The paragraph above the table: what one row is."""
    return (
        f"`fiberIcoFoam` serially and under `mpirun -np 2 ... -parallel` (decomposePar, simple "
        f"(2 1 1): two slabs, interface at x = {1e3 * interface_x():.1f} mm) on the cavity "
        f"tutorial refined to 200x200 cells, dt {1e3 * DT:g} ms, the flow spun up to "
        f"{t_spin:g} s by icoFoam and solved in the run (whole step = flow + fibres). "
        "Fibres of the tutorial's kind (7 segments of 1 mm, d 50 um, along (1 1 0)), "
        "`placement box`: *balanced* within +-20 mm of the interface (segments 0 split "
        "50/50 at the start), *middle* in [20, 80]^2 mm (82 % of the fibres start on rank 0). "
        f"Medians over {steps} flow steps after {warm} warm-up steps, then over {repeats} "
        "repeats, serial and parallel runs interleaved. Fibre step T: the fiberCloud log "
        "line (wall time of the master, whole `evolve`: carrier-flow update, sample, core, "
        "locate with migration); whole step: `ExecutionTime` differences (master CPU time, "
        "including MPI's busy wait) and the arrival times of those lines (wall). Speed-up "
        "T1/T2, efficiency T1/(2 T2). Traffic: kB (1024 bytes) received per flow step by all "
        "ranks; bytes per remote segment = that over the remote samples of the step."
    )


def analysis(d: dict[tuple[str, int], dict[str, float]], quick: bool) -> str:
    """The paragraph under the table: the phases, and what this predicts for 1e7 on 64 ranks."""
    big = max((k for k in d if k[0] == "balanced"), key=lambda k: k[1])
    b = d[big]
    n = big[1]
    us_seg = b["f1"] / (n * N_SEG) * 1e6          # serial fibre step per segment-step [us]
    bps = b["bps"]
    per_rank = 1e7 * N_SEG / 64
    lines = [
        f"At {n:.0e} balanced fibres the fibre step went from {C.fmt(b['f1'])} to "
        f"{C.fmt(b['f2'])} s (speed-up {b['f1'] / b['f2']:.2f}): sample "
        f"{C.fmt(b['s1'])} -> {C.fmt(b['s2'])} s, core {C.fmt(b['k1'])} -> {C.fmt(b['k2'])} "
        f"s, locate (with migration) {C.fmt(b['l1'])} -> {C.fmt(b['l2'])} s; the whole step "
        f"{C.fmt(b['c1'])} -> {C.fmt(b['c2'])} s CPU. Remote samples {b['remote']:.2f} % "
        f"(model of docs/parallel.md section 9, one interface across the 40 mm wide "
        f"region, fibres along (1 1 0) at the start: 3 l cos 45 / 40 mm = "
        f"{100 * 3 * L * math.cos(math.pi / 4) / 0.04:.1f} %), {b['kb']:.0f} kB per step, "
        f"{C.fmt(bps)} bytes per remote segment and step.",
    ]
    if ("middle", n) in d:
        m = d[("middle", n)]
        lines.append(
            f"With the *middle* box (rank 0 owns {100 * m['share']:.0f} % of the fibres) the "
            f"fibre-step speed-up is {m['f1'] / m['f2']:.2f} (the imbalance alone bounds it "
            f"by {1 / max(m['share'], 1 - m['share']):.2f}): decomposePar balances cells, "
            "not fibres."
        )
    for a_mm in (25.0, 100.0):
        frac = 4.5 * L / (a_mm * 1e-3)
        mb = frac * per_rank * bps / 1e6
        step = per_rank * us_seg * 1e-6
        lines.append(
            f"**1e7 fibres on 64 ranks** (4x4x4 cubic parts of side a = {a_mm:g} mm, "
            f"balanced, {per_rank:.2e} segments per rank): remote fraction 4.5 l/a = "
            f"{100 * frac:.1f} %, {mb:.0f} MB received per rank and step at the measured "
            f"{C.fmt(bps)} bytes per remote segment: {C.fmt(mb / 3)} ms at 3 GB/s, "
            f"{C.fmt(mb)} ms at 1 GB/s per rank, against a per-rank fibre step of "
            f"{C.fmt(step)} s at the measured serial {C.fmt(us_seg)} us per segment-step: "
            f"{C.fmt(100 * mb / 3e3 / step)}-{C.fmt(100 * mb / 1e3 / step)} % of it."
        )
    lines.append(
        "What 2 shared cores can and cannot show: the remote fraction, the bytes per remote "
        "segment and the owner split are properties of the algorithm and the decomposition "
        "and do not depend on the load; the times do. With 2 ranks on 2 cores that other "
        "jobs share (see the load average), a rank that waits for a core stalls the other at "
        "every exchange, so the speed-ups are lower bounds of what 2 free cores give, and "
        "the traffic here goes through shared memory, not a network: the latency of 64 "
        "ranks' exchanges (each rank with up to 26 neighbours, several exchanges per step: "
        "sample round trip, locate hand-overs until no walk is in transit, migration), "
        "memory-bandwidth contention of many ranks on one node and the fibre imbalance of a "
        "real flow are not measured."
        + (" (Quick run: one repeat, few steps.)" if quick else "")
    )
    return "\n\n".join(lines)


if __name__ == "__main__":
    main()
