"""Start-up and output of large clouds: 1e4 to 1e6 fibres in the 100x100 cavity.

Straight fibres of 7 segments, ``placement box`` in the mid-plane of the cavity
(``_cavity.write_fibres``, frozen spun-up flow, cellPoint U, initial velocity
from the fluid). For each fibre count:

start-up
    ``fiberIcoFoam`` with ``endTime 0`` (no step, nothing written: the start time
    is never written): wall time from the process start to the arrival of the
    ``Starting time loop`` line (mesh, fields, cloud), and the cloud's phases
    from its ``fiberCloud start-up`` log line (``sets``: placement and arrays,
    ``locate``: every segment centre located, ``flow``: the carrier flow and the
    initial velocities); max RSS of the process (``wait4``).
per write
    one flow step writing that step, in each output format (``writeFormat``
    ascii, binary, ascii with ``writeCompression on``; OpenFOAM turns
    compression off for binary): size of
    ``<time>/lagrangian/fiberCloud`` (every field file and ``positions``), the
    cloud's write time (``fiberCloud: wrote`` log line: ``state`` = every field
    file, ``positions`` and the state dictionary; ``VTK`` = the ``.vtp``, the
    same in every format), and the time of ``foamfiber.read_results`` on that
    time (median of ``--repeats``). The VTK row gives the ``.vtp`` size.
steps
    ``STEPS`` flow steps of the frozen flow, nothing written: the cloud's fibre-step
    wall time per step from its log line (first step excluded, median), divided by
    the number of segments: the cost per segment-step at each count, and its ratio
    to the cost at the smallest count (1 means the large cloud steps in the time
    the per-segment cost of the small one predicts).
restart exactness
    on 1000 fibres: two steps, written at both; restarted from the first
    written time, the second step's fields against the uninterrupted run
    (max |difference| of centre, axis, U; 0 is bit for bit). ``ascii at
    writePrecision 6`` is the 17-digit ascii state rewritten with 6 significant
    digits (what honouring writePrecision for the state would give).

Run: ``.venv/bin/python benchmarks/startup_output.py [--quick] [--fibres 10000 100000 1000000]
[--compare OTHER/platforms/linux64GccDPInt32Opt]`` (``--compare``: the start-up of
another build, e.g. of the commit before, side by side)
(--quick: 1e4 and 1e5 fibres, one repeat, about 1 min; default 3 repeats, medians, one
read at 1e6, about 8 min on 2 cores, most of it the ascii writes and reads of 1e6 fibres).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _cavity as K  # noqa: E402
import _common as C  # noqa: E402

from foamfiber._results import read_field, read_results  # noqa: E402

RESULTS: dict[str, object] = {}

# binary with writeCompression on: OpenFOAM's Time writes it uncompressed
FORMATS = (("ascii", "off"), ("binary", "off"), ("ascii", "on"))
FIELDS = ("centre", "axis", "U")
_WARM: list[bool] = []


def _env(platform: Path | None) -> dict[str, str]:
    """etc/bashrc's environment, with the binaries of `platform` first if given."""
    env = dict(C.foam_env())
    if platform is not None:
        env["PATH"] = f"{platform}/bin:{env['PATH']}"
        env["LD_LIBRARY_PATH"] = f"{platform}/lib:{env.get('LD_LIBRARY_PATH', '')}"
    return env


def _run_timed(cmd: list[str], cwd: Path,
               platform: Path | None = None) -> tuple[float, float, int, str]:
    """(seconds to `Starting time loop`, seconds in all, max RSS [kB], stdout)."""
    env = _env(platform)
    t0 = time.perf_counter()
    with open(os.devnull, "rb") as null:
        p = subprocess.Popen(cmd, cwd=cwd, env=env, stdin=null, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, bufsize=1)
        assert p.stdout is not None
        t_loop = float("nan")
        lines = []
        for ln in p.stdout:
            if ln.startswith("Starting time loop") and t_loop != t_loop:
                t_loop = time.perf_counter() - t0
            lines.append(ln)
        _, status, ru = os.wait4(p.pid, 0)
    total = time.perf_counter() - t0
    out = "".join(lines)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {cwd}:\n{out[-3000:]}")
    return t_loop, total, int(ru.ru_maxrss), out


