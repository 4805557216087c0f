"""Where the time goes: instruction profiles (valgrind callgrind) of the core
and of the fibre step in fiberIcoFoam.

- the core: ``fiberCoreDriver --bench F S free`` (the two free-chain term sets),
  ``... block`` (the same with ``FiberStepper::stepBlock``, collected inside
  it) and ``... elastic`` (elastic joints), collecting only inside the step that
  takes a ``FiberStepInput`` (every step goes through it; the flow evaluation and
  start-up are left out). callgrind toggles collection at every entry and exit of
  a matching function, so the pattern must match one function only: a nested
  match (the old ``step`` overload forwards to this one) would switch it off;
- the solver: fiberIcoFoam on the 100x100 cavity with a frozen flow and F
  fibres, collecting only inside ``fiberCloud::evolve`` (start-up left out).

Instruction counts (Ir) are exact and independent of the load on the machine;
the table gives the functions with the largest own (exclusive) counts, in
instructions per segment-step. perf is not used (it may be unavailable).

    .venv/bin/python benchmarks/profile_fibres.py [--quick]

prints a Markdown section.
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _cavity as K  # noqa: E402
import _common as C  # noqa: E402

LINE = re.compile(r"^\s*([\d,]+)\s+\(\s*([\d.]+)%\)\s+(.+?)\s*$")


def short(fn: str) -> str:
    """A readable function name: no file, no argument list, no library."""
    fn = re.sub(r"\s*\[[^\]]*\]$", "", fn)
    fn = fn.split(":", 1)[1] if re.match(r"^[^:]*\.(c|cc|cpp|C|h|hpp|H)?:|^\?\?\?:", fn) else fn
    depth, out = 0, []
    for ch in fn:  # drop argument lists and template arguments
        if ch in "(<":
            depth += 1
        elif ch in ")>":
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out).replace("[clone .constprop.0]", "").strip()


def callgrind(cmd: list[str], toggle: str, tmp: Path, name: str,
              env: dict[str, str] | None = None) -> tuple[int, list]:
    out = tmp / f"{name}.cg"
    C.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
           f"--toggle-collect={toggle}", *cmd], env=env)
    ann = C.run(["callgrind_annotate", "--threshold=99", str(out)]).stdout
    total, rows = 0, []
    for ln in ann.splitlines():
        m = LINE.match(ln)
        if not m:
            continue
        ir, pct, fn = int(m.group(1).replace(",", "")), float(m.group(2)), m.group(3)
        if "PROGRAM TOTALS" in fn:
            total = ir
            continue
        rows.append((ir, pct, short(fn)))
    return total, rows


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller runs")
    args = ap.parse_args(argv)
    cmd = C.command_line()
    if shutil.which("valgrind") is None:
        return "## Profiles\n\nvalgrind is not installed: no profile.\n"
    f_core, s_core = (100, 10) if args.quick else (300, 20)
    f_sol, s_sol = (200, 4) if args.quick else (500, 6)
    out = ["## 5. Profiles (callgrind instruction counts)\n"]
    with tempfile.TemporaryDirectory(prefix="ff-prof-") as tmpd:
        tmp = Path(tmpd)
        step = ("*FiberStepper::step(foamfiber::FiberStepInput*",
                "FiberStepper::step(FiberStepInput, ...)")
        block = ("*FiberStepper::stepBlock*", "FiberStepper::stepBlock")
        sse2 = dict(C.foam_env(), FOAMFIBER_NO_AVX2="1")
        for which, n_sets, label, (toggle, where), env in (
            ("free", 2, "the two free-chain term sets of the bench, fibre by fibre", step,
             None),
            ("block", 2, "the same two with stepBlock, 4 fibres per SIMD group, AVX2 path",
             block, None),
            ("block", 2, "the same on the SSE2 path, `FOAMFIBER_NO_AVX2=1`", block, sse2),
            ("elastic", 1, "all terms with elastic joints, E = 10 GPa", step, None),
        ):
            total, rows = callgrind(
                ["fiberCoreDriver", "--bench", str(f_core), str(s_core), which], toggle, tmp,
                f"core-{which}{'-sse2' if env else ''}", env)
            seg = f_core * 7 * s_core * n_sets
            out.append(
                f"Core: `fiberCoreDriver --bench {f_core} {s_core} {which}` ({label}), "
                f"collected inside `{where}`: "
                f"{total / seg:.0f} instructions per segment-step in all.\n")
            out.append(C.table(["function (own instructions)", "Ir per segment-step", "share"],
                               [(fn, ir / seg, f"{pct:.1f} %") for ir, pct, fn in rows[:8]]))
            out.append("")
        base = K.spin_up(tmp, 1.0)
        case = K.new_case(base, tmp / "frozen", s_sol)
        K.write_fibres(case, f_sol, frozen=True)
        total, rows = callgrind(["fiberIcoFoam", "-case", str(case)],
                                "Foam::fiberCloud::evolve()", tmp, "solver")
        seg = f_sol * 7 * s_sol
        out.append(
            f"\nSolver: fiberIcoFoam, frozen cavity flow, {f_sol} fibres, {s_sol} steps, "
            f"collected inside `fiberCloud::evolve`: {total / seg:.0f} instructions per "
            "segment-step in all.\n")
        out.append(C.table(["function (own instructions)", "Ir per segment-step", "share"],
                           [(fn, ir / seg, f"{pct:.1f} %") for ir, pct, fn in rows[:15]]))
    out.append("\n" + C.stamp(cmd) + "\n")
    return "\n".join(out)


if __name__ == "__main__":
    print(main())
