"""Regenerate docs/benchmarks.md and its plots (docs/benchmarks/*.png).

Runs, in this order, each in this process (so the numbers of one section come
from one run):

    speed_vs_error.py --substeps   1. speed against error (pendulum, shear)
    throughput.py                  2. core / numpy / fiberIcoFoam throughput
    openfoam_parcels.py            3. against icoUncoupledKinematicParcelFoam
    stability.py                   4. stability matrix of the hard cases
    profile_fibres.py              5. callgrind profiles (needs valgrind)
    elastic.py                     6. elastic joints: cost, largest stable step
    moving_fibres.py               8. per-step cost of 1e5 moving fibres, step 10
                                      against step 1000 (about 8 min more,
                                      --quick about 1)
    startup_output.py              9. start-up and output of 1e4-1e6 fibres (about
                                      8 min more, --quick about 1)
    parallel_cloud.py             10. the fibre cloud in parallel: fiberIcoFoam 1 -> 2
                                      ranks, 1e4 and 1e5 fibres (about 4 min more,
                                      --quick under 1)

and writes the targets summary at the top of docs/benchmarks.md. With --only,
the sections of the scripts run (and their rows of the targets table) replace
those of the existing docs/benchmarks.md; the other sections are kept as they
were, with their own stamps.

    . etc/bashrc            # not needed: the scripts source it themselves
    .venv/bin/python benchmarks/run_all.py [--quick] [--only NAME ...]

About 4-5 minutes on 2 cores (--quick: about 1.5 minutes). Needs the build
(./Allwmake) and Debian's OpenFOAM (icoFoam, blockMesh,
icoUncoupledKinematicParcelFoam).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
import elastic  # noqa: E402
import moving_fibres  # noqa: E402
import openfoam_parcels  # noqa: E402
import parallel_cloud  # noqa: E402
import profile_fibres  # noqa: E402
import speed_vs_error  # noqa: E402
import stability  # noqa: E402
import startup_output  # noqa: E402
import throughput  # noqa: E402

SCRIPTS = {
    "speed": (speed_vs_error, ["--substeps"]),
    "throughput": (throughput, []),
    "parcels": (openfoam_parcels, []),
    "stability": (stability, []),
    "profile": (profile_fibres, []),
    "elastic": (elastic, []),
    "moving": (moving_fibres, []),
    "startup": (startup_output, []),
    "parallel_cloud": (parallel_cloud, []),
}


def split_sections(text: str) -> tuple[str, dict[str, str], list[str]]:
    """(text before the first numbered section, {"1": section text, ...}, order)."""
    import re

    parts = re.split(r"(?m)^(?=## \d+\. )", text)
    head, sections, order = parts[0], {}, []
    for part in parts[1:]:
        key = part.split(".", 1)[0][3:]
        sections[key] = part.rstrip("\n") + "\n"
        order.append(key)
    return head, sections, order


def table_rows(text: str, title: str) -> list[str]:
    """The body rows of the first Markdown table after the heading `title`."""
    lines = text.splitlines()
    try:
        i = lines.index(title)
    except ValueError:
        return []
    rows: list[str] = []
    for line in lines[i + 1:]:
        if line.startswith("|"):
            rows.append(line)
        elif rows:
            break
    return rows[2:]


def splice(old: str, new_sections: list[str], new_targets: str) -> str:
    """Replace, in the old page, the numbered sections given and the target rows given."""
    head, sections, order = split_sections(old)
    for sec in new_sections:
        key = sec.split(".", 1)[0][3:]
        if key not in sections:
            order.append(key)
        sections[key] = sec.rstrip("\n") + "\n"
    order.sort(key=int)
    new_rows = table_rows(new_targets, "## Targets")
    names = {r.split("|")[1].strip() for r in new_rows}
    kept = [r for r in table_rows(old, "## Targets") if r.split("|")[1].strip() not in names]
    intro = head.partition("## Targets")[0].rstrip("\n") + "\n\n"
    if kept or new_rows:
        table = C.table(["target", "measured (medians)", "status"], [])
        intro += "## Targets\n\n" + table + "\n" + "\n".join(kept + new_rows) + "\n\n"
    return intro + ANALYSIS + "\n" + "\n".join(sections[k] for k in order)


def met(ok: bool | None) -> str:
    return "-" if ok is None else ("**met**" if ok else "**missed**")


def targets() -> str:
    rows = []
    par = openfoam_parcels.RESULTS.get("med")
    if par:
        rows.append((
            "per segment-step <= 0.5 x OpenFOAM's parcel-step, interpolation included",
            f"{C.fmt(par['ours'])} us vs {C.fmt(par['theirs'])} us (maxCo 0.3): "
            f"{C.fmt(par['ratio'])} x; vs {C.fmt(par['theirs1'])} us (maxCo 1): "
            f"{C.fmt(par['ratio1'])} x",
            f"{met(par['ratio'] <= 0.5)} against the tutorial's maxCo 0.3; "
            f"{met(par['ratio1'] <= 0.5)} against maxCo 1"))
    mov = moving_fibres.RESULTS.get("res")
    if mov:
        srt = mov["mesh order (sorted)"]
        uns = mov["placement order (FOAMFIBER_NO_SORT)"]
        n_txt = "2e4 fibres, step 200 (--quick)" if moving_fibres.RESULTS.get("quick") \
            else "1e5 fibres, step 1000"
        rows.append((
            "per-step cost of 1e5 moving fibres at step 1000 within 1.2x of step 10 "
            "(issue 13)",
            f"{n_txt}: {C.fmt(srt['early'])} -> {C.fmt(srt['late'])} s per step: "
            f"{C.fmt(srt['ratio'])} x; without the sort {C.fmt(uns['early'])} -> "
            f"{C.fmt(uns['late'])} s: {C.fmt(uns['ratio'])} x (section 8)",
            met(srt["ratio"] <= 1.2)
            + (" (quick run)" if moving_fibres.RESULTS.get("quick") else "")))
    core = throughput.RESULTS.get("core")
    if core:
        big = [c for c in core if c[0] >= 10000]
        worst = max(c[1] for c in big) if big else math.nan
        rows.append((
            "core alone <= 0.2 us per segment-step",
            ", ".join(f"{C.fmt(c[1])} us ({c[0]} fibres)" for c in core)
            + "; stepBlock: "
            + ", ".join(f"{C.fmt(c[3])} us ({c[0]} fibres)" for c in core),
            met(worst <= 0.2) + " at 1e4-1e5 fibres"))
        par1 = throughput.RESULTS.get("parcels")
        if par1:
            rows.append((
                "core alone (free chain) < 0.25 x OpenFOAM's parcel-step at maxCo 1 "
                "(issue 13)",
                f"parcel-step {C.fmt(par1['theirs'])} us; step {C.fmt(par1['step'])} us: "
                f"{C.fmt(par1['r_step'])} x; stepBlock {C.fmt(par1['block'])} us: "
                f"{C.fmt(par1['r_block'])} x (section 2c)",
                f"step {met(par1['r_step'] < 0.25)}; stepBlock {met(par1['r_block'] < 0.25)}"
                " (fiberIcoFoam steps free-chain sets with stepBlock)"))
        lin = core[-1][1] / core[1][1] if len(core) > 2 else math.nan
        solver = throughput.RESULTS.get("solver") or []
        txt = f"core: us per segment-step at {core[-1][0]} / at {core[1][0]} fibres = " \
              f"{C.fmt(lin)}"
        ok = lin <= 1.25
        if len(solver) >= 2:
            s_lin = solver[-1]["us_total"] / solver[-2]["us_total"]
            txt += (f"; fiberIcoFoam fibre step: at {solver[-1]['n']} / at {solver[-2]['n']} "
                    f"fibres = {C.fmt(s_lin)}")
            ok = ok and s_lin <= 1.25
        rows.append(("cost linear in fibre count to 1e5 fibres (per segment-step constant "
                     "within 25 %)", txt, met(ok)))
    rat = speed_vs_error.RESULTS.get("ratios")
    if rat:
        parts, oks = [], []
        for name, med, mn, n_exact, bound, unreach, *_ in rat:
            t = f"{name}: "
            if n_exact:
                t += f"{C.fmt(med)} x (smallest {C.fmt(mn)}, {n_exact} points)"
                oks.append(mn >= 5)
            if math.isfinite(bound):
                t += f"{'; ' if n_exact else ''}at least {C.fmt(bound)} x"
                if not n_exact:
                    oks.append(bound >= 5)
            t += f"; default points the thesis never reaches: {unreach}"
            k, n = (int(x) for x in unreach.split(" of "))
            if not n_exact and not math.isfinite(bound) and k == n > 0:
                t += " (every thesis run diverged)"
                oks.append(True)
            parts.append(t)
        rows.append(("at a given error >= 5x cheaper than the thesis scheme as published",
                     "; ".join(parts).replace(": ;", ":"),
                     (met(all(oks)) if oks else "-")
                     + (" (not for every measure: see section 1)" if oks and not all(oks)
                        and any(oks) else "")))
    second = speed_vs_error.RESULTS.get("shear_target")
    if second:
        c_def, c_sec = second
        ratio = c_def / c_sec
        rows.append((
            f"at a deviation of {C.fmt(speed_vs_error.SHEAR_TARGET)} l in the shear case, "
            ">= 10x cheaper than the first-order default (scheme extrapolated, second order)",
            f"default {C.fmt(c_def)}, second order {C.fmt(c_sec)} CPU s per simulated s: "
            f"{C.fmt(ratio)} x",
            met(ratio >= 10) if math.isfinite(ratio) else "-"))
    starts = startup_output.RESULTS.get("startup")
    if starts:
        big = max(starts, key=lambda s: s["n"])
        rows.append((
            "1e6 fibres start in under 10 s (issue 13)",
            f"{C.fmt(big['startup'])} s for {big['n']} fibres of 7 segments (placement "
            f"{C.fmt(big['sets'])} s, locate {C.fmt(big['locate'])} s, flow and initial "
            f"velocities {C.fmt(big['flow'])} s; section 9)",
            met(big["startup"] < 10) if big["n"] >= 1000000 else "- (1e6 not run)"))
    stepping = startup_output.RESULTS.get("steps")
    if stepping:
        small = min(stepping, key=lambda s: s["n"])
        large = max(stepping, key=lambda s: s["n"])
        ratio = large["per"] / small["per"]
        rows.append((
            "1e6 fibres step in the time the per-segment cost predicts: cost per "
            "segment-step within 1.25x of that of 1e4 fibres (issue 13)",
            f"{C.fmt(large['per'])} us per segment-step at {large['n']} fibres "
            f"({C.fmt(large['step'])} s per step), {C.fmt(small['per'])} us at {small['n']}: "
            f"{ratio:.3g} x (section 9)",
            met(ratio <= 1.25) if large["n"] >= 1000000 else "- (1e6 not run)"))
    pc = parallel_cloud.RESULTS.get("derived")
    if isinstance(pc, dict) and pc:
        bal = sorted((k, v) for k, v in pc.items() if k[0] == "balanced")
        txt = "; ".join(
            f"{n:.0e} fibres: fibre step {v['f1'] / v['f2']:.2f} x (efficiency "
            f"{v['f1'] / (2 * v['f2']):.2f}), whole step {v['c1'] / v['c2']:.2f} x "
            f"({v['c1'] / (2 * v['c2']):.2f}), remote samples {v['remote']:.1f} %, "
            f"{C.fmt(v['bps'])} bytes per remote segment" for (_, n), v in bal)
        rows.append((
            "strong scaling 1 -> 2 ranks on the 200x200 cavity, 1e4 and 1e5 fibres, and what "
            "it predicts for 1e7 fibres on 64 ranks (issue 14)",
            txt + " (section 10)",
            "reported" + (" (quick run)" if parallel_cloud.RESULTS.get("quick") else "")))
    if not rows:
        return ""
    return "## Targets\n\n" + C.table(["target", "measured (medians)", "status"], rows) + "\n"


ANALYSIS = """## What dominates, and what would close the gaps

