"""The set-up produced a working fiberIcoFoam (issue: foundation).

Reference: Debian's own ``icoFoam`` v1912 on the same case. fiberIcoFoam is
icoFoam plus a fibre cloud; with no fibres it must reproduce icoFoam's
velocity field to the last written digit.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest


def _run(app: str, case: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(
        [app, "-case", str(case)], env=env, capture_output=True, text=True, check=False
    )
    (case / f"log.{app}").write_text(proc.stdout + proc.stderr)
    assert proc.returncode == 0, f"{app} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    return proc


@pytest.mark.solver
def test_fiberIcoFoam_is_built_and_starts(foam_env: dict[str, str]) -> None:
    proc = subprocess.run(
        ["fiberIcoFoam", "-help"], env=foam_env, capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert "flexible fibres" in proc.stdout


@pytest.mark.solver
def test_cavity_flow_equals_icoFoam(
    foam_env: dict[str, str], stock_cavity: Path, tmp_path: Path
) -> None:
    other = tmp_path / "cavity-ico"
    subprocess.run(["cp", "-r", str(stock_cavity), str(other)], check=True)
    for case, solver in ((stock_cavity, "fiberIcoFoam"), (other, "icoFoam")):
        _run("blockMesh", case, foam_env)
        _run(solver, case, foam_env)
    times = sorted(p.name for p in other.iterdir() if p.name[0].isdigit() and p.name != "0")
    assert times, "icoFoam wrote no time folder"
    for t in times:
        for field in ("U", "p"):
            ours = (stock_cavity / t / field).read_text()
            ref = (other / t / field).read_text()
            assert ours == ref, f"{t}/{field} differs from icoFoam's"
    assert "no fibres, flow only" in (stock_cavity / "log.fiberIcoFoam").read_text()
