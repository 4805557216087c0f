"""Sampling, locating and memory order of the fibre cloud (issue 13).

References, by test:
- fast sampling paths (cellPoint: the tetrahedron and barycentric weights of
  each centre computed where it is located, meshLocator; cell: the cell
  values read directly) against OpenFOAM's own interpolation classes
  (``fastCellPoint false``: interpolationCellPoint / interpolationCell, the
  independent implementation) on a solved, non-linear cavity flow: the fluid
  velocity u and rotation Omega at every segment centre (``initialVelocity
  fluid`` sets v = u, omega = Omega, written by ``checkFiberCloud
  -writeInitialState``) to round-off (1e-12 relative asserted), and the
  trajectories, in which E enters through the strain torque, to round-off;
- scheme extrapolated with the cloud's sampler (the flow at the half-step
  centres): the order in dt against Richardson's estimate from successive
  halvings of dt (>= 1.8 asserted; without the sampler, first order in
  grad(u): < 1.5 asserted);
- memory order: the same solved run with the fibres sorted into mesh order
  (as built) and in placement order (FOAMFIBER_NO_SORT): every written file
  byte for byte the same (each fibre's step is independent of the others and
  the files are written in fibre-id order).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state

from cloudcase import (
    coarsen_cavity,
    copy_tutorial,
    fiber_set,
    initial_state,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

CELLS = 30
PLACEMENT = "type box; count {n}; min (0.01 0.01 0.005); max (0.09 0.09 0.005); seed 5;"
ZIGZAG = "shape zigzag; direction (1 0 0); angle 60;"


@pytest.fixture(scope="module")
def solved_cavity(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """The cavity tutorial on 30x30 cells with, at time 0, the flow icoFoam reaches
    from rest at t = 2 s (a non-linear field: the lid vortex, Re 670)."""
    tmp = tmp_path_factory.mktemp("solved")
    case = copy_tutorial("cavity", tmp)
    coarsen_cavity(case, CELLS)
    set_control(case, application="icoFoam", endTime="2", deltaT="0.005",
                writeControl="runTime", writeInterval="2", writePrecision="17")
    run(["blockMesh"], case, foam_env)
    run(["icoFoam"], case, foam_env)
    for f in ("U", "p"):
        text = (case / "2" / f).read_text().replace('location    "2";', 'location    "0";')
        (case / "0" / f).write_text(text)
    shutil.rmtree(case / "2")
    return case


def _copy(src: Path, dst: Path, flow: str, n: int, placement: str = PLACEMENT,
          extra: str = "", body: str = ZIGZAG, **control: str) -> Path:
    shutil.copytree(src, dst)
    write_cloud_properties(
        dst, flow=flow, sets=fiber_set("fibers", body, placement.format(n=n)), extra=extra,
        time_step="type fixed; deltaT 2e-3;",
    )
    if control:
        set_control(dst, **control)
    return dst


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize("scheme", ["cellPoint", "cell"])
def test_fast_sampling_equals_openfoam_interpolation(
    scheme: str, solved_cavity: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """u and Omega at 1400 centres: the fast path of `scheme` against OpenFOAM's
    interpolation class of the same name (fastCellPoint false)."""
    schemes = f"interpolationSchemes {{ U {scheme}; }}"
    fast = _copy(solved_cavity, tmp_path / "fast", f"type interpolated; {schemes}", 200)
    slow = _copy(solved_cavity, tmp_path / "slow",
                 f"type interpolated; fastCellPoint false; {schemes}", 200)
    a = initial_state(fast, foam_env)["fibers"]
    b = initial_state(slow, foam_env)["fibers"]
    assert np.array_equal(a.centre, b.centre)
    # A non-trivial flow (lid at 0.1 m/s): u and Omega vary over the centres
    assert np.ptp(b.velocity[..., 0]) > 0.02 and np.ptp(b.omega[..., 2]) > 2
    assert _rel(a.velocity, b.velocity) < 1e-12, "u"
    assert _rel(a.omega, b.omega) < 1e-12, "Omega"


def test_cell_scheme_trajectories_equal_openfoam_cell(
    solved_cavity: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Trajectories with `cell` U and grad(U) (strain torque: E enters) in the solved
    flow, fast path against interpolationCell, 40 flow steps, to round-off."""
    schemes = "interpolationSchemes { U cell; }"
    control = dict(endTime="0.4", deltaT="0.01", writeControl="timeStep", writeInterval="40")
    fast = _copy(solved_cavity, tmp_path / "fast", f"type interpolated; {schemes}", 20,
                 **control)
    slow = _copy(solved_cavity, tmp_path / "slow",
                 f"type interpolated; fastCellPoint false; {schemes}", 20, **control)
    for c in (fast, slow):
        run(["fiberIcoFoam"], c, foam_env)
    a, b = read_state(fast, "0.4")["fibers"], read_state(slow, "0.4")["fibers"]
    assert np.array_equal(a.fiber_id, b.fiber_id)
    for q in ("centre", "axis", "velocity", "omega"):
        assert _rel(getattr(a, q), getattr(b, q)) < 1e-12, q
    start = initial_state(fast, foam_env)["fibers"]
    assert np.abs(a.centre - start.centre).max() > 1e-4