This section is written by hand from the profiles (section 5) and the phase timings of
the fiberCloud log line (sections 2b and 3); the numbers in the tables below are the
measured ones.

- **Core (targets 0.2 us per segment-step and, issue 13, under 0.25x of a parcel-step
  at maxCo 1).** `FiberStepper::step`, one fibre at a time, executes about 1290
  instructions per segment-step (section 5): about 80 % in the step body (resistance
  tensors, the closed-form inverses of the uniaxial M and U = I/dt + C, Sherman-Morrison
  for the cylinder's one gyroscopic dyad, the joint blocks P -/+ R, the right-hand
  sides, the Rodrigues update and the chain rebuild), 18 % in the block Thomas solve.
  The uniaxial tensors were already formed from per-segment scalars and one dyad, so
  what was left was the width of the arithmetic: `FiberStepper::stepBlock` steps 4
  fibres of a set at once in a structure-of-arrays layout, one SIMD lane per fibre, the
  operations of `step` in its order (bit for bit its results, fiberMathTest): about 385
  instructions per segment-step with AVX2 (chosen at run time: the library is built for
  any x86-64, no -march flag) and about 745 on the SSE2 baseline, 0.4-0.45x the time
  of `step` (section 2a) and the ratio to a parcel-step at maxCo 1 in section 2c. The
  rest is the tensor arithmetic (about 60 % of those instructions), the gathers and
  scatters between the cloud's array-of-structures state and the lanes, and the
  broadcasts of the per-segment constants. AVX-512 (8 lanes) measured no faster than
  AVX2 here and would contract into FMAs (no longer bit for bit), so it is not used.
  fiberIcoFoam steps its free-chain sets through `stepBlock` (its core phase in 2b and
  3); sets with elastic joints, a fixed start or scheme extrapolated go fibre by fibre.
