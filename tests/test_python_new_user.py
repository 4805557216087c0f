"""Rough edges a new user meets (issue 24, "Also fix" 3 and 6).

References, by test:
- ``Results``: the set names of the tutorial's ``fiberSets`` (``keys``,
  ``len``, ``in``), and a repr that holds no array (its length is bounded);
- ``read_results(initial=True)`` on a case where nothing wrote the initial
  state: time 0 in front, and the straight fibres of imposedShear at t = 0
  with the end-to-end length ``N l`` (7 x 1 mm) exactly;
- the orientation tensor: hand-made fibres along x, and a set along x and y
  in equal numbers (``A_xx = A_yy = 1/2``), absent fibres ignored;
- ``foamfiber info`` of an injected set: the analytic count
  ``floor(rate (t - start))`` of fibres injected by the last write
  (ductContraction, 4000 /s from 0.05 s, to 0.06 s: 40), and the rate and
  start when nothing is written yet;
- ``foamfiber plot`` of a case with a written time without fibres (before the
  injection starts): no RuntimeWarning;
- the VTK reader: a real ``foamfiber run --np 2`` writes a ``.pvtp`` per time
  with a piece per processor; read back (``read_vtk_series`` of the case, of
  the series, of one ``.pvtp``), each fibre's ``centre`` point data equal to
  the reconstructed lagrangian ``centre`` (both doubles, written with all
  digits), the points the segment ends ``centre -/+ l axis / 2`` to round-off.
"""

from __future__ import annotations

import math
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import foamfiber as ff
from foamfiber._cli import main
from foamfiber._results import assemble_series

from cloudcase import coarsen_cavity, copy_tutorial, set_control


@pytest.fixture(scope="module")
def shear(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """imposedShear to 0.02 s, two writes; no initial state written."""
    case = ff.new_case("imposedShear", tmp_path_factory.mktemp("new_user") / "shear")
    ff.set_parameters(
        case, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01}, env=foam_env
    )
    ff.run_case(case, env=foam_env, progress=False)
    return case


@pytest.mark.solver
def test_results_mapping_and_short_repr(shear: Path) -> None:
    res = ff.FiberCase(shear).results()
    names = ["horizontal", "vertical", "zigzag"]  # tutorials/imposedShear fiberSets
    assert list(res.keys()) == names and len(res) == 3
    assert "vertical" in res and "nothing" not in res
    assert [name for name, _ in res.items()] == names
    assert [s.name for s in res.values()] == names == [s.name for s in res]
    text = repr(res)
    assert len(text) < 400 and "[" not in text, text  # no array printed
    assert "2 times 0.01 .. 0.02 s" in text and "horizontal (F=17, N=7)" in text
    series = repr(res["zigzag"])
    assert len(series) < 300 and "[" not in series, series
    assert "16 fibres x 7 segments" in series
    state = repr(res["zigzag"].state(0))
    assert len(state) < 300 and "[" not in state, state


@pytest.mark.solver
def test_results_initial_writes_the_start(shear: Path, foam_env: dict[str, str]) -> None:
    root = shear / "postProcessing" / "fiberCloud" / "initialState"
    shutil.rmtree(root, ignore_errors=True)
    assert ff.read_results(shear).time_names == ("0.01", "0.02")
    res = ff.read_results(shear, initial=True, env=foam_env)
    assert res.time_names == ("0", "0.01", "0.02")
    assert (root / "0" / "uniform" / "fiberCloudState").is_file()
    for s in res:
        e2e = s.end_to_end()[0]
        if s.name != "zigzag":
            np.testing.assert_allclose(e2e, 7 * 1e-3, rtol=1e-12)
    # the FiberCase method passes it on
    assert ff.FiberCase(shear).results(initial=True).time_names[0] == "0"


def _line_state(ids: list[int], dirs: list[tuple[float, float, float]]) -> ff.FiberSetState:
    """Straight fibres of 2 segments of 1 mm along ``dirs``."""
    n = len(ids)
    axis = np.repeat(np.array(dirs, dtype=float).reshape(n, 1, 3), 2, axis=1)
    centre = np.zeros((n, 2, 3))
    centre[:, 1] = 1e-3 * axis[:, 1]
    z = np.zeros((n, 2, 3))
    return ff.FiberSetState(
        name="s",
        fiber_id=np.array(ids, dtype=np.int64),
        status=np.zeros(n, np.int64),
        centre=centre,
        axis=axis,
        velocity=z,
        omega=z,
        joint_force=z,
        reynolds=np.zeros((n, 2)),
        d=np.full(2, 1e-5),
        length=np.full(2, 1e-3),
    )