def _control(case: Path, **entries: str) -> None:
    cd = case / "system" / "controlDict"
    for k, v in entries.items():
        C.set_foam_entry(cd, k, v)


def _vtk_on(case: Path) -> None:
    p = case / "constant" / "fiberCloudProperties"
    p.write_text(p.read_text().replace("vtk false;", "vtk true;"))


def _dir_size(d: Path) -> int:
    return sum(f.stat().st_size for f in d.iterdir() if f.is_file())


def startup(base: Path, tmp: Path, n: int, repeats: int,
            compare: Path | None) -> dict[str, float]:
    """Medians over `repeats` runs (max RSS: the largest); with `compare`, the
    start-up of that build in the same repeats (interleaved)."""
    case = K.new_case(base, tmp / f"start{n}", 1)
    K.write_fibres(case, n, frozen=True)
    _control(case, endTime="0")
    runs = []
    before: list[tuple[float, float]] = []
    for _ in range(repeats):
        if compare is not None:
            t_b, _, rss_b, _ = _run_timed(["fiberIcoFoam"], case, compare)
            before.append((t_b, rss_b / 1024))
        t_loop, _, rss, out = _run_timed(["fiberIcoFoam"], case)
        m = re.search(r"fiberCloud start-up: sets (\S+) s, locate (\S+) s, flow and initial"
                      r" velocities (\S+) s", out)
        if not m:
            raise RuntimeError(f"no start-up line in the log of {case}")
        runs.append((t_loop, *(float(g) for g in m.groups()), rss / 1024))
    shutil.rmtree(case)
    col = list(zip(*runs, strict=True))
    out = {"n": n, "startup": C.median(col[0]), "sets": C.median(col[1]),
           "locate": C.median(col[2]), "flow": C.median(col[3]), "rss": max(col[4])}
    if before:
        out["before"] = C.median(b[0] for b in before)
        out["rss_before"] = max(b[1] for b in before)
    return out


def writes(base: Path, tmp: Path, n: int, repeats: int) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    vtk: dict[str, object] = {}
    for fmt, cmp in FORMATS:
        case = K.new_case(base, tmp / f"write{n}_{fmt}_{cmp}", 1)
        K.write_fibres(case, n, frozen=True)
        _vtk_on(case)
        _control(case, writeFormat=fmt, writeCompression=cmp, writePrecision="6",
                 writeInterval="1")
        _, _, _, out = _run_timed(["fiberIcoFoam"], case)
        m = re.search(r"fiberCloud: wrote (\S+): state (\S+) s, VTK (\S+) s", out)
        if not m:
            raise RuntimeError(f"no write line in the log of {case}")
        t_name = m.group(1)
        lag = case / t_name / "lagrangian" / "fiberCloud"
        size = _dir_size(lag)
        if not _WARM:
            read_results(case, times=[t_name])     # imports and caches: not timed
            _WARM.append(True)
        reads = []
        for _ in range(repeats if n < 1000000 else 1):   # 1e6 ascii: a minute a read
            t0 = time.perf_counter()
            read_results(case, times=[t_name])
            reads.append(time.perf_counter() - t0)
        rows.append({"format": f"{fmt}{' compressed' if cmp == 'on' else ''}",
                     "size": size / 1e6, "write": float(m.group(2)),
                     "read": C.median(reads)})
        vtp = next((case / "VTK" / "fiberCloud").glob("*.vtp"))
        vtk = {"format": "VTK (.vtp, raw appended binary)", "size": vtp.stat().st_size / 1e6,
               "write": float(m.group(3)), "read": float("nan")}
        shutil.rmtree(case)
    rows.append(vtk)
    return rows


