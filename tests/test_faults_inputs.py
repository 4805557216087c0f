"""Faults and bad inputs of issue 25, items 5-8, 12, 13 and the flow-NaN message.

Each test ran on the code before its fix and failed there (the "Before:" line of its
docstring); the expected values come from the rules below, not from the code:

- a fluid viscosity nu <= 0 (constant/transportProperties), or rhoFluid 0 with fluid
  forces, is a FatalIOError naming the entry, the same in checkFiberCloud (with and
  without a mesh), fiberIcoFoam and the fiberCloud function object;
- an injection rate whose count over [start, min(end, endTime)] exceeds the largest
  32-bit label, 2^31 - 1 = 2147483647, is refused at check time, naming the set and
  the entry;
- the memory of the planned fibres is refused above the machine's available memory
  and warned about above half of it, with the numbers; the estimate agrees with the
  peak resident memory measured by ``/usr/bin/time -v``;
- SIGTERM stops a run inside a long step (sub-steps, injection) within seconds, with
  exit 143, one line naming where, and nothing of the step written;
- a parallel run stops collectively on SIGTERM (mpirun forwards it): exit 143, the
  stop line, the log not cut, no partial time;
- a non-physical state (a fibre far faster than the flow, explicit elastic moments
  past their limit) stops the run naming the fibre, the time and the quantity;
- a non-finite flow at a fibre is reported as the flow's fault, naming the cell.
"""

from __future__ import annotations

import math
import os
import re
import signal
import struct
import subprocess
import time
from pathlib import Path

import pytest
from test_parallel import DECOMPOSE, MPIRUN