def test_orientation_tensor_by_hand() -> None:
    ex, ey = (1.0, 0.0, 0.0), (0.0, -1.0, 0.0)
    states = [_line_state([], []), _line_state([0, 1], [ex, ex]), _line_state([1, 2], [ex, ey])]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a = assemble_series("s", ["0", "1", "2"], states).orientation_tensor()
    assert a.shape == (3, 3, 3)
    assert np.isnan(a[0]).all()  # no fibre at t = 0
    np.testing.assert_allclose(a[1], np.diag([1.0, 0.0, 0.0]), atol=1e-15)
    np.testing.assert_allclose(a[2], np.diag([0.5, 0.5, 0.0]), atol=1e-15)


@pytest.fixture(scope="module")
def injected(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """ductContraction to 0.06 s, writes at 0.03 (no fibre yet) and 0.06."""
    case = ff.new_case("ductContraction", tmp_path_factory.mktemp("new_user") / "duct")
    set_control(case, endTime="0.06", writeInterval="0.03")
    ff.run_case(case, env=foam_env, progress=False)
    return case


@pytest.mark.solver
def test_info_counts_an_injected_set(
    injected: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert ff.written_times(injected) == ["0.03", "0.06"]
    n = math.floor(4000 * (0.06 - 0.05) + 1e-9)  # rate (t - start), the tutorial's injection
    info = ff.case_info(injected)
    for s in info.sets:
        assert s.n_fibers_initial == 0 and s.n_injected == n, s
        assert s.injection == "patch inlet, rate 4000 /s from t = 0.05 s"
    assert main(["info", str(injected)]) == 0
    out = capsys.readouterr().out
    assert "?" not in out
    assert (
        f"stiff        5-segment fibres injected (patch inlet, rate 4000 /s from t = 0.05 s; "
        f"{n} by t = 0.06 s), straight" in out
    )
    fresh = ff.new_case("ductContraction", tmp_path / "fresh")
    assert main(["info", str(fresh)]) == 0
    out = capsys.readouterr().out
    assert "?" not in out
    assert (
        "flexible     5-segment fibres injected (patch inlet, rate 4000 /s from t = 0.05 s)" in out
    )


@pytest.mark.solver
def test_plot_of_an_injected_set_warns_nothing(injected: Path, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        paths = ff.plot_time_series(injected, quantities=ff.PLOT_QUANTITIES, out_dir=tmp_path)
    assert [p.name for p in paths] == [f"{q}.png" for q in ff.PLOT_QUANTITIES]
    # the command line too
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        assert main(["plot", str(injected), "--out", str(tmp_path / "cli")]) == 0


@pytest.mark.solver
def test_read_vtk_of_a_parallel_run(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = copy_tutorial("cavity", tmp_path / "par")
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.2", writeInterval="0.1")
    assert main(["run", str(case), "--np", "2", "--no-progress"]) == 0
    vtk = case / "VTK" / "fiberCloud"
    pvtp = sorted(vtk.glob("*.pvtp"))
    assert [p.name for p in pvtp] == ["fiberCloud_0.1.pvtp", "fiberCloud_0.2.pvtp"]
    assert "Piece" in pvtp[-1].read_text()
    with pytest.raises(OSError):  # what the reader is for
        import pyvista as pv

        pv.read(pvtp[-1])
    series = ff.read_vtk_series(case)
    assert [t for t, _ in series] == [0.1, 0.2]
    assert [t for t, _ in ff.read_vtk_series(vtk / "fiberCloud.vtp.series")] == [0.1, 0.2]
    ((t_one, one),) = ff.read_vtk_series(pvtp[-1])
    assert t_one == 0.2
    res = ff.read_results(case)
    names = list(res.keys())
    for k, (t, poly) in enumerate(series):
        assert res.times[k] == t
        n_all = sum(int(s.present[k].sum()) for s in res)
        assert poly.n_cells == n_all > 0
        set_id = np.asarray(poly.cell_data["setId"])
        fiber_id = np.asarray(poly.cell_data["fiberId"])
        centre = np.asarray(poly.point_data["centre"])
        pts = np.asarray(poly.points, dtype=float)
        for c in range(poly.n_cells):
            s = res[names[int(set_id[c])]]
            f = int(np.searchsorted(s.fiber_id, fiber_id[c]))
            ids = np.asarray(poly.get_cell(c).point_ids)
            want = s.centre[k, f]  # (N, 3), the reconstructed lagrangian field
            np.testing.assert_array_equal(centre[ids[0::2]], want)
            half = 0.5 * s.length[:, None] * s.axis[k, f]
            scale = float(np.abs(want).max())
            np.testing.assert_allclose(pts[ids[0::2]], want - half, rtol=0, atol=1e-14 * scale)
            np.testing.assert_allclose(pts[ids[1::2]], want + half, rtol=0, atol=1e-14 * scale)
    assert one.n_cells == series[-1][1].n_cells
    with pytest.raises(ValueError, match=r"not a fibre VTK file \(allowed: .vtp, .pvtp, .vtu\)"):
        ff.read_fibres_vtk(case / "system" / "controlDict")


# --------------------------------------------------------------------------- #
# pictures of a 3D case (issue 24, also-fix 2)
# --------------------------------------------------------------------------- #
def _pixels(path: Path) -> np.ndarray:
    from matplotlib import image

    return np.asarray(image.imread(path)[..., :3], dtype=float)


def _red_tubes(pixels: np.ndarray, upper: float = 1.0) -> int:
    """Pixels of the red set's (shaded) tubes in the top ``upper`` of the picture.

    Red: r > 0.4, g and b < 0.25 (no viridis colour is); ``upper`` leaves out
    the legend (and colour bar) below a wide picture.
    """
    p = pixels[: int(upper * pixels.shape[0])]
    return int(((p[..., 0] > 0.4) & (p[..., 1] < 0.25) & (p[..., 2] < 0.25)).sum())


def test_default_tube_radius_and_its_note() -> None:
    """d = 20 um, 5 segments of 0.4 mm: the radius is d/2, two pixels, or 1/8 of 2 mm."""
    from foamfiber._pictures import _default_radius, _thickness_note, _Tubes

    s = ff.FiberSetState(
        **{
            **_line_state([0], [(1.0, 0.0, 0.0)]).__dict__,
            "d": np.full(5, 20e-6),
            "length": np.full(5, 0.4e-3),
            "centre": np.zeros((1, 5, 3)),
            "axis": np.tile([1.0, 0.0, 0.0], (1, 5, 1)),
        }
    )
    state = {"s": s}
    assert _default_radius(state, 1e-6) == 10e-6  # a fine picture: the fibres to scale
    assert _default_radius(state, 5e-5) == 1e-4  # two pixels
    assert _default_radius(state, 1e-3) == 2e-3 / 8  # a coarse one: a line, not a blob
    assert _thickness_note(state, 10e-6) == "fibres to scale"
    assert _thickness_note(state, 2.5e-4) == "tubes drawn 25x thicker than the fibres (d = 20 um)"
    assert _Tubes(scale=3.0).of(state, 1.0) == pytest.approx(30e-6)
    assert _Tubes(radius=1e-3).of(state, 1e-9) == 1e-3


@pytest.mark.solver
def test_pictures_of_a_3d_case(
    injected: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (default,) = ff.render_flow(injected, times=[0.06], out_dir=tmp_path)
    assert default.name == "U_t0.06.png"
    px = _pixels(default)
    h, w = px.shape[:2]
    # the duct is 0.3 x 0.04 m: the picture is cut to it (the old one was 1024 x 1024)
    assert w == 1024 and h < 0.5 * w, (w, h)
    white = np.all(px > 0.99, axis=(1, 2))  # rows without anything drawn
    runs = "".join("w" if v else "." for v in white).split(".")
    band = max(len(r) for r in runs)  # the widest white band
    assert band < 0.08 * h and white.sum() < 0.3 * h, (band, int(white.sum()), h)
    n_default = _red_tubes(px, 0.55)  # the duct, above the colour bar and legend
    assert n_default > 150, n_default  # 40 fibres of about 6 x 1 pixels
    # every fibre drawn whichever side of the plane: a plane at the bottom of the duct
    # and one at its top show the same fibres
    below, above = ff.render_flow(
        injected, times=[0.06], out_dir=tmp_path, planes=["z=-0.0195", "z=0.0195"]
    )
    assert (below.name, above.name) == ("U_z-0.0195_t0.06.png", "U_z0.0195_t0.06.png")
    n_below, n_above = _red_tubes(_pixels(below), 0.55), _red_tubes(_pixels(above), 0.55)
    assert n_below > 80 and abs(n_below - n_above) < 0.1 * n_below, (n_below, n_above)
    # other planes, the 3D view, true-to-scale tubes (thinner: fewer red pixels)
    paths = ff.render_flow(injected, times=[0.06], out_dir=tmp_path, planes=["y", "x=0.01"])
    assert [p.name for p in paths] == ["U_y_t0.06.png", "U_x0.01_t0.06.png"]
    xw = _pixels(paths[1]).shape
    assert 0.7 < xw[1] / xw[0] < 1.4  # the 40 x 40 mm inlet section: about square
    (view,) = ff.render_flow(injected, times=[0.06], out_dir=tmp_path, camera="3d")
    assert view.name == "U_3d_t0.06.png" and _red_tubes(_pixels(view), 0.6) > 40
    (thin,) = ff.render_flow(injected, times=[0.06], out_dir=tmp_path / "s", tube_scale=1.0)
    assert _red_tubes(_pixels(thin), 0.55) < 0.5 * n_default
    # bad options: the entry and what is allowed
    bad = [
        ({"planes": ["w"]}, r"planes: 'w' is not a plane; allowed: x, y, z"),
        ({"planes": ["z="]}, r"planes: 'z=' is not a plane"),
        ({"planes": "z"}, r"planes = 'z': a list of one or more of x, y, z"),
        ({"camera": "top"}, r"camera = 'top'; allowed: normal, 3d"),
        ({"fiber_radius": -1.0}, r"fiber_radius = -1.0: must be > 0"),
        ({"tube_scale": 0.0}, r"tube_scale = 0.0: must be > 0"),
        ({"tube_scale": 2.0, "fiber_radius": 1e-4}, "give one of them"),
    ]
    for kw, message in bad:
        with pytest.raises(ValueError, match=message):
            ff.render_flow(injected, times=[0.06], out_dir=tmp_path / "bad", **kw)
    assert not (tmp_path / "bad").exists() or not list((tmp_path / "bad").iterdir())
    # the command line
    capsys.readouterr()
    args = ["pictures", str(injected), "--times", "0.06", "--out", str(tmp_path / "cli")]
    assert main([*args, "--planes", "z", "y=0", "--tube-scale", "10"]) == 0
    out = capsys.readouterr().out.split()
    assert [Path(p).name for p in out] == ["U_z_t0.06.png", "U_y0_t0.06.png"]
    assert main([*args, "--planes", "q"]) == 1
    assert "planes: 'q' is not a plane" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main([*args, "--camera", "top"])
    assert exit_info.value.code == 2


def _duct_pictures() -> object:
    """tutorials/ductContraction/pictures.py as a module."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "tutorials" / "ductContraction" / "pictures.py"
    spec = importlib.util.spec_from_file_location("duct_pictures", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.solver
def test_duct_table_counts_every_fibre(injected: Path) -> None:
    """The regions of the README's table: h(x) of system/blockMeshDict (20 mm, 15 + 5 cos,
    10 mm), and each fibre of a section counted once (the sections cover the duct)."""
    pic: Any = _duct_pictures()
    np.testing.assert_allclose(
        pic.half_width(np.array([0.05, 0.1, 0.15, 0.2, 0.25])),
        [0.02, 0.02, 0.015, 0.01, 0.01],
        rtol=1e-12,
    )
    centres = np.array(
        [[0.05, 0.0, 0.009], [0.05, 0.0, 0.011], [0.15, 0.0136, 0.0], [0.25, 0.0, -0.0081]]
    )
    assert list(pic.region(centres)) == ["core", "between", "wall", "wall"]
    vtk = injected / "VTK" / "fiberCloud" / "fiberCloud_0.06.vtp"
    table = pic.fibre_table(0.06, vtk, ["stiff", "flexible"]).splitlines()
    n_section = {name: 0 for name in ("stiff", "flexible")}
    for row in table[2:]:
        parts = row.split()
        if parts[0] in n_section and parts[1] in ("inlet", "contraction", "outlet"):
            n_section[parts[0]] += int(parts[2])
    state = ff.read_state(injected, "0.06")
    assert n_section == {name: s.n_fibers for name, s in state.items()}