- **Fibre step in the solver (target 0.5x OpenFOAM's parcel-step).** Besides the core
  (free-chain sets stepped by `stepBlock`), each segment is located and sampled once per
  fibre step. Locating (`meshLocator`): a walk over the cell's outward face planes
  (unit normal and offset per cell face, built once: the mesh is static), which also
  gives the face whose pyramid holds the point (the largest s_f/h); its triangles are
  tried first, so the tetrahedron and the barycentric weights of cellPoint are found
  with one or two 3x3 solves and no allocation, then kept with the segment. Sampling
  is then one weighted sum of four values of U and of grad(U) (`cell`: the cell
  values), with no search and no allocation (before issue 13: `cellPointWeights` with
  OpenFOAM's `pointToBarycentric` and `faceTriIs`, `cellTetIndices` allocating a `List`
  on a missed hint, and a walk that evaluated |S_f| for every face it visited; sample
  and locate then cost more than the core). Against the parcels at maxCo 1 (about one
  tracking step per flow step, the like-for-like comparison, since we sample and
  locate once per fibre step) the target is met in section 3; the phase split of
  section 3 is wall time on a shared machine, the ratio is CPU time.
- **Cost flat over time (section 8).** As fibres mix, the placement order no longer
  follows the mesh, and sampling and locating read the mesh data out of order. Every
  `fiberCloud::sortInterval` (20) flow steps the fibres of each set are put in the
  order of the cell of their middle segment (a stable sort, every per-fibre array
  moved with its fibre; each fibre's step is independent of the others, so no result
  changes), and back in fibre-id order at write times, so that the written files are
  byte for byte those of an unsorted run (tests/test_sampling.py) and restarts stay
  exact.
- **Fixed cost per flow step.** With a solved flow the carrier flow is rebuilt every
  step (point interpolation of U and of grad(U), `fvc::grad(U)`): the *other* column of
  2b, about 2 ms per step on this mesh whatever the number of fibres; it is most of the
  fibres' share at 1e2 fibres.
- **Start-up** (excluded from all per-step numbers; section 9): mesh, fibre placement,
  locating every segment, the carrier flow and the initial velocities; nothing is
  written at the start time. 1e6 fibres start in about 3 s (12 s at commit 77cf9d6):
  each fibre's first segment is located by a walk from the cell of a bin grid of cell
  centres (a few cells), no longer from the previous fibre's cell (across the mesh for
  `placement box`), and the placement arrays are reserved once; the initial velocities
  are sampled as in a step. The benchmarks place fibres with `placement box`; a `shape
  file` is read in linear time since commit 13ed402 (before it, reading was quadratic
  and every segment was located by an octree search, about 50 us per segment).
