"""Per-patch interaction models (issue 20; docs/model.md section 11).

* Two outlets and walls: a planar extensional flow u = (a (x - 0.05), -a (y - 0.05), w)
  carries the fibres of one set out through x = 0.1 (``outletA``, escape), those of
  another out through x = 0 (``outletB``, remove) and lifts a third set, placed on the
  line x = 0.05 where u_x = 0, onto the lid z = 0.1 (``top``, stick). What the fibres did
  is read from their own positions (the last written centres of every fibre that left,
  the status and height of the stuck ones), and the counts per patch in the state
  dictionary, the log and postProcessing/ must say the same, sum to the set totals, and be
  the same at np 2.
* Rebound with e < 1 and mu > 0: a straight fibre without drag (no force at all: it
  moves at its initial velocity) meets the wall y = 0 at v = (0.2, -0.5, 0). After the
  rebound its normal speed is e 0.5 and its tangential speed 0.2 - mu (1 + e) 0.5, or 0
  when friction would reverse it (the model's formula, docs/model.md 11.1, evaluated here
  by hand); it then moves on at that velocity, so its end position is known exactly.
* The old ``wallInteraction`` cases are unchanged: every other test (and the tutorials'
  byte comparison, benchmarks/output_identity.py) covers them.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state, written_times

from cloudcase import copy_tutorial, fiber_set, run, set_control, write_cloud_properties

pytestmark = pytest.mark.solver

BOX = """FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}
scale 0.1;
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) (10 10 10) simpleGrading (1 1 1) );
boundary
(
{patches}
);
"""

TWO_OUTLETS = """
    outletA { type patch; faces ((2 6 5 1)); }
    outletB { type patch; faces ((0 4 7 3)); }
    top     { type wall;  faces ((4 5 6 7)); }
    walls   { type wall;  faces ((3 7 6 2) (1 5 4 0) (0 3 2 1)); }
