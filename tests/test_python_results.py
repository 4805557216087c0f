"""Fibre results as arrays and their derived quantities.

References, by test:
- geometry at t = 0 (the initial state of ``checkFiberCloud -writeInitialState``,
  straight fibres of the imposedShear tutorial): end-to-end length ``N l``
  exactly, orientation 0 (horizontal) and pi/2 (vertical), joints closed;
- energies at t = 0 with ``initialVelocity fluid`` in the shear u = (G y, 0, 0):
  analytic ``sum m |G y|^2 / 2`` and ``sum I_perp (G/2)^2 / 2`` with the
  cylinder inertia ``I_perp = m (l^2 + 3 R^2)/12`` of docs/model.md section 5;
- potential energy: ``-(m - rho_f V) g . r`` by hand;
- removed fibres: a hand-made series with a fibre missing at one time;
- the lagrangian forms (binary, ``writeCompression on``, uniform ``N{v}``):
  fields written by hand, and one solver run written four ways, which must
  read the same, the ascii file as foamlib's parser reads it.
"""

from __future__ import annotations

import gzip
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff
from foamfiber._results import assemble_series

N, L, D, RHO = 7, 1e-3, 50e-6, 1380.0


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    case = ff.new_case("imposedShear", tmp_path_factory.mktemp("res") / "shear")
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.05,
            "controlDict.writeInterval": 0.025,
            "flow.G": "(0 10 0 0 0 0 0 0 0)",
        },
    )
    ff.run_case(case, env=foam_env, progress=False)
    ff.initial_state(case, env=foam_env)
    return case


@pytest.fixture(scope="module")
def results(case: Path) -> ff.Results:
    return ff.read_results(case)


@pytest.fixture(scope="module")
def start(case: Path) -> ff.Results:
    """The initial state (checkFiberCloud -writeInitialState), as a series of one time."""
    return ff.read_results(case, initial=True, times=[])


@pytest.mark.solver
def test_shapes_and_times(results: ff.Results, start: ff.Results) -> None:
    # nothing written at the start time (OpenFOAM's convention): the initial state apart
    np.testing.assert_array_equal(results.times, [0.025, 0.05])
    np.testing.assert_array_equal(start.times, [0.0])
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
        np.testing.assert_array_equal(s.n_removed, [0, 0])
        np.testing.assert_array_equal(s.fiber_id, start[s.name].fiber_id)
    with pytest.raises(KeyError, match="no fibre set 'nope'"):
        results["nope"]