def test_memory_order_changes_no_result_and_no_file(
    solved_cavity: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The solved flow (icoFoam step each flow step), 300 fibres settling under
    gravity, some removed at the walls, 100 flow steps written every 50: sorted
    into mesh order (at steps 1, 21, 41, after the write at 50, 71, 91) or never;
    every written file identical."""
    control = dict(endTime="0.2", deltaT="0.002", writeControl="timeStep", writeInterval="50")
    flow = "type interpolated;"
    wide = PLACEMENT.replace("0.01 0.01", "0.005 0.005").replace("0.09 0.09", "0.095 0.095")
    cases = {}
    for name, sort in (("sorted", True), ("unsorted", False)):
        case = _copy(solved_cavity, tmp_path / name, flow, 300, wide, "g (0 -9.81 0);",
                     ZIGZAG + " forces (viscousDrag dynamicDrag strainTorque gravity);",
                     **control)
        env = dict(foam_env)
        env.pop("FOAMFIBER_NO_SORT", None)
        if not sort:
            env["FOAMFIBER_NO_SORT"] = "1"
        run(["fiberIcoFoam"], case, env)
        cases[name] = case
    # The placement order is not the mesh order (so that the sort moves fibres)
    start = initial_state(cases["unsorted"], foam_env)["fibers"]
    mid = start.centre[:, start.centre.shape[1] // 2, :2]
    key = np.floor(mid[:, 1] / (0.1 / CELLS)) * CELLS + np.floor(mid[:, 0] / (0.1 / CELLS))
    assert np.any(np.diff(key) < 0)
    end = read_state(cases["sorted"], "0.2")["fibers"]
    assert end.n_removed > 0 and len(end.fiber_id) > 30
    assert np.all(np.diff(end.fiber_id) > 0)
    for t in ("0.1", "0.2"):
        for sub in ("lagrangian/fiberCloud", "uniform"):
            da, db = cases["sorted"] / t / sub, cases["unsorted"] / t / sub
            names = sorted(str(p.relative_to(da)) for p in da.rglob("*") if p.is_file())
            assert names and names == sorted(
                str(p.relative_to(db)) for p in db.rglob("*") if p.is_file())
            for n in names:
                assert (da / n).read_bytes() == (db / n).read_bytes(), f"{t}/{sub}/{n}"


def test_extrapolated_second_order_in_solved_flow_with_sampler(
    solved_cavity: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """scheme extrapolated in the frozen solved cavity flow (cellPoint): the order in
    dt of the centres at t = 0.02 s from Richardson's estimate
    p = log2(|x_dt - x_dt/2| / |x_dt/2 - x_dt/4|), dt = T/8 .. T/64. With the
    cloud's sampler (the flow at the half-step centres): p >= 1.8 (measured 1.89,
    2.01); with the core's Taylor expansion (FOAMFIBER_NO_SAMPLER): first order in
    grad(u) (interpolated grad U is not the derivative of the interpolated u;
    measured 1.27, 1.17, 1.10): p < 1.5."""
    T, ns = 0.02, (8, 16, 32, 64)
    orders = {}
    for sampler in (True, False):
        x = {}
        for n in ns:
            case = tmp_path / f"n{n}-{sampler}"
            shutil.copytree(solved_cavity, case)
            set_control(case, endTime=f"{T}", deltaT=f"{T}", writeControl="timeStep",
                        writeInterval="1")
            write_cloud_properties(
                case, flow="type interpolated; frozen true;",
                sets=fiber_set(
                    "fibers", ZIGZAG + " scheme extrapolated;",
                    "type box; count 20; min (0.02 0.07 0.005); max (0.08 0.09 0.005);"
                    " seed 3;"),
                time_step=f"type fixed; deltaT {T / n:.17g};")
            env = dict(foam_env)
            env.pop("FOAMFIBER_NO_SAMPLER", None)
            if not sampler:
                env["FOAMFIBER_NO_SAMPLER"] = "1"
            run(["fiberIcoFoam"], case, env)
            x[n] = read_state(case, f"{T:g}")["fibers"].centre
        d = [np.abs(x[a] - x[2 * a]).max() for a in ns[:-1]]
        orders[sampler] = [float(np.log2(d[i] / d[i + 1])) for i in range(len(d) - 1)]
    start = initial_state(tmp_path / f"n8-{True}", foam_env)["fibers"].centre
    assert np.abs(x[ns[-1]] - start).max() > 2e-4     # moved (0.3 mm, 0.1 cell)
    assert min(orders[True]) >= 1.8, orders
    assert max(orders[False]) < 1.5, orders
