"""fiberCloud in OpenFOAM: flow modes, restart, bad input (coupling issue).

References, by test:
- analytic linear flow vs frozen interpolated flow: cellPoint interpolation of
  a linear field on a uniform hexahedral mesh is exact away from the boundary
  (and Gauss grad of a linear field with exact boundary values is exact), so
  the two modes must give the same trajectories to round-off (1e-8 asserted);
- restart: the uninterrupted run of the same case (1e-10 relative asserted);
- bad input: the documented error message and a non-zero exit, nothing written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state, written_times

from cloudcase import (
    coarsen_cavity,
    copy_tutorial,
    expect_clean_failure,
    fiber_set,
    initial_state,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

G_PLANAR = np.array([[0.0, 10.0, 0.0], [5.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # u = (10y, 5x, 0)
INTERIOR = "type box; count 4; min (0.03 0.03 0.05); max (0.07 0.07 0.05); seed 7;"


def _tensor(G: np.ndarray) -> str:
    return "(" + " ".join(f"{g:.17g}" for g in G.ravel()) + ")"


def _sets() -> str:
    return fiber_set(
        "straight", "shape straight; direction (1 1 0);", INTERIOR
    ) + fiber_set(
        "zig", "shape zigzag; direction (0 1 0); angle 60;", INTERIOR.replace("7;", "8;")
    )


@pytest.fixture()
def box(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.02", deltaT="1e-4", writeInterval="0.01")
    run(["blockMesh"], case, foam_env)
    return case


def _all_state(case: Path, time: str) -> dict[str, np.ndarray]:
    s = read_state(case, time)
    return {
        f"{k}.{q}": getattr(v, q) for k, v in s.items() for q in ("centre", "axis", "velocity")
    }


def test_linear_flow_equals_frozen_interpolated_flow(
    box: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    from cloudcase import write_linear_U

    lin = box
    write_cloud_properties(
        lin, flow=f"type linear; U0 (0 0 0); G {_tensor(G_PLANAR)};", sets=_sets()
    )
    frozen = tmp_path / "frozen"
    import shutil

    shutil.copytree(lin, frozen)
    write_cloud_properties(frozen, flow="type interpolated; frozen true;", sets=_sets())
    write_linear_U(frozen, foam_env, np.zeros(3), G_PLANAR)

    run(["fiberIcoFoam"], lin, foam_env)
    run(["fiberIcoFoam"], frozen, foam_env)
    assert "frozen flow (not solved)" in (frozen / "log.fiberIcoFoam").read_text()

    a, b = _all_state(lin, "0.02"), _all_state(frozen, "0.02")
    assert a.keys() == b.keys()
    for key in a:
        scale = np.abs(a[key]).max()
        err = np.abs(a[key] - b[key]).max() / scale
        assert err < 1e-8, f"{key}: relative difference {err:.3g}"
    # The fibres did move: not a comparison of two initial states
    start = {f"{k}.centre": v.centre for k, v in initial_state(lin, foam_env).items()}
    assert np.abs(a["straight.centre"] - start["straight.centre"]).max() > 1e-4


@pytest.mark.parametrize("flow", ["linear", "solved"])
def test_restart_reproduces_uninterrupted_run(
    flow: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    import shutil

    if flow == "linear":
        case = copy_tutorial("imposedShear", tmp_path)
        set_control(case, endTime="0.02", deltaT="1e-4", writeInterval="0.01")
        write_cloud_properties(
            case, flow=f"type linear; G {_tensor(G_PLANAR)};", sets=_sets()
        )
    else:
        case = copy_tutorial("cavity", tmp_path)
        # 20x20 cells, short run; binary output so that U and phi restart exactly
        coarsen_cavity(case, 20)
        set_control(
            case, endTime="0.4", deltaT="0.02", writeControl="timeStep", writeInterval="10",
            writeFormat="binary",
        )
        sets = fiber_set(
            "fibers",
            "shape straight; direction (1 0 0);",
            "type box; count 3; min (0.03 0.06 0.005); max (0.07 0.08 0.005); seed 3;",
        )
        write_cloud_properties(
            case, flow="type interpolated;", sets=sets, time_step="type fixed; deltaT 5e-3;"
        )
    run(["blockMesh"], case, foam_env)
    restarted = tmp_path / "restarted"
    shutil.copytree(case, restarted)
    run(["fiberIcoFoam"], case, foam_env)

    times = written_times(case)
    assert len(times) == 2, times   # nothing written at the start time
    mid, end = times[0], times[1]
    # Restart from the middle write time of the first run
    shutil.copytree(case / mid, restarted / mid)
    set_control(restarted, startFrom="latestTime")
    run(["fiberIcoFoam"], restarted, foam_env)
    assert "Restart: read" in (restarted / "log.fiberIcoFoam").read_text()

    a, b = _all_state(case, end), _all_state(restarted, end)
    for key in a:
        if not key.endswith(".centre"):
            continue
        err = np.abs(a[key] - b[key]).max() / np.abs(a[key]).max()
        assert err < 1e-10, f"{key}: restart differs by {err:.3g} (relative)"


BAD_INPUTS = {
    "unknown top-level keyword": (
        "extra", "wallInteractions rebound;", "Unknown keyword 'wallInteractions'"
    ),
    "unknown flow model": ("flow", "type potential;", "Unknown carrierFlow"),
    "unknown force term": ("set", "forces (viscousDrag lift);", "unknown force term 'lift'"),
    "unknown set keyword": ("set", "colour red;", "Unknown keyword 'colour'"),
    "d <= 0": ("set", "d 0;", "Entry 'd' of fibre set bad, segment 0 = 0: must be > 0"),
    "N < 1": ("set", "segments 0;", "Entry 'segments' of fibre set bad = 0"),
    "aspect ratio too small": ("set", "d 5e-4;", "exp(1.24^2)"),
    "unknown wall interaction": (
        "extra", "wallInteraction bounce;", "Valid values: 3(rebound stick remove)"
    ),
    "outside the mesh": ("placement", "type points; points ((0.2 0.05 0.05));", "outside the mesh"),
}


@pytest.mark.parametrize("what", sorted(BAD_INPUTS))
def test_bad_input_is_a_clear_error(what: str, box: Path, foam_env: dict[str, str]) -> None:
    where, text, message = BAD_INPUTS[what]
    placement = text if where == "placement" else INTERIOR
    body = "shape straight; direction (1 0 0);" + (f"\n        {text}" if where == "set" else "")
    flow = text if where == "flow" else "type linear; G (0 1 0 0 0 0 0 0 0);"
    extra = text if where == "extra" else ""
    if where == "extra" and text.startswith("wallInteraction "):
        # replaces the scene's own entry
        (box / "constant").mkdir(exist_ok=True)
    write_cloud_properties(box, flow=flow, sets=fiber_set("bad", body, placement), extra=extra)
    if where == "extra" and text.startswith("wallInteraction "):
        p = box / "constant" / "fiberCloudProperties"
        p.write_text(p.read_text().replace("wallInteraction remove;", ""))
    # Nothing written: no new time folder, 0/ untouched
    expect_clean_failure(box, foam_env, message, what)


def test_fast_cellpoint_equals_openfoam_cellpoint(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Reference: OpenFOAM's interpolationCellPoint (fastCellPoint false) on a solved,
    non-linear cavity flow on a graded mesh; the cached-tetrahedron path must give
    the same trajectories to round-off (1e-12 relative asserted)."""
    import shutil

    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 30)
    set_control(case, endTime="0.4", deltaT="0.01", writeControl="timeStep", writeInterval="40")
    sets = fiber_set(
        "fibers",
        "shape zigzag; direction (1 0 0); angle 60;",
        "type box; count 20; min (0.01 0.01 0.005); max (0.09 0.09 0.005); seed 5;",
    )
    write_cloud_properties(
        case, flow="type interpolated;", sets=sets, time_step="type fixed; deltaT 2e-3;"
    )
    slow = tmp_path / "slow"
    shutil.copytree(case, slow)
    write_cloud_properties(
        slow, flow="type interpolated; fastCellPoint false;", sets=sets,
        time_step="type fixed; deltaT 2e-3;",
    )
    for c in (case, slow):
        run(["blockMesh"], c, foam_env)
        run(["fiberIcoFoam"], c, foam_env)
    a, b = _all_state(case, "0.4"), _all_state(slow, "0.4")
    for key in a:
        err = np.abs(a[key] - b[key]).max() / np.abs(b[key]).max()
        assert err < 1e-12, f"{key}: {err:.3g}"
    start = {f"{k}.centre": v.centre for k, v in initial_state(case, foam_env).items()}
    assert np.abs(a["fibers.centre"] - start["fibers.centre"]).max() > 1e-4