- **Output (section 9).** Binary field files are half the size of ascii (17 digits),
  written 4-7x and read by `read_results` 7-13x faster; ascii compressed is the
  smallest but 3-5x slower to write than ascii (gzip). The VTK `.vtp` is raw appended
  binary, about the size of the ascii state (every segment value on both end points).
- **Elastic joints (section 6).** About 4-5x the free chain per segment-step in the
  core (section 5 has its profile). In the coupled step: the shared per-segment pass
  (drag, inertia, as for the free chain), the joint state (two frames, the 3x3 relative
  rotation, the logarithm with an atan2, the inverse Jacobian with a sin/cos, the
  tangent: about a quarter of the instructions), and the one-pass block elimination
  (the blocks assembled in place, `A_i G` from its 3x3 blocks, one 6x6 LU and eight
  right-hand sides solved in SIMD rows per segment: 1.38x fewer instructions and 1.37x
  less time than the previous version, which was itself 1.27x faster than Eigen's
  `partialPivLu().inverse()` per block). What would cut it
  further: series for the logarithm and `beta` at the small joint angles of stiff
  fibres, a column-SIMD LU, and the vectorised multi-fibre layout above.
- **Second-order scheme (`scheme extrapolated`, docs/model.md 7.1).** One step is
  three projected steps plus an O(N) projection, about 3.3x the CPU time of a
  projected step (section 1). On the shear fibre the first-order error of the default
  grows with the simulated time while the second-order one stays small, so at the
  errors users ask for it is much cheaper (the target row above); on the pendulum the
  projected scheme is already second order in the period (symmetry) and the
  extrapolation only multiplies the cost, so it loses there, which is why it is not the
  default. What would cut it: sharing the per-segment resistance pass between the
  full step and the first half step (they start from the same state).