"""

A_RATE = 4.0    # extension rate a [1/s]
W_LIFT = 0.1    # uniform z velocity [m/s]


def _box_case(root: Path, env: dict[str, str], patches: str, end: str, dt: str,
              write: str) -> Path:
    """The imposedShear case on a 10x10x10 box with the given patches."""
    case = copy_tutorial("imposedShear", root)
    (case / "system" / "blockMeshDict").write_text(BOX.format(patches=patches))
    names = re.findall(r"^\s*(\w+)\s*\{", patches, re.MULTILINE)
    for field in ("U", "p"):
        p = case / "0" / field
        kind = "fixedValue; value uniform (0 0 0)" if field == "U" else "zeroGradient"
        text = re.sub(r"boundaryField\s*\{.*\}", "boundaryField\n{\n"
                      + "".join(f"    {n} {{ type {kind}; }}\n" for n in names) + "}\n",
                      p.read_text(), flags=re.DOTALL)
        p.write_text(text)
    set_control(case, endTime=end, deltaT=dt, writeControl="timeStep",
                writeInterval=write, writeFormat="ascii", writePrecision="17")
    run(["blockMesh"], case, env)
    return case


def _state_dict(case: Path, time: str) -> dict[str, object]:
    import foamlib

    d = foamlib.FoamFile(case / time / "uniform" / "fiberCloudState").as_dict()
    return {str(k): v for k, v in d.items()}


TWO_OUTLET_SETS = (
    fiber_set("toA", "shape straight; direction (1 0 0);",
              "type box; count 4; min (0.075 0.03 0.02); max (0.085 0.07 0.03); seed 1;")
    + fiber_set("toB", "shape straight; direction (1 0 0);",
                "type box; count 5; min (0.015 0.03 0.02); max (0.025 0.07 0.03); seed 2;")
    + fiber_set("lifted", "shape straight; direction (0 1 0);",
                "type box; count 3; min (0.05 0.03 0.08); max (0.05 0.07 0.085); seed 3;")
)
TWO_OUTLET_RULES = """
wallInteraction rebound;
patchInteraction
{
    outletA { type escape; }
    "outlet[B]" { type remove; }
    top { type stick; }
}
"""


@pytest.fixture(scope="module")
def two_outlets(tmp_path_factory: pytest.TempPathFactory,
                foam_env: dict[str, str]) -> tuple[Path, str]:
    root = tmp_path_factory.mktemp("two_outlets")
    case = _box_case(root, foam_env, TWO_OUTLETS, end="0.4", dt="0.005", write="4")
    a, w = A_RATE, W_LIFT
    write_cloud_properties(
        case,
        flow=f"type linear; U0 ({-0.05 * a} {0.05 * a} {w}); G ({a} 0 0 0 {-a} 0 0 0 0);",
        sets=TWO_OUTLET_SETS, extra=TWO_OUTLET_RULES,
    )
    return case, run(["fiberIcoFoam"], case, foam_env).stdout


def _last_seen(case: Path, set_name: str) -> dict[int, np.ndarray]:
    """fibre id -> its centres (N, 3) at the last written time it was in the domain."""
    seen: dict[int, np.ndarray] = {}
    for t in written_times(case):
        s = read_state(case, t)[set_name]
        for k, fid in enumerate(s.fiber_id):
            seen[int(fid)] = s.centre[k]
    return seen


def test_two_outlets_counts_are_what_the_fibres_did(two_outlets: tuple[Path, str]) -> None:
    case, log = two_outlets
    end = written_times(case)[-1]
    final = read_state(case, end)

    # what the fibres did, from their positions: every toA fibre last seen on the outletA
    # side (x > 0.05) and gone, every toB fibre on the outletB side and gone, every lifted
    # fibre stuck (status 1) with a centre within a segment length of the lid
    a_seen, b_seen = _last_seen(case, "toA"), _last_seen(case, "toB")
    assert len(a_seen) == 4 and all(c[:, 0].mean() > 0.05 for c in a_seen.values())
    assert len(b_seen) == 5 and all(c[:, 0].mean() < 0.05 for c in b_seen.values())
    assert final["toA"].n_fibers == 0 and final["toB"].n_fibers == 0
    lifted = final["lifted"]
    assert lifted.n_fibers == 3 and np.all(lifted.status == 1), lifted.status
    assert np.all(lifted.centre[:, :, 2].max(axis=1) > 0.1 - 1e-3)

    # the counts per patch in the state, and their sums = the set totals
    state = _state_dict(case, end)
    want = {
        "toA": {"outletA": {"escaped": 4}},
        "toB": {"outletB": {"removed": 5}},
        "lifted": {"top": {"stuck": 3}},
    }
    for name, patches in want.items():
        sd = state[name]
        assert isinstance(sd, dict)
        got = sd["patches"]
        assert set(got) == {"outletA", "outletB", "top", "walls"}, got
        for patch, counts in got.items():
            for kind in ("escaped", "removed", "stuck", "rebound"):
                assert counts[kind] == patches.get(patch, {}).get(kind, 0), (name, patch, kind)
        assert sum(c["escaped"] for c in got.values()) == sd["nEscaped"]
        assert sum(c["removed"] for c in got.values()) == sd["nRemoved"]
    assert final["toA"].n_escaped == 4 and final["toB"].n_removed == 5
    assert final["lifted"].n_escaped == final["lifted"].n_removed == 0

    # the log's last lines per set, and the time series' last rows
    assert log.count("patches of set toA: outletA escaped 4\n") >= 1
    assert log.rstrip().count("patches of set toB: outletB removed 5") >= 1
    assert "patches of set lifted: top stuck 3" in log
    assert "outletB remove;" in log and "walls rebound (e 1, mu 0);" in log
    rows = [ln.split("\t") for ln in
            (case / "postProcessing" / "fiberCloud" / "patchInteraction" / "0" /
             "patchInteraction.dat").read_text().splitlines() if not ln.startswith("#")]
    last = {(r[1], r[2]): [int(x) for x in r[3:]] for r in rows if r[0] == end}
    assert last[("toA", "outletA")] == [4, 0, 0, 0]
    assert last[("toB", "outletB")] == [0, 5, 0, 0]
    assert last[("lifted", "top")] == [0, 0, 3, 0]
    assert len(last) == 3 * 4


def test_two_outlets_parallel_counts_equal_serial(
    two_outlets: tuple[Path, str], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    serial, _ = two_outlets
    case = shutil.copytree(serial, tmp_path / "par",
                           ignore=shutil.ignore_patterns("0.*", "[1-9]*", "postProcessing",
                                                         "VTK", "log.*"))
    (case / "system" / "decomposeParDict").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\n"
        "numberOfSubdomains 2; method simple;\n"
        "simpleCoeffs { n (2 1 1); delta 0.001; }\n"
    )
    run(["decomposePar"], case, foam_env)
    proc = run(["mpirun", "--oversubscribe", "-np", "2", "fiberIcoFoam", "-parallel"],
               case, foam_env)
    assert "patches of set toB: outletB removed 5" in proc.stdout
    end = written_times(serial)[-1]
    s_state = _state_dict(serial, end)
    p_state = _state_dict(case / "processor0", end)
    for name in ("toA", "toB", "lifted"):
        s_sd, p_sd = s_state[name], p_state[name]
        assert isinstance(s_sd, dict) and isinstance(p_sd, dict)
        assert p_sd["patches"] == s_sd["patches"], name
    a = (serial / "postProcessing" / "fiberCloud" / "patchInteraction" / "0" /
         "patchInteraction.dat").read_text()
    b = (case / "postProcessing" / "fiberCloud" / "patchInteraction" / "0" /
         "patchInteraction.dat").read_text()
    assert a == b


def test_restart_continues_the_counts(
    two_outlets: tuple[Path, str], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    serial, _ = two_outlets
    times = written_times(serial)
    mid = times[len(times) // 2]
    case = shutil.copytree(serial, tmp_path / "restart")
    for t in times:
        if float(t) > float(mid):
            shutil.rmtree(case / t)
    set_control(case, startFrom="latestTime")
    run(["fiberIcoFoam"], case, foam_env)
    end = times[-1]
    assert _state_dict(case, end)["toB"] == _state_dict(serial, end)["toB"]
    assert (case / end / "uniform" / "fiberCloudState").read_bytes() == (
        serial / end / "uniform" / "fiberCloudState").read_bytes()


@pytest.mark.parametrize(("e", "mu"), [(0.5, 0.2), (0.3, 1.0), (1.0, 0.0)],
                         ids=["e0.5-mu0.2", "friction-stops", "elastic"])
def test_rebound_restitution_and_friction(
    e: float, mu: float, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _box_case(tmp_path, foam_env, "    walls { type wall; faces ((3 7 6 2) (0 4 7 3) "
                     "(2 6 5 1) (1 5 4 0) (0 3 2 1) (4 5 6 7)); }", end="0.05", dt="1e-3",
                     write="1")
    v0 = np.array([0.2, -0.5, 0.0])
    write_cloud_properties(
        case, flow=f"type linear; U0 ({v0[0]} {v0[1]} 0); G (0 0 0 0 0 0 0 0 0);",
        sets=fiber_set("one", "segments 3; forces (); initialVelocity fluid; "
                       "shape straight; direction (1 0 0);",
                       "type box; count 1; min (0.05 0.0123 0.05); max (0.05 0.0123 0.05);"
                       " seed 1;"),
        extra=f"patchInteraction {{ walls {{ type rebound; e {e}; mu {mu}; }} }}",
    )
    run(["fiberIcoFoam"], case, foam_env)
    times = written_times(case)
    v = np.array([read_state(case, t)["one"].velocity[0] for t in times])
    y = np.array([read_state(case, t)["one"].centre[0, :, 1].mean() for t in times])
    # before the wall: the initial velocity; the step that would cross y = 0 (from y =
    # 0.0003 at t = 0.024 to -0.0002) keeps the fibre where it was and changes v
    k = int(np.argmax(v[:, 0, 1] > 0))
    assert times[k] == "0.025", times[k]
    # (no force: v stays v0, to the round-off of s = M^-1 (m/dt v), 1e-16)
    np.testing.assert_allclose(v[:k], np.broadcast_to(v0, v[:k].shape), rtol=0, atol=1e-15)
    vn = 0.5
    want = np.array([max(0.2 - mu * (1 + e) * vn, 0.0), e * vn, 0.0])
    np.testing.assert_allclose(v[k:], np.broadcast_to(want, v[k:].shape), rtol=0, atol=1e-15)
    assert abs(y[k] - (0.0123 - 24 * 1e-3 * 0.5)) < 1e-15
    # then it moves on at that velocity
    np.testing.assert_allclose(y[-1], y[k] + (0.05 - 0.025) * want[1], rtol=1e-12)
    state = _state_dict(case, times[-1])["one"]
    assert isinstance(state, dict)
    assert state["patches"]["walls"]["rebound"] == 1


def test_info_and_state_reader_give_the_counts_per_patch(two_outlets: tuple[Path, str]) -> None:
    import foamfiber as ff

    case, _ = two_outlets
    end = written_times(case)[-1]
    state = read_state(case, end)
    assert state["toA"].patch_counts is not None
    assert state["toA"].patch_counts["outletA"] == {
        "escaped": 4, "removed": 0, "stuck": 0, "rebound": 0}
    text = ff.case_info(case).format()
    assert "at the patches: outletA escaped 4" in text
    assert "at the patches: outletB removed 5" in text
    assert "at the patches: top stuck 3" in text


def test_reference_refuses_patch_interaction(two_outlets: tuple[Path, str]) -> None:
    import foamfiber as ff

    case, _ = two_outlets
    with pytest.raises(ValueError, match="patchInteraction: the reference models the walls"):
        ff.run_reference(case)
