"""Every tutorial's Allrun, shortened to a few steps (smoke tests).

These fail on any error of the scripts, the solver or the pictures; the full
runs are not part of the suite (see each tutorial's README for them).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state, written_times

from cloudcase import coarsen_cavity, copy_tutorial, set_control

pytestmark = pytest.mark.solver


def _allrun(case: Path, env: dict[str, str], *args: str) -> str:
    proc = subprocess.run(
        ["./Allrun", *args], cwd=case, env=env, capture_output=True, text=True, check=False
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"Allrun failed ({proc.returncode}):\n{out[-3000:]}"
    return out


def _png_ok(path: Path) -> None:
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.shape[0] >= 200 and img.shape[1] >= 200, img.shape
    assert float(np.var(img[..., :3])) > 1e-4, f"{path} is blank"


def test_cavity_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = copy_tutorial("cavity", tmp_path, restore_zero=False)
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.04", writeInterval="0.02", deltaT="0.004")
    _allrun(case, foam_env)
    assert written_times(case) == ["0.02", "0.04"]   # nothing written at the start time
    state = read_state(case, "0.04")
    assert sum(s.n_fibers for s in state.values()) == 15
    pictures = sorted((case / "images").glob("*.png"))
    assert pictures
    for p in pictures:
        _png_ok(p)
    # Running Allrun again does not redo finished steps (logs are kept)
    out = _allrun(case, foam_env)
    assert "already run" in out


def test_imposed_shear_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = copy_tutorial("imposedShear", tmp_path, restore_zero=False)
    _allrun(case, foam_env, "-steps", "5", "100y", "yx")
    for flow, end in (("100y", "0.01"), ("yx", "0.7")):
        run = case / "runs" / flow
        assert written_times(run)[-1] == end
        s = read_state(run, end)
        assert sum(v.n_fibers for v in s.values()) == 50
        for p in (run / "images").glob("*.png"):
            _png_ok(p)


def test_imposed_shear_rejects_unknown_flow(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = copy_tutorial("imposedShear", tmp_path, restore_zero=False)
    proc = subprocess.run(
        ["./Allrun", "200y"], cwd=case, env=foam_env, capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "unknown flow '200y' (valid: y 10y 100y x yx)" in proc.stderr


def test_pendulum_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = copy_tutorial("pendulum", tmp_path, restore_zero=False)
    set_control(case, endTime="0.1", writeInterval="0.02")
    out = _allrun(case, foam_env)
    assert "total energy" in out
    for name in ("energy.png", "kineticEnergy.png", "positions.png"):
        _png_ok(case / "images" / name)


def test_flexible_shear_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    # through the flip (gammadot t = 6 of 12), written every 10 steps
    case = copy_tutorial("flexibleShear", tmp_path, restore_zero=False)
    set_control(case, endTime="0.6", writeInterval="10")
    out = _allrun(case, foam_env)
    assert "regimes agree with the reference" in out
    assert written_times(case)[-1] == "0.6"
    table = [ln for ln in (case / "regimes.md").read_text().splitlines() if ln.startswith("| S")]
    assert len(table) == 10 and all(ln.endswith("| yes |") for ln in table)
    regimes = {ln.split("|")[7].strip() for ln in table}
    assert regimes == {"rigid rotation", "springy rotation", "snake turn"}
    for name in ("endToEnd.png", "shapes.png"):
        _png_ok(case / "images" / name)


def test_duct_contraction_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The 3D tutorial (pimpleFoam + kEpsilon + the fiberCloud function object,
    fibres injected at the inlet from 0.05 s at 4000/s per set) to 0.07 s: the
    Allrun with its pictures runs, ``read_state`` reads the fibres, and each set
    injected floor(4000 (0.07 - 0.05)) = 80 fibres (analytic count), every one of
    them in the duct or escaped (nothing is removed at rebounding walls)."""
    case = copy_tutorial("ductContraction", tmp_path, restore_zero=False)
    set_control(case, endTime="0.07", writeInterval="0.01")
    _allrun(case, foam_env)
    assert written_times(case)[-1] == "0.07"
    state = read_state(case, "0.07")
    assert set(state) == {"stiff", "flexible"}
    for s in state.values():
        assert s.n_fibers + s.n_escaped + s.n_removed == 80, s.name
        assert s.n_fibers > 0
    pictures = sorted((case / "images").glob("*.png"))
    assert pictures
    for p in pictures:
        _png_ok(p)


def test_flocs_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """tutorials/flocs: one case of 30 fibres for two flow steps (and the study's plot
    of that one run); the log has the contact lines the plots read."""
    case = copy_tutorial("flocs", tmp_path, restore_zero=False)
    _allrun(case, foam_env, "-fibres", "30", "-endTime", "0.002")
    run = case / "runs" / "N16-mu0.3"
    assert written_times(run) == ["0.002"]
    state = read_state(run, "0.002")
    assert sum(s.n_fibers for s in state.values()) == 30
    log = (run / "log.fiberIcoFoam").read_text()
    assert "Contacts: frictional" in log and "fiberCloud: contacts" in log
    _png_ok(run / "flocs.png")
    for p in sorted((run / "images").glob("*.png")):
        _png_ok(p)


def test_channel_two_way_smoke(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """tutorials/channelTwoWay for 5 flow steps (0.01 s), one-way and two-way: the
    Allrun with both runs' pictures and compare.py runs; the two-way log's forces of
    the fibres on the fluid and of the fluid on the fibres are equal and opposite
    (Newton's third law: their sum to 1e-12 of their size) in every step; the one-way
    run has no coupling line. Momentum balance of the channel's air (the known answer):
    in the first steps the air moves as a plug in both runs, so the extra pressure
    force (Delta p_2 - Delta p_1) rho A carries the fibres' drag on the air, -F_x: the
    extra pressure drop agrees with -F_x/(rho A) within 5 % at 0.01 s (3 % as
    measured; the rest is the wall shear and the air's inertia, which the fibres
    change). Without the source the pressure drops would be equal."""
    case = copy_tutorial("channelTwoWay", tmp_path, restore_zero=False)
    _allrun(case, foam_env, "-steps", "5")
    one, two = case / "runs" / "oneWay", case / "runs" / "twoWay"
    for run in (one, two):
        assert written_times(run) == ["0.01"]
        assert sum(s.n_fibers for s in read_state(run, "0.01").values()) == 150
    assert "coupling: force" not in (one / "log.fiberIcoFoam").read_text()
    log = (two / "log.fiberIcoFoam").read_text()
    lines = re.findall(
        r"force of the fibres on the fluid \(([^)]*)\) N, of the fluid on the fibres"
        r" \(([^)]*)\) N",
        log,
    )
    assert len(lines) == 5
    f = np.array([[[float(x) for x in g.split()] for g in pair] for pair in lines])
    assert np.all(f[:, 0, 0] < 0)  # the fibres at rest hold the air back
    np.testing.assert_allclose(f[:, 0] + f[:, 1], 0, atol=1e-12 * np.abs(f).max())
    row = (case / "pressureDrop.dat").read_text().splitlines()[-1].split()
    t, dp1, dp2, diff, extra = (float(x) for x in row[:5])
    assert t == pytest.approx(0.01)
    assert dp2 > 2 * dp1 > 0
    assert diff == pytest.approx(extra, rel=0.05)
    for p in [*(case / "images").glob("*.png"), one / "images" / "U_t0.01.png"]:
        _png_ok(p)