STEPS = 6
_STEP_LINE = re.compile(r"^fiberCloud: fibres .*, fibre step (\S+) s \(.*sample (\S+), core (\S+),"
                        r" locate (\S+)\)", re.M)


def steps(base: Path, tmp: Path, n: int) -> dict[str, float]:
    """Median fibre-step time per step of `STEPS` steps (the first excluded) and
    its phases, per segment-step [us]."""
    case = K.new_case(base, tmp / f"steps{n}", STEPS)
    K.write_fibres(case, n, frozen=True)
    _, _, _, out = _run_timed(["fiberIcoFoam"], case)
    rows = [tuple(float(g) for g in m.groups()) for m in _STEP_LINE.finditer(out)][1:]
    if len(rows) != STEPS - 1:
        raise RuntimeError(f"expected {STEPS} fibre-step lines in the log of {case}")
    shutil.rmtree(case)
    col = list(zip(*rows, strict=True))
    seg = 7 * n
    return {"n": n, "step": C.median(col[0]), "per": 1e6 * C.median(col[0]) / seg,
            "sample": 1e6 * C.median(col[1]) / seg, "core": 1e6 * C.median(col[2]) / seg,
            "locate": 1e6 * C.median(col[3]) / seg}


def _rewrite_ascii(folder: Path, digits: int) -> None:
    """Rewrite the floating-point fields of an ascii state with `digits` digits."""
    num = re.compile(r"-?\d+\.\d*(?:e[-+]?\d+)?|-?\d+e[-+]?\d+")
    for name in ("centre", "axis", "U", "omega", "jointForce", "d", "l", "Re"):
        p = folder / name
        txt = p.read_text()
        j = txt.index("}", txt.index("FoamFile")) + 1      # the body after the header
        body = num.sub(lambda m: f"{float(m.group(0)):.{digits}g}", txt[j:])
        p.write_text(txt[:j] + body)