@pytest.mark.solver
def test_geometry_at_start(start: ff.Results) -> None:
    h, v = start["horizontal"], start["vertical"]
    np.testing.assert_allclose(h.end_to_end()[0], N * L, rtol=1e-14)
    np.testing.assert_allclose(v.end_to_end()[0], N * L, rtol=1e-14)
    assert h.contour_length == pytest.approx(N * L)
    np.testing.assert_allclose(h.orientation_angle()[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(v.orientation_angle()[0], math.pi / 2, rtol=1e-15)
    np.testing.assert_allclose(h.mean_axis()[0], np.tile([1.0, 0, 0], (h.n_fibers, 1)), atol=1e-15)
    for s in start:
        assert np.nanmax(s.joint_gaps()) < 1e-12 * L


@pytest.mark.solver
def test_energies_at_start_are_analytic(start: ff.Results, results: ff.Results) -> None:
    g12 = 10.0  # u = (10 y, 0, 0), Omega = (0, 0, -5)
    m = RHO * math.pi * D * D * L / 4
    i_perp = m * (L * L + 3 * (D / 2) ** 2) / 12
    for s in (start["horizontal"], start["vertical"]):
        y = s.centre[0, :, :, 1]
        want_t = 0.5 * m * ((g12 * y) ** 2).sum(axis=1)
        np.testing.assert_allclose(s.translational_energy()[0], want_t, rtol=1e-13)
        # axes in the xy plane, Omega along z: w . I w = I_perp Omega^2
        want_r = np.full(s.n_fibers, 0.5 * N * i_perp * (g12 / 2) ** 2)
        np.testing.assert_allclose(s.rotational_energy()[0], want_r, rtol=1e-13)
        np.testing.assert_allclose(s.kinetic_energy()[0], want_t + want_r, rtol=1e-13)
        np.testing.assert_array_equal(s.potential_energy(), 0.0)  # no gravity selected
        np.testing.assert_array_equal(s.reynolds[0], 0.0)
        re = results[s.name].reynolds  # >= 0; exactly 0 where v_rel is 0 to round-off
        assert np.all(np.isfinite(re)) and np.all(re >= 0) and re.max() > 0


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


def _header(cls: str, fmt: str) -> bytes:
    return (
        "FoamFile\n{\n    version     2.0;\n"
        f"    format      {fmt};\n    class       {cls};\n"
        '    arch        "LSB;label=32;scalar=64";\n    object      x;\n}\n'
        "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
    ).encode()


def test_read_field_binary_compressed_and_uniform(tmp_path: Path) -> None:
    """Fields written by hand in each form OpenFOAM uses (the reference: the numbers written)."""
    vec = np.array([[1.0, -2.5, 3e-300], [np.pi, 0.0, -1e10]])
    (tmp_path / "vb").write_bytes(
        _header("vectorField", "binary") + b"2\n(" + vec.tobytes() + b")\n"
    )
    np.testing.assert_array_equal(ff.read_field(tmp_path / "vb"), vec)
    lab = np.array([7, -1, 2**31 - 1], dtype=np.int32)
    (tmp_path / "lb").write_bytes(
        _header("labelField", "binary") + b"3\n(" + lab.tobytes() + b")\n"
    )
    got = ff.read_field(tmp_path / "lb")
    assert got.dtype == np.int64
    np.testing.assert_array_equal(got, lab)
    text = _header("scalarField", "ascii") + b"3\n(\n0.5\n1e-3\n-2\n)\n"
    (tmp_path / "s.gz").write_bytes(gzip.compress(text))
    np.testing.assert_array_equal(ff.read_field(tmp_path / "s.gz"), [0.5, 1e-3, -2.0])
    (tmp_path / "vb.gz").write_bytes(gzip.compress((tmp_path / "vb").read_bytes()))
    np.testing.assert_array_equal(ff.read_field(tmp_path / "vb.gz"), vec)
    (tmp_path / "u").write_bytes(_header("vectorField", "ascii") + b"4{(1 2 3)}\n")
    np.testing.assert_array_equal(ff.read_field(tmp_path / "u"), np.tile([1.0, 2, 3], (4, 1)))
    (tmp_path / "short").write_bytes(_header("vectorField", "binary") + b"3\n(" + vec.tobytes())
    with pytest.raises(ValueError, match="short: binary list of 3 entries truncated"):
        ff.read_field(tmp_path / "short")


@pytest.fixture(scope="module")
def formats(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> dict[str, Path]:
    """One short solver run per writeFormat x writeCompression.

    OpenFOAM disables compression for binary output (TimeIO.C: "Disabled
    binary format compression"), so binary_on writes plain binary files.
    """
    base = tmp_path_factory.mktemp("formats")
    out = {}
    for fmt in ("ascii", "binary"):
        for comp in ("off", "on"):
            case = ff.new_case("imposedShear", base / f"{fmt}_{comp}")
            ff.set_parameters(
                case,
                {
                    "controlDict.endTime": 0.02,
                    "controlDict.writeInterval": 0.01,
                    "controlDict.writeFormat": fmt,
                    "controlDict.writeCompression": comp,
                },
            )
            ff.run_case(case, env=foam_env, progress=False)
            out[f"{fmt}_{comp}"] = case
    return out


@pytest.mark.solver
def test_binary_and_compressed_output_read(formats: dict[str, Path]) -> None:
    """The same run written four ways reads the same; the ascii file as foamlib parses it."""
    from foamlib import FoamFile

    ascii_case = formats["ascii_off"]
    ref = ff.read_results(ascii_case)
    t = ref.time_names[-1]
    lag = Path(t) / "lagrangian" / "fiberCloud"
    # an independent parser of the same file
    want = np.asarray(FoamFile(ascii_case / lag / "centre")[None])
    got = np.concatenate([s.centre[-1].reshape(-1, 3) for s in ref])
    np.testing.assert_array_equal(got, want)
    for key, case in formats.items():
        fmt = key.split("_")[0]
        gz = key == "ascii_on"
        centre = case / lag / ("centre.gz" if gz else "centre")
        assert centre.is_file(), centre
        raw = gzip.decompress(centre.read_bytes()) if gz else centre.read_bytes()
        assert f"format      {fmt};".encode() in raw[:1000]
        assert ff.written_times(case) == list(ref.time_names)
        res = ff.read_results(case)
        for s in ref:
            for attr in ("centre", "axis", "velocity", "omega", "joint_force", "reynolds"):
                np.testing.assert_array_equal(getattr(res[s.name], attr), getattr(s, attr))
            np.testing.assert_array_equal(res[s.name].fiber_id, s.fiber_id)
            np.testing.assert_array_equal(res[s.name].n_escaped, np.zeros(res.times.size))
    # a time folder moved elsewhere is read with root
    moved = ascii_case / "elsewhere"
    shutil.copytree(ascii_case / t, moved / t)
    again = ff.read_state(ascii_case, t, root=moved)
    np.testing.assert_array_equal(again["zigzag"].centre, ref["zigzag"].centre[-1])


@pytest.mark.solver
def test_read_results_of_a_solver_run(tmp_path: Path, formats: dict[str, Path]) -> None:
    case = formats["ascii_off"]
    res = ff.read_results(case)
    # results begin at the first written time (the solver writes nothing at the start)
    assert res.time_names == ("0.01", "0.02")
    assert ff.written_times(case) == ["0.01", "0.02"]
    h = res["horizontal"]
    assert h.centre.shape == (2, 17, N, 3) and not np.isnan(h.centre).any()
    np.testing.assert_allclose(h.end_to_end(), N * L, rtol=1e-3)
    only = ff.read_results(case, times=["0.02"])
    np.testing.assert_array_equal(only["zigzag"].centre[0], res["zigzag"].centre[-1])
    with pytest.raises(FileNotFoundError, match="no fibre state written"):
        ff.read_results(ff.new_case("imposedShear", tmp_path / "fresh"))
    # a time folder with lagrangian fields but no state dictionary is an incomplete write
    partial = tmp_path / "partial"
    shutil.copytree(case / "0.02", partial / "0.02")
    (partial / "0.02" / "uniform" / "fiberCloudState").unlink()
    assert ff.written_times(partial) == []
    with pytest.raises(FileNotFoundError, match="no complete fibre state written at time 0.02"):
        ff.read_state(partial, "0.02")
    # fields and state dictionary of different writes do not go together
    mixed = tmp_path / "mixed"
    shutil.copytree(case / "0.02", mixed / "0.02")
    state = mixed / "0.02" / "uniform" / "fiberCloudState"
    state.write_text(re.sub(r"nValues\s+\d+;", "nValues 7;", state.read_text()))
    with pytest.raises(ValueError, match="350 segments in the fields, .* says nValues 7"):
        ff.read_state(mixed, "0.02")