- **Thesis scheme.** Per step it is 20-35 % cheaper than the projected scheme (no
  rotation, no chain and velocity rebuild), but it is less accurate per step and, with
  cylinder inertia, diverges once |z| has grown enough for the axial inertia to turn
  negative (docs/model.md section 7), which happens sooner the smaller dt is (section
  4). At equal error it is therefore far more expensive than the default, or never gets
  there (section 1).
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="each script's --quick (about 1.5 min)")
    ap.add_argument("--only", nargs="*", choices=sorted(SCRIPTS), help="a subset")
    ap.add_argument("--output", type=Path, default=C.DOCS / "benchmarks.md")
    args = ap.parse_args(argv)
    names = args.only or list(SCRIPTS)
    sections = []
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    for name in names:
        mod, extra = SCRIPTS[name]
        t = time.perf_counter()
        sys.argv = [str(Path(mod.__file__)), *extra, *(["--quick"] if args.quick else [])]
        sections.append(mod.main(sys.argv[1:]))
        print(f"run_all: {name} done in {time.perf_counter() - t:.0f} s", file=sys.stderr,
              flush=True)
    cmd = "benchmarks/run_all.py" + (" --quick" if args.quick else "") + (
        " --only " + " ".join(names) if args.only else "")
    head = [
        "# Benchmarks\n",
        "Speed against error, throughput against OpenFOAM's own Lagrangian tracking, and "
        "the stability of the hard cases: generated by `benchmarks/run_all.py` (see "
        "benchmarks/README.md for what each script measures). Do not edit by hand.\n",
        f"*Machine: {C.machine()}; commit `{C.commit()}`; command: `{cmd}`; "
        f"{time.strftime('%Y-%m-%d %H:%M')}; {time.perf_counter() - t0:.0f} s in all; "
        f"1-minute load average {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end "
        "(this run adds 1). "
        "All numbers are medians of repeated measurements made side by side in the same "
        "run; the machine is shared, so compare ratios rather than absolute times.*\n",
    ]
    text = "\n".join(head) + "\n" + targets() + "\n" + ANALYSIS + "\n" + "\n".join(sections)
    if args.only and args.output.exists():
        old = args.output.read_text()
        first = old.split("\n## Targets", 1)
        # the page head (stamp) of the first full run is kept, plus a note
        note = (f"*Sections {', '.join(s.split('.', 1)[0][3:] for s in sections)} and their "
                f"targets regenerated by `{cmd}` on {time.strftime('%Y-%m-%d %H:%M')} "
                f"(commit `{C.commit()}`); the others are from the run stamped above.*\n")
        old = first[0].rstrip("\n") + "\n\n" + note + ("\n## Targets" + first[1]
                                                       if len(first) > 1 else "")
        # an earlier note stays unless every section it names is regenerated now
        now = {sec.split(".", 1)[0][3:] for sec in sections}

        def superseded(line: str) -> bool:
            if not line.startswith("*Sections ") or line == note.strip():
                return False
            named = line[len("*Sections "):].split(" and their targets", 1)[0]
            return {k.strip() for k in named.split(",")} <= now

        old = "\n".join(line for line in old.splitlines() if not superseded(line)) + "\n"
        # the blank lines of removed notes do not pile up above the targets
        top, sep, rest = old.partition("\n## Targets")
        old = re.sub(r"\n{3,}", "\n\n", top) + sep + rest
        text = splice(old, sections, targets())
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(f"run_all: wrote {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