from cloudcase import (
    copy_tutorial,
    expect_clean_failure,
    fiber_set,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

#: the largest label of the build (WM_LABEL_SIZE=32)
LABEL_MAX = 2**31 - 1
GIB = 1024.0**3


def _folders(case: Path) -> list[str]:
    return sorted(p.name for p in case.iterdir() if not p.name.startswith("log."))


def _set_nu(case: Path, value: str) -> None:
    path = case / "constant" / "transportProperties"
    text, n = re.subn(r"(?m)^nu\s+[^;]*;", f"nu {value};", path.read_text())
    assert n == 1
    path.write_text(text)


def _check(
    case: Path, env: dict[str, str], extra: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """checkFiberCloud on ``case`` (its output on stdout), extra environment."""
    return run(["checkFiberCloud"], case, {**env, **(extra or {})}, check=False)


def _functions(case: Path, *entries: str) -> None:
    path = case / "system" / "controlDict"
    path.write_text(path.read_text() + "\nfunctions { " + " ".join(entries) + " }\n")


# --------------------------------------------------------------------------- #
# item 5: viscosity and fluid density
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("nu", ["0", "-1.5e-05"])
def test_bad_viscosity_is_an_error_in_checker_solver_and_function_object(
    nu: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Before: nu 0 was a SIGFPE in fiberSet::minResponseTime (exit 136) in the
    checker and the solver; nu < 0 an error of the core naming the fibre set's line
    in fiberCloudProperties, not transportProperties."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.002", writeInterval="0.001")
    _set_nu(case, nu)
    message = f"Entry 'nu' in constant/transportProperties = {float(nu):g} m2/s"
    where = f'(file "{case}/constant/transportProperties", line '
    proc = _check(case, foam_env)  # no mesh: the rules that need none
    assert proc.returncode == 1, proc.stdout[-2000:]
    assert message in proc.stdout and "must be > 0 and finite" in proc.stdout, proc.stdout
    assert where in proc.stdout, proc.stdout
    run(["blockMesh"], case, foam_env)
    proc = _check(case, foam_env)  # the real cloud
    assert proc.returncode == 1 and message in proc.stdout and where in proc.stdout, proc.stdout[
        -2000:
    ]
    expect_clean_failure(case, foam_env, message)
    # the function object in icoFoam reads the solver's transportProperties
    _functions(case, 'fibres { type fiberCloud; libs ("libfiberCloud.so"); }')
    before = _folders(case)
    proc = run(["icoFoam"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode not in (0, 136) and message in out, out[-2000:]
    assert _folders(case) == before


def test_no_fluid_with_fluid_forces_is_an_error(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """rhoFluid 0 (no fluid, as the pendulum tutorial) with viscousDrag. Before: a
    SIGFPE in fiberSet::minResponseTime (exit 136)."""
    case = copy_tutorial("imposedShear", tmp_path)
    path = case / "constant" / "fiberCloudProperties"
    text, n = re.subn(r"(?m)^rhoFluid\s+[^;]*;", "rhoFluid 0;", path.read_text())
    assert n == 1
    path.write_text(text)
    proc = _check(case, foam_env)
    assert proc.returncode == 1, proc.stdout[-2000:]
    assert "Entry 'rhoFluid' = 0 kg/m3" in proc.stdout and "selects viscousDrag" in proc.stdout
    assert (
        "rhoFluid must be > 0 with viscousDrag, correlationDrag, dynamicDrag or strainTorque"
        in proc.stdout
    )


# --------------------------------------------------------------------------- #
# item 6: an injection count beyond a label
# --------------------------------------------------------------------------- #
def _inject(case: Path, rate: str) -> None:
    """The imposedShear tutorial's set ``horizontal`` also injects through its walls."""
    path = case / "constant" / "fiberCloudProperties"
    text = path.read_text().replace(
        "    horizontal\n    {",
        f"    horizontal\n    {{\n        injection {{ type patch; patch walls; rate {rate}; }}",
        1,
    )
    assert "rate" in text
    path.write_text(text)


def test_injection_rate_beyond_a_label_is_refused_at_check_time(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Before: rate 1e300: the checker said ok, the solver died by SIGFPE in
    injectionSpec::count (exit 136) at its first step."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.002", writeInterval="0.001")
    _inject(case, "1e300")
    message = "Entry 'fiberSets.horizontal.injection.rate' = 1e+300 fibres/s"
    proc = _check(case, foam_env)
    assert proc.returncode == 1, proc.stdout[-2000:]
    assert message in proc.stdout, proc.stdout
    assert f"more than a fibre count can hold (the largest label, {LABEL_MAX})" in proc.stdout
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(case, foam_env, message)


@pytest.mark.parametrize(("rate", "ok"), [("2.1e9", True), ("2.2e9", False)])
def test_injection_count_limit_is_the_largest_label(
    rate: str, ok: bool, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """endTime 1 s: 2.1e9 fibres fit a label (2147483647), 2.2e9 do not. The memory
    check is lifted (FOAMFIBER_MEM_AVAILABLE = 1e18 bytes) so that only the count
    decides. Before: both were ok at check time."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="1")
    _inject(case, rate)
    proc = _check(case, foam_env, {"FOAMFIBER_MEM_AVAILABLE": "1e18"})
    assert (proc.returncode == 0) == ok, proc.stdout[-2000:]
    assert ("injection.rate" in proc.stdout) != ok, proc.stdout[-2000:]


# --------------------------------------------------------------------------- #
# item 7: memory of the planned fibres
# --------------------------------------------------------------------------- #
def _count(case: Path, count: int, segments: int = 7) -> None:
    """The set ``horizontal`` of the imposedShear tutorial with ``count`` fibres."""
    path = case / "constant" / "fiberCloudProperties"
    text = path.read_text().replace("count   17;", f"count   {count};", 1)
    text = text.replace("segments        7;", f"segments        {segments};", 1)
    path.write_text(text)


MEMORY = re.compile(
    r"Fibre set horizontal: (\d+) fibres \((\d+) placed\) of (\d+) segments = (\d+) segments"
    r" need about ([\d.e+-]+) GiB \(([\d.]+) bytes per segment, ([\d.]+) per fibre"
    r".*the machine has ([\d.e+-]+) GiB available"
)


def _memory_message(case: Path, env: dict[str, str], available: float) -> re.Match[str]:
    proc = _check(case, env, {"FOAMFIBER_MEM_AVAILABLE": f"{available:.0f}"})
    m = MEMORY.search(proc.stdout)
    assert m, proc.stdout[-3000:]
    return m


def test_memory_above_the_available_is_refused_and_above_half_warned(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """100000 fibres of 7 segments: refused when the machine has 64 MiB available,
    a warning at 1.5 times the estimate (above half of the memory), nothing at 2.5
    times. Before: no check (the checker said ok, or the allocation failed)."""
    case = copy_tutorial("imposedShear", tmp_path)
    _count(case, 100000)
    proc = _check(case, foam_env, {"FOAMFIBER_MEM_AVAILABLE": str(64 * 1024**2)})
    assert proc.returncode == 1, proc.stdout[-2000:]
    m = MEMORY.search(proc.stdout)
    assert m, proc.stdout[-3000:]
    assert proc.stdout.count("error:") == 1 and "error: Fibre set horizontal" in proc.stdout
    fibres, placed, n, segments = (int(m.group(i)) for i in range(1, 5))
    assert (fibres, placed, n, segments) == (100000, 100000, 7, 700000)
    assert float(m.group(8)) == pytest.approx(64 / 1024, rel=1e-2)
    need = float(m.group(5)) * GIB
    assert need == pytest.approx(
        segments * float(m.group(6)) + fibres * float(m.group(7)), rel=1e-2
    )
    proc = _check(case, foam_env, {"FOAMFIBER_MEM_AVAILABLE": f"{1.5 * need:.0f}"})
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert "warning: Fibre set horizontal: 100000 fibres" in proc.stdout
    assert "more than 50 % of it" in proc.stdout
    proc = _check(case, foam_env, {"FOAMFIBER_MEM_AVAILABLE": f"{2.5 * need:.0f}"})
    assert proc.returncode == 0 and "GiB available" not in proc.stdout, proc.stdout[-2000:]


def test_memory_of_a_count_no_machine_has_is_refused_before_allocating(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """count 2000000000 (1.4e10 segments, terabytes): the checker and the solver
    refuse it at once, against the machine's MemAvailable. Before: the allocation
    took all the machine's memory until the system killed the checker (measured
    once, count 1e8: signal 9 at 23 GB resident; not rerun here)."""
    case = copy_tutorial("imposedShear", tmp_path)
    _count(case, 2000000000)
    start = time.monotonic()
    proc = _check(case, foam_env)
    assert proc.returncode == 1, proc.stdout[-2000:]
    assert time.monotonic() - start < 30
    assert "2000000000 placed" in proc.stdout and "(MemAvailable of /proc/meminfo)" in proc.stdout
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(case, foam_env, "GiB available (MemAvailable of /proc/meminfo)")


def test_a_fibre_of_more_segments_than_memory_is_refused(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """segments 2000000000 (one fibre of them needs terabytes): refused at the entry
    segments before anything of that size is allocated. Before (measured once with
    segments 1e8, not rerun here): the checker was killed by the system (signal 9)
    for want of memory."""
    case = copy_tutorial("imposedShear", tmp_path)
    _count(case, 17, segments=2000000000)
    start = time.monotonic()
    proc = _check(case, foam_env)
    assert proc.returncode == 1, proc.stdout[-2000:]
    assert time.monotonic() - start < 30
    assert "Entry 'segments' of fibre set horizontal = 2000000000" in proc.stdout
    assert "(MemAvailable of /proc/meminfo)" in proc.stdout


def _peak_rss_kB(case: Path, env: dict[str, str]) -> int:
    proc = subprocess.run(
        ["/usr/bin/time", "-v", "fiberIcoFoam", "-case", str(case)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
    assert m, proc.stderr[-2000:]
    return int(m.group(1))


def test_memory_estimate_agrees_with_the_measured_peak(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The estimate per fibre against the peak resident memory of two runs (2 steps
    and a write of the state and the VTK file) of 1000 and 41000 fibres of 7
    segments: the difference of the peaks over 40000 fibres is within 15 % of the
    estimate of 40000 fibres (the formula: bytes per segment x 7 + bytes per fibre,
    printed by the checker)."""
    peaks = []
    for n in (1000, 41000):
        case = copy_tutorial("imposedShear", tmp_path / str(n))
        set_control(case, endTime="0.002", writeInterval="0.002")
        _count(case, n)
        run(["blockMesh"], case, foam_env)
        peaks.append(_peak_rss_kB(case, foam_env))
    m = _memory_message(case, foam_env, 1e6)  # one fibre fits, 41000 do not
    estimate = 40000 * (7 * float(m.group(6)) + float(m.group(7)))
    measured = (peaks[1] - peaks[0]) * 1024.0
    assert measured == pytest.approx(estimate, rel=0.15), (measured, estimate, peaks)


# --------------------------------------------------------------------------- #
# item 8: a stop inside a long step
# --------------------------------------------------------------------------- #
STOP = re.compile(
    r"fiberIcoFoam: stopped by SIGTERM at time (\S+) (.+) \(the step is abandoned: nothing"
    r" of it is written\); last complete time (\S+)\n"
)


def _sigterm_after(
    case: Path, env: dict[str, str], ready: str, delay: float
) -> tuple[int, str, float]:
    """Start fiberIcoFoam, SIGTERM ``delay`` s after ``ready`` is in its log; its exit
    code, log and the seconds from the signal to the exit (killed after 20 s)."""
    log = case / "log.fiberIcoFoam"
    with log.open("w") as out:
        proc = subprocess.Popen(
            ["fiberIcoFoam", "-case", str(case)],
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
        try:
            deadline = time.monotonic() + 120
            while ready not in log.read_text():
                assert time.monotonic() < deadline and proc.poll() is None, log.read_text()
                time.sleep(0.05)
            time.sleep(delay)
            assert proc.poll() is None, log.read_text()[-2000:]
            proc.send_signal(signal.SIGTERM)
            sent = time.monotonic()
            try:
                code = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                code = -1
            waited = time.monotonic() - sent
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return code, log.read_text(), waited


def test_sigterm_inside_a_long_flow_step_of_sub_steps(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """2000 fibres, 100000 fibre sub-steps per flow step (the first flow step takes
    minutes): SIGTERM 2 s into it stops the run within 5 s, exit 143, naming where in
    the step (sub-step, set), nothing written. Before: the signal waited for the end of the flow
    step (no exit within 20 s)."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.003", deltaT="1e-3", writeInterval="1e-3")
    _count(case, 2000)
    path = case / "constant" / "fiberCloudProperties"
    text, n = re.subn(
        r"timeStep\s*\{[^}]*\}",
        "timeStep { type fixed; deltaT 1e-8; maxSubSteps 100000; }",
        path.read_text(),
    )
    assert n == 1
    path.write_text(text)
    run(["blockMesh"], case, foam_env)
    before = _folders(case)
    code, log, waited = _sigterm_after(case, foam_env, "Starting time loop", 2.0)
    assert code == 143 and waited < 5, (code, waited, log[-2000:])
    m = STOP.search(log)
    assert m, log[-2000:]
    assert m.group(1) == "0.001" and m.group(3) == "0"
    # wherever in the step the flag was seen: a sub-step, a set's step or locate
    assert re.fullmatch(
        r"in the fibre sub-step \d+ of 100000|in the fibre step of set \w+ \(fibre \d+ of \d+\)"
        r"|while locating the fibres of set \w+ \(fibre \d+ of \d+\)",
        m.group(2),
    ), m.group(2)
    assert _folders(case) == before


def test_sigterm_inside_a_long_injection(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """rate 1e9: the first step injects 1e6 fibres (one segment each): SIGTERM 0.5 s
    after the time loop starts stops it within 5 s, exit 143, naming the injection,
    nothing written. Before: no reaction within 20 s (the issue: more than 12 minutes;
    with the per-segment cells grown geometrically the whole step, injection, locating
    and the write of 1e6 fibres, now takes 13 s, so the signal comes earlier than the
    2 s it was sent at before, to land inside the injection)."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.001", deltaT="1e-3", writeInterval="1e-3")
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 1 0 0 0 0 0 0 0);",
        sets=re.sub(
            r"\n\s*placement\s*\{\s*\}",
            "",
            fiber_set(
                "many",
                "segments 1; shape straight; direction (1 0 0);"
                " injection { type patch; patch walls; rate 1e9; }",
                "",
            ),
        ),
    )
    run(["blockMesh"], case, foam_env)
    before = _folders(case)
    code, log, waited = _sigterm_after(case, foam_env, "Starting time loop", 0.5)
    assert code == 143 and waited < 5, (code, waited, log[-2000:])
    m = STOP.search(log)
    assert m, log[-2000:]
    assert m.group(1) == "0.001" and m.group(3) == "0"
    assert re.fullmatch(
        r"in the fibre injection of set many \(fibre \d+ of 1000000 of this step\)", m.group(2)
    ), m.group(2)
    assert _folders(case) == before


# --------------------------------------------------------------------------- #
# item 13: a collective stop in parallel
# --------------------------------------------------------------------------- #
def _mpirun_then_sigterm(
    case: Path, env: dict[str, str], target: str
) -> tuple[int, str, list[str], float]:
    """``mpirun --oversubscribe -np 2 fiberIcoFoam -parallel`` on ``case``; after 20
    steps SIGTERM to ``target``: "rank1" (the second rank only), "ranks" (both, as a
    batch system's cancel does) or "mpirun". Exit code of mpirun, its output, the
    processor time folders, the seconds from the signal to the end (killed after
    20 s)."""
    cmd = [*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel", "-case", str(case)]
    log = case / "log.fiberIcoFoam"
    with log.open("w") as out:
        proc = subprocess.Popen(
            cmd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )
        try:
            deadline = time.monotonic() + 120
            while "Time = 0.02\n" not in log.read_text():
                assert time.monotonic() < deadline and proc.poll() is None, log.read_text()
                time.sleep(0.05)
            ranks = subprocess.run(
                ["pgrep", "-P", str(proc.pid), "-x", "fiberIcoFoam"],
                capture_output=True,
                text=True,
                check=False,
            ).stdout.split()
            assert len(ranks) == 2, ranks
            pids = {"rank1": [max(ranks, key=int)], "ranks": ranks, "mpirun": [str(proc.pid)]}
            sent = time.monotonic()
            for pid in pids[target]:
                os.kill(int(pid), signal.SIGTERM)
            try:
                code = proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                code = -1
            waited = time.monotonic() - sent
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    times = sorted(
        p.name for d in case.glob("processor*") for p in d.iterdir() if p.name != "constant"
    )
    return code, log.read_text(), times, waited


@pytest.fixture()
def decomposed_shear(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    """The imposedShear tutorial in two parts, 1e6 steps, a write every 5000 steps."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="1000", deltaT="1e-3", writeInterval="5")
    run(["blockMesh"], case, foam_env)
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], case, foam_env)
    return case


@pytest.mark.parametrize("target", ["rank1", "ranks"])
def test_parallel_sigterm_is_a_collective_stop(
    target: str, decomposed_shear: Path, foam_env: dict[str, str]
) -> None:
    """SIGTERM to the second rank only, or to both: every rank stops after the same
    step (a reduce of the flag), the master prints the stop line naming the last
    complete time 0, mpirun ends with 143 within 5 s, the log ends with whole lines,
    no processor time folder is written. Before (rank1): the signalled rank left the
    time loop alone and aborted the job with 143 while the master was in the next
    step: no stop line."""
    code, text, times, waited = _mpirun_then_sigterm(decomposed_shear, foam_env, target)
    assert code == 143 and waited < 5, (code, waited, text[-3000:])
    m = re.search(r"\nfiberIcoFoam: stopped by SIGTERM at time (\S+); last complete time 0\n", text)
    assert m, text[-3000:]
    assert float(m.group(1)) >= 0.02
    assert text.count("stopped by SIGTERM") == 1
    fibre_lines = [line for line in text.splitlines() if line.startswith("fiberCloud: fibres")]
    assert fibre_lines and fibre_lines[-1].endswith(" kB"), fibre_lines[-1:]
    assert times == ["0", "0"], times


def test_parallel_sigterm_to_mpirun_ends_the_ranks_without_a_partial_time(
    decomposed_shear: Path, foam_env: dict[str, str]
) -> None:
    """SIGTERM to mpirun (Open MPI 4.1): mpirun forwards it to the ranks and tears
    the job down itself (its exit code is 1 whatever the ranks return, and it stops
    forwarding their output, so the stop line cannot reach the log). The ranks stop
    at the next step boundary: the job ends within 5 s and every processor time
    folder written is complete (its cloud state written last)."""
    code, text, times, waited = _mpirun_then_sigterm(decomposed_shear, foam_env, "mpirun")
    assert code != 0 and waited < 5, (code, waited, text[-3000:])
    for d in decomposed_shear.glob("processor*"):
        for t in d.iterdir():
            if t.name not in ("0", "constant"):
                assert (t / "uniform" / "fiberCloudState").is_file(), t


# --------------------------------------------------------------------------- #
# item 12: non-physical states
# --------------------------------------------------------------------------- #
def _frozen_fast_flow(case: Path, speed: str) -> None:
    """A frozen uniform flow of ``speed`` m/s along x in the imposedShear box."""
    u = case / "0" / "U"
    text = u.read_text().replace("uniform (0 0 0)", f"uniform ({speed} 0 0)")
    text = text.replace("type            noSlip;", f"type fixedValue; value uniform ({speed} 0 0);")
    u.write_text(text)
    path = case / "constant" / "fiberCloudProperties"
    text, n = re.subn(
        r"flow\s*\{[^}]*\}", "flow { type interpolated; frozen true; }", path.read_text(), count=1
    )
    assert n == 1
    path.write_text(text.replace("initialVelocity fluid;", "initialVelocity zero;"))


def test_fibres_far_faster_than_the_flow_stop_the_run(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A frozen flow of 1e6 m/s, fibres released at rest (segment Reynolds number
    3.3e6): in the first step of 1 ms they reach thousands of m/s, farther per step
    than the whole box (its diagonal sqrt(3) x 0.1 m = 0.1732 m). Before: the fibres
    stuck at the walls and the run ended with exit 0."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.02", writeInterval="0.01")
    _frozen_fast_flow(case, "1e6")
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(
        case,
        foam_env,
        "the fibre step gave a non-physical state: segment 0 moves at",
    )
    out = (case / "log.fiberIcoFoam").read_text()
    assert "more than the mesh's extent 0.1732 m per step" in out, out[-2000:]
    assert "in the flow step to time 0.001, sub-step 1 of 1" in out
    assert "Likely cause: the flow's largest speed 1e+06 m/s carries a fibre 1000 m" in out


def test_explicit_elastic_moments_past_their_limit_stop_the_run(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """E = 1e30 with explicit moments (dt is about 1e10 x their stability limit):
    the joint vibrations grow without bound. Before: the fibre stuck at a wall and
    the run ended with exit 0."""
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.02", writeInterval="0.01")
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 1 0 0 0 0 0 0 0);",
        sets=fiber_set(
            "flexible",
            "shape zigzag; direction (1 0 0); angle 60;"
            " forces (viscousDrag dynamicDrag strainTorque elasticJoints);"
            " elasticJoints { E 1e30; moments explicit; }",
            "type points; points ((0.05 0.05 0.05));",
        ),
        extra="wallInteraction stick;",
    )
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(case, foam_env, "Fibre set flexible, fibre 0: the fibre step gave a")
    out = (case / "log.fiberIcoFoam").read_text()
    assert "non-physical state" in out or "non-finite state" in out, out[-2000:]
    assert "x the stability limit of explicit elastic moments" in out, out[-2000:]


# --------------------------------------------------------------------------- #
# messages: a NaN in the flow field is the flow's fault
# --------------------------------------------------------------------------- #
def _nan_into_binary_field(path: Path, cell: int) -> None:
    """Set the x component of cell ``cell`` of a binary volVectorField file to NaN."""
    data = path.read_bytes()
    m = re.search(rb"internalField\s+nonuniform\s+List<vector>\s+(\d+)\s*\(", data)
    assert m, data[:400]
    at = m.end() + 24 * cell
    path.write_bytes(data[:at] + struct.pack("<d", math.nan) + data[at + 8 :])


def test_nan_in_the_flow_field_is_named_as_the_flows_fault(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The cavity tutorial's U (binary, 20 x 20) with a NaN in the cell of fibre 0's
    segment 0, run on as a frozen flow. Before: "Likely cause: dt = ... is ... x the
    smallest translational response time", blaming the fibre time step."""
    case = copy_tutorial("cavity", tmp_path)
    bm = case / "system" / "blockMeshDict"
    bm.write_text(bm.read_text().replace("(100 100 1)", "(20 20 1)"))
    set_control(case, endTime="0.01", deltaT="0.005", writeInterval="0.01", writeFormat="binary")
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    cells = (case / "0.01" / "lagrangian" / "fiberCloud" / "positions").read_text()
    first = re.search(r"\(\s*\([^()]*\)\s+(\d+)", cells)
    assert first, cells[:400]
    cell = int(first.group(1))
    _nan_into_binary_field(case / "0.01" / "U", cell)
    path = case / "constant" / "fiberCloudProperties"
    text, n = re.subn(
        r"(flow\s*\{[^}]*?type\s+interpolated;)", r"\1 frozen true;", path.read_text(), count=1
    )
    assert n == 1
    path.write_text(text)
    set_control(case, startFrom="latestTime", endTime="0.02")
    proc = run(["fiberIcoFoam"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    assert "Likely cause: the flow sampled at segment" in out, out[-3000:]
    assert "the flow field U holds NaN or Inf there" in out
    assert not (case / "0.015").exists()
