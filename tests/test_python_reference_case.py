"""The numpy reference on a case: the solver's initial state, restarts, output layout.

References, by test:
- fibre geometry of the start state (written by ``checkFiberCloud
  -writeInitialState``, the solver's own placement): exact chain geometry
  (end-to-end length ``N l`` for straight fibres, the zigzag angle between
  neighbouring axes, the centre of mass inside the placement box or at the
  placement point, the rows of a shape file as written);
- restart: the state fiberIcoFoam wrote at the restart time, bit for bit;
- output: in memory, nothing written but the initial state, at the solver's
  write times; the shear ``u = (y, 0, 0)`` moves a fibre by ``y dt``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff

pytestmark = pytest.mark.solver  # checkFiberCloud gives the start state

L = 1e-3  # segment length of the tutorial [m]
N = 7


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    c = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(
        c,
        {
            "controlDict.endTime": 0.02,
            "controlDict.deltaT": 1e-3,
            "controlDict.writeInterval": 0.01,
        },
    )
    return c


def test_fibres_from_dictionary_have_the_exact_geometry(case: Path) -> None:
    rc = ff.reference_case(case)
    props = ff.read_dictionary(case / "constant" / "fiberCloudProperties")
    assert [s.name for s in rc.sets] == list(props["fiberSets"])
    for s in rc.sets:
        f = s.fibers
        pl = props["fiberSets"][s.name]["placement"]
        assert f.n_fibers == pl["count"] and f.n_segments == N
        start = f.r - 0.5 * L * f.z
        end = f.r + 0.5 * L * f.z
        assert np.abs(start[:, 1:] - end[:, :-1]).max() < 1e-15  # joints closed
        com = f.r.mean(axis=1)  # uniform segments
        assert np.all(com >= np.array(pl["min"]) - 1e-15)
        assert np.all(com <= np.array(pl["max"]) + 1e-15)
        if s.name == "zigzag":
            cosines = np.einsum("fna,fna->fn", f.z[:, 1:], f.z[:, :-1])
            np.testing.assert_allclose(cosines, math.cos(math.radians(90)), atol=1e-15)
        else:
            e2e = np.linalg.norm(end[:, -1] - start[:, 0], axis=-1)
            np.testing.assert_allclose(e2e, N * L, rtol=1e-14)
        # initialVelocity fluid: v = u(r) = G r, w = Omega
        np.testing.assert_allclose(f.v, f.r @ rc.flow.G.T, rtol=0, atol=1e-18)
        np.testing.assert_allclose(f.w, np.broadcast_to(rc.flow.angular_velocity, f.w.shape))


def test_points_and_file_shapes(case: Path) -> None:
    rng = np.random.default_rng(0)
    # a shape file of 2 bent fibres: N lines "rx ry rz zx zy zz" each
    rows = []
    for c in ((0.03, 0.04, 0.05), (0.06, 0.05, 0.05)):
        z = rng.normal(size=(N, 3))
        z /= np.linalg.norm(z, axis=1, keepdims=True)
        q = np.zeros((N, 3))
        for i in range(N - 1):
            q[i + 1] = q[i] + 0.5 * L * z[i] + 0.5 * L * z[i + 1]
        r = q - q.mean(axis=0) + c
        rows += [" ".join(repr(float(x)) for x in (*r[i], *z[i])) for i in range(N)]
    (case / "constant" / "fibres.dat").write_text("\n".join(rows) + "\n")
    ff.set_parameters(
        case,
        {
            "fiberSets.horizontal.placement": "{ type points; points ((0.05 0.05 0.05) "
            "(0.04 0.06 0.05)); }",
            "fiberSets.vertical.shape": "file",
            "fiberSets.vertical.file": '"<constant>/fibres.dat"',
        },
        validate=False,
    )
    # file shape takes no placement/direction: drop them with a full set dict
    ff.set_parameters(case, {"fiberSets.vertical": '{ shape file; file "<constant>/fibres.dat"; }'})
    rc = ff.reference_case(case)
    sets = {s.name: s for s in rc.sets}
    h = sets["horizontal"].fibers
    np.testing.assert_allclose(
        h.r.mean(axis=1), [[0.05, 0.05, 0.05], [0.04, 0.06, 0.05]], rtol=1e-15
    )
    v = sets["vertical"].fibers
    want = np.array([[float(x) for x in ln.split()] for ln in rows]).reshape(2, N, 6)
    np.testing.assert_array_equal(v.r, want[..., :3])
    np.testing.assert_allclose(v.z, want[..., 3:], rtol=1e-15)


def test_run_reference_output(case: Path) -> None:
    res = ff.run_reference(case)
    assert res.time_names == ("0.01", "0.02")  # the solver's write times, not the start
    assert res.case == case and ff.written_times(case) == []  # nothing written in the case
    assert not (case / "reference").exists()
    for s in res:
        assert s.centre.shape == (2, s.n_fibers, N, 3)
        assert s.fiber_id.tolist() == list(range(s.n_fibers))
        # Re = |v_rel| d / nu >= 0: exactly 0 is legitimate where the relative velocity is 0 to
        # round-off (the middle segment of a fibre centred on the shear's zero line)
        assert np.all(np.isfinite(s.reynolds)) and np.all(s.reynolds >= 0)
        assert s.reynolds.max() > 0
    # the fibres moved with the shear u = (y, 0, 0): dx ~ y dt
    h = res["horizontal"]
    dx = h.centre[-1, :, :, 0] - h.centre[0, :, :, 0]
    np.testing.assert_allclose(dx, h.centre[0, :, :, 1] * 0.01, rtol=1e-3)
    # a second run: the same trajectory
    res2 = ff.run_reference(case)
    np.testing.assert_array_equal(res2["zigzag"].centre, res["zigzag"].centre)


def test_reference_needs_a_linear_flow(case: Path) -> None:
    ff.set_parameters(case, {"flow": "{ type interpolated; }"}, validate=False)
    with pytest.raises(ValueError, match="needs an imposed linear flow"):
        ff.run_reference(case)


def test_reference_refuses_fibres_outside(case: Path) -> None:
    ff.set_parameters(
        case, {"fiberSets.horizontal.placement.min": "(0.2 0.015 0.05)"}, validate=False
    )
    with pytest.raises(ff.InvalidParameterError, match="outside the mesh"):
        ff.run_reference(case)


def test_reference_restarts_from_a_written_time(case: Path, foam_env: dict[str, str]) -> None:
    fc = ff.FiberCase(case)  # the object API: the same functions
    fc["controlDict.endTime"] = 0.01
    assert [r.app for r in fc.run(env=foam_env, progress=False)] == ["blockMesh", "fiberIcoFoam"]
    assert fc.results().time_names == ("0.01",)
    written = ff.read_state(case, "0.01")
    ff.set_parameters(case, {"controlDict.startFrom": "latestTime", "controlDict.endTime": 0.02})
    rc = ff.reference_case(case)
    assert rc.restart and rc.start_name == "0.01" and rc.start_index == 10
    for s in rc.sets:
        w = written[s.name]
        np.testing.assert_array_equal(s.fiber_id, w.fiber_id)
        np.testing.assert_array_equal(s.fibers.r, w.centre)
        np.testing.assert_array_equal(s.fibers.z, w.axis)
        np.testing.assert_array_equal(s.fibers.v, w.velocity)
    res = fc.reference()
    assert res.time_names == ("0.02",)
