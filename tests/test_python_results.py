"""Fibre results as arrays and their derived quantities.

References, by test:
- geometry at t = 0 (straight fibres of the imposedShear tutorial): end-to-end
  length ``N l`` exactly, orientation 0 (horizontal) and pi/2 (vertical), joints
  closed;
- energies at t = 0 with ``initialVelocity fluid`` in the shear u = (G y, 0, 0):
  analytic ``sum m |G y|^2 / 2`` and ``sum I_perp (G/2)^2 / 2`` with the
  cylinder inertia ``I_perp = m (l^2 + 3 R^2)/12`` of docs/model.md section 5;
- potential energy: ``-(m - rho_f V) g . r`` by hand;
- removed fibres: a hand-made series with a fibre missing at one time.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff
from foamfiber._results import assemble_series

N, L, D, RHO = 7, 1e-3, 50e-6, 1380.0


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> ff.Results:
    case = ff.new_case("imposedShear", tmp_path_factory.mktemp("res") / "shear")
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.05,
            "controlDict.writeInterval": 0.025,
            "flow.G": "(0 10 0 0 0 0 0 0 0)",
        },
    )
    ff.run_reference(case)
    return ff.read_results(case / "reference")


def test_shapes_and_times(results: ff.Results) -> None:
    np.testing.assert_array_equal(results.times, [0.0, 0.025, 0.05])
    assert [s.name for s in results] == ["horizontal", "vertical", "zigzag"]
    for s in results:
        t, f = s.n_times, s.n_fibers
        assert s.centre.shape == s.axis.shape == s.velocity.shape == (t, f, N, 3)
        assert s.omega.shape == s.joint_force.shape == (t, f, N, 3)
        assert s.reynolds.shape == (t, f, N) and s.present.shape == (t, f)
        assert s.joints().shape == (t, f, N + 1, 3)
        assert s.joint_gaps().shape == (t, f, N - 1)
        for q in (
            s.end_to_end(),
            s.orientation_angle(),
            s.kinetic_energy(),
            s.potential_energy(),
            s.rotational_energy(),
        ):
            assert q.shape == (t, f)
        assert s.mean_axis().shape == (t, f, 3)
        np.testing.assert_array_equal(s.d, np.full(N, D))
        np.testing.assert_array_equal(s.rho, np.full(N, RHO))
        st = s.state(1)
        assert st.centre.shape == (f, N, 3)
    with pytest.raises(KeyError, match="no fibre set 'nope'"):
        results["nope"]


def test_geometry_at_start(results: ff.Results) -> None:
    h, v = results["horizontal"], results["vertical"]
    np.testing.assert_allclose(h.end_to_end()[0], N * L, rtol=1e-14)
    np.testing.assert_allclose(v.end_to_end()[0], N * L, rtol=1e-14)
    assert h.contour_length == pytest.approx(N * L)
    np.testing.assert_allclose(h.orientation_angle()[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(v.orientation_angle()[0], math.pi / 2, rtol=1e-15)
    np.testing.assert_allclose(h.mean_axis()[0], np.tile([1.0, 0, 0], (h.n_fibers, 1)), atol=1e-15)
    for s in results:
        assert np.nanmax(s.joint_gaps()) < 1e-12 * L


def test_energies_at_start_are_analytic(results: ff.Results) -> None:
    g12 = 10.0  # u = (10 y, 0, 0), Omega = (0, 0, -5)
    m = RHO * math.pi * D * D * L / 4
    i_perp = m * (L * L + 3 * (D / 2) ** 2) / 12
    for s in (results["horizontal"], results["vertical"]):
        y = s.centre[0, :, :, 1]
        want_t = 0.5 * m * ((g12 * y) ** 2).sum(axis=1)
        np.testing.assert_allclose(s.translational_energy()[0], want_t, rtol=1e-13)
        # axes in the xy plane, Omega along z: w . I w = I_perp Omega^2
        want_r = np.full(s.n_fibers, 0.5 * N * i_perp * (g12 / 2) ** 2)
        np.testing.assert_allclose(s.rotational_energy()[0], want_r, rtol=1e-13)
        np.testing.assert_allclose(s.kinetic_energy()[0], want_t + want_r, rtol=1e-13)
        np.testing.assert_array_equal(s.potential_energy(), 0.0)  # no gravity selected
        np.testing.assert_array_equal(s.reynolds[0], 0.0)
        assert np.all(s.reynolds[1:] > 0)


def _state(ids: list[int], x: float) -> ff.FiberSetState:
    f = len(ids)
    centre = np.zeros((f, 2, 3))
    centre[:, 0, 0] = x
    centre[:, 1, 0] = x + L
    centre[:, :, 1] = np.array(ids, float)[:, None]
    axis = np.zeros((f, 2, 3))
    axis[..., 0] = 1.0
    zero = np.zeros((f, 2, 3))
    return ff.FiberSetState(
        name="s",
        fiber_id=np.array(ids),
        status=np.zeros(f, np.int64),
        centre=centre,
        axis=axis,
        velocity=zero,
        omega=zero,
        joint_force=zero,
        reynolds=np.zeros((f, 2)),
        d=np.full(2, D),
        length=np.full(2, L),
    )


def test_removed_fibres_are_nan_padded_by_id() -> None:
    g = np.array([0.0, -9.81, 0.0])
    s = assemble_series(
        "s",
        ["0", "1", "2"],
        [_state([0, 1, 2], 0.0), _state([0, 2], 1.0), _state([2], 2.0)],
        rho=np.full(2, RHO),
        rho_fluid=1.2,
        gravity=g,
    )
    np.testing.assert_array_equal(s.fiber_id, [0, 1, 2])
    np.testing.assert_array_equal(
        s.present, [[True, True, True], [True, False, True], [False, False, True]]
    )
    np.testing.assert_array_equal(s.status[1], [0, -1, 0])
    assert np.isnan(s.centre[1, 1]).all() and np.isfinite(s.centre[1, 0]).all()
    # fibre 2 is the same fibre at every time (y = its id)
    np.testing.assert_array_equal(s.centre[:, 2, 0, 1], 2.0)
    e2e = s.end_to_end()
    np.testing.assert_allclose(e2e[s.present], 2 * L)
    assert np.isnan(e2e[~s.present]).all()
    # potential energy -(m - rho_f V) g . r, by hand for fibre 2 at t = 0 (y = 2)
    vol = math.pi * D * D * L / 4
    want = -2 * (RHO * vol - 1.2 * vol) * (-9.81 * 2.0)
    assert s.potential_energy()[0, 2] == pytest.approx(want, rel=1e-14)


@pytest.mark.solver
def test_read_results_of_a_solver_run(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(case, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01})
    ff.run_case(case, env=foam_env, progress=False)
    res = ff.read_results(case)
    assert res.time_names == ("0", "0.01", "0.02")
    assert ff.written_times(case) == ["0", "0.01", "0.02"]
    h = res["horizontal"]
    assert h.centre.shape == (3, 17, N, 3) and not np.isnan(h.centre).any()
    np.testing.assert_allclose(h.end_to_end()[0], N * L, rtol=1e-14)
    only = ff.read_results(case, times=["0.02"])
    np.testing.assert_array_equal(only["zigzag"].centre[0], res["zigzag"].centre[-1])
    with pytest.raises(FileNotFoundError, match="no fibre state written"):
        ff.read_results(ff.new_case("imposedShear", tmp_path / "fresh"))
