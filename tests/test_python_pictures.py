"""Pictures: flow and fibres (pyvista scene, matplotlib figure), matplotlib time series.

References: the requested picture size in pixels; non-blank content (the
pixel variance of a blank picture is 0); for an imposed shear u = (G y, 0, 0)
the analytic range of |u| over the mesh, [0, G y_max], and a spread of the
flow's viridis colours over the picture (a constant field has one); the
colours of the fibre sets (their legend and tubes) in the picture.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib import colormaps, image

import foamfiber as ff
from foamfiber._cli import main
from foamfiber._pictures import SET_COLOURS


def _check_png(path: Path, width: int, height: int, *, fitted: bool = False) -> np.ndarray:
    """The picture's pixels; its size (width, height), or within it with one side equal
    (``fitted``: render_flow cuts the picture to the domain's aspect ratio)."""
    assert path.suffix == ".png" and path.is_file(), path
    pixels = image.imread(path)[..., :3]
    h, w = pixels.shape[:2]
    if fitted:
        assert h <= height and w <= width and (h == height or w == width), f"{path}: {w} x {h}"
    else:
        assert (h, w) == (height, width), f"{path}: {pixels.shape}"
    assert float(np.var(pixels)) > 1e-4, f"{path} is blank"
    return np.asarray(pixels, dtype=float)


def _viridis_levels(pixels: np.ndarray) -> np.ndarray:
    """Index 0..255 on viridis of every pixel within 0.02 of a viridis colour."""
    lut = colormaps["viridis"](np.linspace(0, 1, 256))[:, :3]
    flat = pixels[::2, ::2].reshape(-1, 3)  # every other pixel: enough, and fast
    d2 = (flat**2).sum(1)[:, None] - 2 * flat @ lut.T + (lut**2).sum(1)[None, :]
    idx = d2.argmin(axis=1)
    return idx[d2[np.arange(flat.shape[0]), idx] < 0.02**2]


def _has_colour(pixels: np.ndarray, hex_colour: str, tol: float = 0.08) -> int:
    rgb = np.array([int(hex_colour[k : k + 2], 16) / 255 for k in (1, 3, 5)])
    return int((np.abs(pixels - rgb).max(axis=-1) < tol).sum())


@pytest.mark.solver  # run_reference starts from checkFiberCloud's state
def test_time_series_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.05,
            "controlDict.writeInterval": 0.01,
            "flow.G": "(0 10 0 0 0 0 0 0 0)",
        },
    )
    res = ff.run_reference(case)  # in memory, as read_results returns
    paths = ff.plot_time_series(
        case,
        quantities=ff.PLOT_QUANTITIES,
        out_dir=tmp_path / "plots",
        size=(640, 480),
        results=res,
    )
    assert [p.name for p in paths] == [f"{q}.png" for q in ff.PLOT_QUANTITIES]
    for p in paths:
        _check_png(p, 640, 480)
    with pytest.raises(ValueError, match="unknown quantity speed; allowed: energy"):
        ff.plot_time_series(case, quantities=["speed"], results=res)
    # the command line: the reference's default quantities into --plot
    capsys.readouterr()
    assert main(["reference", str(case), "--no-progress", "--plot", str(tmp_path / "ref")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "horizontal: 17 fibres, 5 write times"  # the solver has not run
    _check_png(tmp_path / "ref" / "orientation.png", 900, 600)


@pytest.fixture(scope="module")
def shear(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    """imposedShear, u = (y, 0, 0) on [0, 0.1]^2 x ..., two written times, no U on disk."""
    case = ff.new_case("imposedShear", tmp_path_factory.mktemp("pic") / "shear")
    ff.set_parameters(case, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01})
    ff.run_case(case, env=foam_env, progress=False)
    # what the cloud uses is U0 + G x: whatever U holds on disk (here: zero), the picture
    # shows the imposed flow
    for t in ff.written_times(case):
        u = case / t / "U"
        if u.is_file():
            text = u.read_text()
            head = text[: text.index("internalField")]
            tail = text[text.index("boundaryField") :]
            u.write_text(head + "internalField   uniform (0 0 0);\n\n" + tail)
    subprocess.run(
        ["checkFiberCloud", "-writeInitialState", "-case", str(case)],
        env=foam_env,
        check=True,
        capture_output=True,
    )
    return case


@pytest.mark.solver
def test_imposed_flow_is_coloured_by_the_imposed_speed(shear: Path, tmp_path: Path) -> None:
    import pyvista as pv

    from foamfiber._pictures import _flow_plane

    u0, g = ff.linear_flow_of(shear)
    np.testing.assert_array_equal(u0, 0.0)
    assert g[0, 1] == 1.0 and np.count_nonzero(g) == 1
    # the scalar range on the plane: |G y| over the mesh's y in [0, 0.1] m
    (shear / "case.foam").touch()
    reader = pv.POpenFOAMReader(str(shear / "case.foam"))
    mesh = reader.read()["internalMesh"]
    plane, label = _flow_plane(mesh, None, t=0.0, field="U", imposed=(u0, g), where=shear)
    flow = np.asarray(plane["flow"])
    assert float(flow.min()) == pytest.approx(0.0, abs=1e-12)
    assert float(flow.max()) == pytest.approx(0.1, rel=1e-7)  # VTK's float32 mesh points
    assert "[m/s]" in label
    # the pictures: the flow's colours spread over viridis, left of the colour bar
    paths = ff.render_flow(shear, times=[0.02], out_dir=tmp_path, window_size=(600, 500))
    pixels = _check_png(paths[0], 600, 500, fitted=True)
    levels = _viridis_levels(pixels[:, : int(0.7 * 600)])
    assert levels.size > 5_000
    assert np.percentile(levels, 95) - np.percentile(levels, 5) > 150, "a constant colour map"
    # the fibre sets: their colours (tubes and legend)
    for colour in SET_COLOURS[:1] + SET_COLOURS[2:3]:  # red, magenta (white: the background)
        assert _has_colour(pixels, colour) > 20, colour


@pytest.mark.solver
def test_start_time_picture_has_the_initial_fibres(shear: Path, tmp_path: Path) -> None:
    """Nothing is written at t = 0: the fibres come from checkFiberCloud's initial state."""
    assert "0" not in ff.written_times(shear)
    paths = ff.render_flow(shear, out_dir=tmp_path, window_size=(480, 400))
    assert [p.name for p in paths] == ["U_t0.png", "U_t0.01.png", "U_t0.02.png"]
    pixels = _check_png(paths[0], 480, 400, fitted=True)
    assert _has_colour(pixels, SET_COLOURS[0]) > 20


@pytest.mark.solver
def test_flow_and_fibres_of_the_cavity(
    tmp_path: Path, foam_env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    case = ff.new_case("cavity", tmp_path / "cavity")
    ff.set_parameters(
        case,
        {
            "blockMeshDict.blocks": "(hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (0.2 0.2 1))",
            "controlDict.endTime": 0.2,
            "controlDict.writeInterval": 0.1,
        },
    )
    ff.run_case(case, env=foam_env, progress=False)
    paths = ff.render_flow(case, times=[0.1, 0.2], window_size=(480, 360))
    assert [p.name for p in paths] == ["U_t0.1.png", "U_t0.2.png"]
    for p in paths:
        pixels = _check_png(p, 480, 360, fitted=True)
        levels = _viridis_levels(pixels[:, : int(0.8 * pixels.shape[1])])  # left of the bar
        assert np.ptp(levels) > 100  # the lid-driven flow, not one colour
    assert (
        main(
            [
                "pictures",
                str(case),
                "--times",
                "0.2",
                "--size",
                "320",
                "240",
                "--out",
                str(tmp_path / "pics"),
            ]
        )
        == 0
    )
    out = Path(capsys.readouterr().out.strip())
    _check_png(out, 320, 240, fitted=True)