def restart_exactness(base: Path, tmp: Path, n: int) -> list[tuple[str, float]]:
    rows = []
    dt = K.DT
    t1, t2 = f"{dt:g}", f"{2 * dt:g}"
    for label, fmt, cmp, digits in (("ascii (17 digits)", "ascii", "off", 0),
                                    ("ascii at writePrecision 6", "ascii", "off", 6),
                                    ("binary", "binary", "off", 0),
                                    ("ascii compressed", "ascii", "on", 0)):
        full = K.new_case(base, tmp / f"restart_{fmt}_{cmp}_{digits}", 2)
        K.write_fibres(full, n, frozen=True)
        _control(full, writeFormat=fmt, writeCompression=cmp, writeInterval="1")
        C.run(["fiberIcoFoam"], cwd=full)
        part = tmp / f"{full.name}_restarted"
        if part.exists():
            shutil.rmtree(part)
        shutil.copytree(full, part)
        shutil.rmtree(part / t2)
        if digits:
            _rewrite_ascii(part / t1 / "lagrangian" / "fiberCloud", digits)
        _control(part, startFrom="latestTime")
        C.run(["fiberIcoFoam"], cwd=part)
        dev = 0.0
        for f in FIELDS:
            a = read_field(next((full / t2 / "lagrangian" / "fiberCloud").glob(f + "*")))
            b = read_field(next((part / t2 / "lagrangian" / "fiberCloud").glob(f + "*")))
            dev = max(dev, float(np.max(np.abs(a - b))))
        rows.append((label, dev))
        shutil.rmtree(full)
        shutil.rmtree(part)
    return rows


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="1e4 and 1e5 fibres, 1 read repeat")
    ap.add_argument("--fibres", type=int, nargs="+", default=None)
    ap.add_argument("--repeats", type=int, default=3,
                    help="repeats of the start-up and of read_results (medians)")
    ap.add_argument("--compare", type=Path, default=None,
                    help="platforms/<WM_OPTIONS> of another build (e.g. the commit before): "
                         "its start-up side by side")
    args = ap.parse_args(argv)
    counts = args.fibres or ([10000, 100000] if args.quick else [10000, 100000, 1000000])
    repeats = 1 if args.quick else args.repeats
    tmp = Path(tempfile.mkdtemp(prefix="startup_output_"))
    try:
        base = K.spin_up(tmp, 0.1)
        starts = [startup(base, tmp, n, repeats, args.compare) for n in counts]
        stepping = [steps(base, tmp, n) for n in counts]
        outs = {n: writes(base, tmp, n, repeats) for n in counts}
        exact = restart_exactness(base, tmp, 1000)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    RESULTS["startup"] = starts
    RESULTS["steps"] = stepping
    RESULTS["writes"] = outs
    RESULTS["restart"] = exact

    text = ["## 9. Start-up and output of large clouds\n",
            "Straight fibres of 7 segments placed `box` in the 100x100 cavity (frozen spun-up "
            "flow, cellPoint U, initial velocity from the fluid), `benchmarks/startup_output.py`. "
            "*Start-up*: `fiberIcoFoam` with `endTime 0` (no step; nothing is written at the start "
            "time), seconds from the process start to `Starting time loop`, and the cloud's phases "
            "from its start-up log line (medians of the repeats); max RSS of that process."
            + (f" *Before*: the build `{args.compare}` in the same repeats, interleaved."
               if args.compare else "") + "\n",
            C.table(["fibres", "start-up [s]", "sets [s]", "locate [s]", "flow, initial U [s]",
                     "max RSS [MB]"]
                    + (["before: start-up [s]", "before: max RSS [MB]"] if args.compare else []),
                    [(s["n"], C.fmt(s["startup"]), C.fmt(s["sets"]), C.fmt(s["locate"]),
                      C.fmt(s["flow"]), f"{s['rss']:.0f}")
                     + ((C.fmt(s["before"]), f"{s['rss_before']:.0f}") if args.compare else ())
                     for s in starts]),
            "",
            f"*Steps* ({STEPS} flow steps of the frozen flow, nothing written; the fibre-step "
            "wall time of the cloud's log line, first step excluded, median) per segment-step, "
            "and against the cost per segment-step of the smallest cloud (1: the larger cloud "
            "steps in the time that cost predicts):\n",
            C.table(["fibres", "fibre step [s]", "per segment-step [us]", "sample [us]",
                     "core [us]", "locate [us]", "vs smallest cloud"],
                    [(r["n"], C.fmt(r["step"]), C.fmt(r["per"]), C.fmt(r["sample"]),
                      C.fmt(r["core"]), C.fmt(r["locate"]),
                      f"{r['per'] / stepping[0]['per']:.3g}") for r in stepping]),
            "",
            "*Per write* (one step, written): size of `<time>/lagrangian/fiberCloud` (every field "
            "file and `positions`), the cloud's write time (state: field files, `positions`, state "
            "dictionary), and `foamfiber.read_results` of that time (median). Ascii field files "
            "have 17 significant digits whatever `writePrecision` (6 here; it applies to "
            "`positions`, which only ParaView reads). The VTK row: the `.vtp` of the same write.\n"]
    for n in counts:
        text.append(f"**{n} fibres** ({7 * n} segments)\n")
        text.append(C.table(["output", "size [MB]", "write [s]", "read_results [s]"],
                            [(r["format"], C.fmt(r["size"]), C.fmt(r["write"]),
                              "-" if r["read"] != r["read"] else C.fmt(r["read"]))
                             for r in outs[n]]))
        text.append("")
    text.append("*Restart exactness* (1000 fibres, two steps written at both; restarted from the "
                "first, the second step's centre, axis and U against the uninterrupted run):\n")
    text.append(C.table(["state written as", "max abs difference", "bit for bit"],
                        [(name, f"{d:.3g}", "yes" if d == 0 else "no") for name, d in exact]))
    text.append("")
    text.append(C.stamp(C.command_line()))
    out = "\n".join(text) + "\n"
    print(out)
    return out


if __name__ == "__main__":
    main()
